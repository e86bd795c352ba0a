"""Input faults: NaN/inf, out of range, missing, stale, timestamps backwards."""

import math

import pytest

from coexistence.errors import ParameterError
from coexistence.safety import (
    FaultKind,
    InputChannel,
    InputLimits,
    InputMonitor,
    RobotState,
    SafetyInputs,
)


def ok(t: float, **kw: object) -> SafetyInputs:
    values: dict[str, object] = {"d_uo": 2.0, "r_fall": 0.1, "l_battery": 0.9}
    values.update(kw)
    return SafetyInputs(timestamp=t, **values)  # type: ignore[arg-type]


def kinds(faults: tuple) -> set[tuple[InputChannel, FaultKind]]:  # type: ignore[type-arg]
    return {(f.channel, f.kind) for f in faults}


def test_valid_sample_has_no_fault() -> None:
    mon = InputMonitor()
    assert mon.check(ok(0.0)) == ()
    assert (mon.d_uo, mon.r_fall, mon.l_battery) == (2.0, 0.1, 0.9)


@pytest.mark.parametrize(
    ("kw", "channel", "kind"),
    [
        ({"d_uo": math.nan}, InputChannel.D_UO, FaultKind.NOT_FINITE),
        ({"d_uo": math.inf}, InputChannel.D_UO, FaultKind.NOT_FINITE),
        ({"d_uo": -0.1}, InputChannel.D_UO, FaultKind.OUT_OF_RANGE),
        ({"d_uo": 1e3}, InputChannel.D_UO, FaultKind.OUT_OF_RANGE),
        ({"r_fall": math.nan}, InputChannel.R_FALL, FaultKind.NOT_FINITE),
        ({"r_fall": 1.5}, InputChannel.R_FALL, FaultKind.OUT_OF_RANGE),
        ({"l_battery": -math.inf}, InputChannel.L_BATTERY, FaultKind.NOT_FINITE),
        ({"d_uo_rate": math.nan}, InputChannel.D_UO_RATE, FaultKind.NOT_FINITE),
        ({"d_uo_rate": 50.0}, InputChannel.D_UO_RATE, FaultKind.OUT_OF_RANGE),
        ({"robot_speed": -1.0}, InputChannel.ROBOT_SPEED, FaultKind.OUT_OF_RANGE),
        ({"stopping_time": math.nan}, InputChannel.STOPPING_TIME, FaultKind.NOT_FINITE),
        (
            {"operator_release": RobotState.FALLING},
            InputChannel.OPERATOR_RELEASE,
            FaultKind.INVALID_COMMAND,
        ),
        ({"task": "walk"}, InputChannel.TASK, FaultKind.INVALID_COMMAND),
    ],
)
def test_bad_values_are_faults(
    kw: dict[str, object], channel: InputChannel, kind: FaultKind
) -> None:
    mon = InputMonitor()
    mon.check(ok(0.0))
    faults = mon.check(ok(0.01, **kw))
    assert (channel, kind) in kinds(faults)
    assert all(f.describe() for f in faults)


def test_bad_value_is_replaced_by_the_last_valid_one() -> None:
    mon = InputMonitor()
    mon.check(ok(0.0, d_uo=1.7))
    mon.check(ok(0.01, d_uo=math.nan))
    assert mon.d_uo == 1.7


def test_missing_input_is_held_until_the_timeout_then_stale() -> None:
    mon = InputMonitor(InputLimits(timeout=0.05))
    mon.check(ok(0.0))
    assert mon.check(ok(0.03, d_uo=None)) == ()
    assert mon.check(ok(0.05, d_uo=None)) == ()
    faults = mon.check(ok(0.06, d_uo=None))
    assert kinds(faults) == {(InputChannel.D_UO, FaultKind.STALE)}


def test_never_received_input_is_missing() -> None:
    faults = InputMonitor().check(ok(0.0, r_fall=None))
    assert kinds(faults) == {(InputChannel.R_FALL, FaultKind.MISSING)}


@pytest.mark.parametrize("t", [0.0, -1.0])
def test_timestamp_not_increasing_rejects_the_sample(t: float) -> None:
    mon = InputMonitor()
    mon.check(ok(0.0, d_uo=2.0))
    faults = mon.check(ok(t, d_uo=1.0))
    assert kinds(faults) == {(InputChannel.TIMESTAMP, FaultKind.TIME_NOT_INCREASING)}
    assert mon.d_uo == 2.0 and mon.last_timestamp == 0.0


def test_gap_longer_than_timeout_is_stale_and_nan_time_rejected() -> None:
    mon = InputMonitor(InputLimits(timeout=0.1))
    mon.check(ok(0.0))
    assert (InputChannel.TIMESTAMP, FaultKind.STALE) in kinds(mon.check(ok(0.5)))
    assert kinds(mon.check(ok(math.nan))) == {(InputChannel.TIMESTAMP, FaultKind.NOT_FINITE)}


def test_rate_estimated_when_not_given_and_used_when_given() -> None:
    mon = InputMonitor(rate_window=0.02)
    mon.check(ok(0.0, d_uo=2.0))
    mon.check(ok(0.01, d_uo=1.99))
    assert mon.check(ok(0.02, d_uo=1.98)) == ()
    assert mon.d_uo_rate == pytest.approx(-1.0)
    mon.check(ok(0.03, d_uo=1.97, d_uo_rate=0.4))
    assert mon.d_uo_rate == 0.4


def test_limits_validated() -> None:
    with pytest.raises(ParameterError, match="timeout"):
        InputLimits(timeout=0.0)
