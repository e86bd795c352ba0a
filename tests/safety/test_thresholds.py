"""Threshold validation (sec. 4.4): an inconsistent ordering names the offending values."""

import math

import pytest

from coexistence.errors import ParameterError
from coexistence.safety import Thresholds


def test_defaults_are_ordered_and_d_scale_defaults_to_d_footstep() -> None:
    th = Thresholds()
    assert th.d_stop < th.d_evasion <= th.d_footstep < th.d_track
    assert th.scale_distance == th.d_footstep
    assert Thresholds(d_scale=1.0).scale_distance == 1.0


def test_d_evasion_equal_to_d_footstep_is_allowed() -> None:
    assert Thresholds(d_evasion=1.5, d_footstep=1.5).d_evasion == 1.5


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"d_stop": 1.6}, r"d_stop < d_evasion, got d_stop=1.6, d_evasion=1.5"),
        ({"d_evasion": 2.0}, r"d_evasion <= d_footstep, got d_evasion=2.0, d_footstep=1.5"),
        ({"d_track": 1.5}, r"d_footstep < d_track, got d_footstep=1.5, d_track=1.5"),
        ({"d_scale": 0.4}, r"d_stop < d_scale, got d_stop=0.5, d_scale=0.4"),
        ({"r_fall_low": 0.8}, r"r_fall_low < r_fall_high, got r_fall_low=0.8, r_fall_high=0.7"),
        ({"r_fall_high": 1.2}, r"r_fall_high <= 1, got r_fall_high=1.2"),
        ({"l_battery_low": 0.0}, r"0 < l_battery_low, got l_battery_low=0.0"),
        ({"d_stop": 0.0}, r"0 < d_stop, got d_stop=0.0"),
    ],
)
def test_bad_ordering_names_the_values(kw: dict[str, float], message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        Thresholds(**kw)


@pytest.mark.parametrize("value", [math.nan, math.inf, True, "1.0"])
def test_non_numbers_rejected(value: object) -> None:
    with pytest.raises(ParameterError, match="d_track"):
        Thresholds(d_track=value)  # type: ignore[arg-type]
