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


def test_release_hysteresis_delays_releases_but_not_triggers() -> None:
    """With h = 0.1 m, evasion starts below d_evasion as in the thesis but is released only
    beyond d_evasion + h; a negative h is refused."""
    import pytest as _pytest

    from coexistence.errors import ParameterError
    from coexistence.safety import Behavior, SafetyInputs, SafetySupervisor, SupervisorConfig

    sup = SafetySupervisor(SupervisorConfig(release_hysteresis=0.1))
    th = sup.config.thresholds
    t = 0.0
    for d in (th.d_evasion + 0.3, th.d_evasion - 0.1, th.d_evasion - 0.2):
        t += 0.05
        out = sup.tick(SafetyInputs(timestamp=t, d_uo=d, r_fall=0.0, l_battery=1.0))
    assert Behavior.EVASION in out.behaviors
    out = sup.tick(
        SafetyInputs(timestamp=t + 0.05, d_uo=th.d_evasion + 0.05, r_fall=0.0, l_battery=1.0)
    )
    assert Behavior.EVASION in out.behaviors  # inside the hysteresis band: still evading
    out = sup.tick(
        SafetyInputs(timestamp=t + 0.1, d_uo=th.d_evasion + 0.15, r_fall=0.0, l_battery=1.0)
    )
    assert Behavior.EVASION not in out.behaviors
    with _pytest.raises(ParameterError, match="release_hysteresis"):
        SupervisorConfig(release_hysteresis=-0.1)
