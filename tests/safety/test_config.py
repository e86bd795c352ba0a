"""Supervisor configuration validation."""

import pytest

from coexistence.errors import ParameterError
from coexistence.safety import InputLimits, SafetySupervisor, SupervisorConfig, Thresholds


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"rate_window": 0.0}, "rate_window"),
        ({"scale_floor": 1.0}, "scale_floor"),
        ({"standstill_speed": -1.0}, "standstill_speed"),
        ({"thresholds": {"d_stop": 1.0}}, "Thresholds"),
        ({"limits": InputLimits(d_uo_max=2.0)}, "d_uo_max=2.0 <= d_track=3.0"),
    ],
)
def test_bad_config_rejected(kw: dict[str, object], match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        SupervisorConfig(**kw)  # type: ignore[arg-type]


def test_supervisor_requires_a_config_object() -> None:
    with pytest.raises(ParameterError, match="SupervisorConfig"):
        SafetySupervisor(Thresholds())  # type: ignore[arg-type]
