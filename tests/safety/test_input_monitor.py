"""Input faults: NaN/inf, out of range, missing, stale, timestamps backwards, wrong types."""

import math

import numpy as np
import pytest

from coexistence.errors import ParameterError
from coexistence.safety import (
    FaultKind,
    InputChannel,
    InputLimits,
    InputMonitor,
    RobotState,
    SafetyInputs,
    TaskKind,
    UnexpectedObject,
)
from coexistence.safety.input_monitor import sanitized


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


WRONG_TYPES = [
    ({"d_uo": "far"}, InputChannel.D_UO, FaultKind.WRONG_TYPE),
    ({"d_uo": [1.0]}, InputChannel.D_UO, FaultKind.WRONG_TYPE),
    ({"d_uo": {"d": 1.0}}, InputChannel.D_UO, FaultKind.WRONG_TYPE),
    ({"d_uo": True}, InputChannel.D_UO, FaultKind.WRONG_TYPE),  # a bool is not a distance
    ({"r_fall": "0.1"}, InputChannel.R_FALL, FaultKind.WRONG_TYPE),
    ({"r_fall": [0.1]}, InputChannel.R_FALL, FaultKind.WRONG_TYPE),
    ({"l_battery": {}}, InputChannel.L_BATTERY, FaultKind.WRONG_TYPE),
    ({"l_battery": False}, InputChannel.L_BATTERY, FaultKind.WRONG_TYPE),
    ({"d_uo_rate": "fast"}, InputChannel.D_UO_RATE, FaultKind.WRONG_TYPE),
    ({"robot_speed": "x"}, InputChannel.ROBOT_SPEED, FaultKind.WRONG_TYPE),
    ({"stopping_time": [1.0]}, InputChannel.STOPPING_TIME, FaultKind.WRONG_TYPE),
    ({"f_uc": None}, InputChannel.F_UC, FaultKind.MISSING),  # missing is not "no contact"
    ({"f_uc": "yes"}, InputChannel.F_UC, FaultKind.WRONG_TYPE),
    ({"f_cs": None}, InputChannel.F_CS, FaultKind.MISSING),
    ({"f_evasion": None}, InputChannel.F_EVASION, FaultKind.MISSING),
    ({"f_evasion": "false"}, InputChannel.F_EVASION, FaultKind.WRONG_TYPE),
    ({"contact_established": 1}, InputChannel.CONTACT_ESTABLISHED, FaultKind.WRONG_TYPE),
    ({"footsteps_adapted": []}, InputChannel.FOOTSTEPS_ADAPTED, FaultKind.WRONG_TYPE),
    ({"operator_release": "idle"}, InputChannel.OPERATOR_RELEASE, FaultKind.INVALID_COMMAND),
    (
        {"operator_release": [RobotState.IDLE]},
        InputChannel.OPERATOR_RELEASE,
        FaultKind.INVALID_COMMAND,
    ),
    ({"task": ["walk"]}, InputChannel.TASK, FaultKind.INVALID_COMMAND),
    ({"contact_chain": {}}, InputChannel.CONTACT_CHAIN, FaultKind.INVALID_COMMAND),
    (
        {"objects": [UnexpectedObject(1.0, (1.0, 0.0, 0.0))]},
        InputChannel.OBJECTS,
        FaultKind.WRONG_TYPE,
    ),
    (
        {"objects": (UnexpectedObject("near", (1.0, 0.0, 0.0)),)},
        InputChannel.OBJECTS,
        FaultKind.WRONG_TYPE,
    ),  # type: ignore[arg-type]
    (
        {"objects": (UnexpectedObject(math.nan, (1.0, 0.0, 0.0)),)},
        InputChannel.OBJECTS,
        FaultKind.WRONG_TYPE,
    ),
    (
        {"objects": (UnexpectedObject(1.0, (math.nan, 0.0, 0.0)),)},
        InputChannel.OBJECTS,
        FaultKind.WRONG_TYPE,
    ),
    (
        {"objects": (UnexpectedObject(1.0, (1.0, 0.0, 0.0), (0.0, math.inf, 0.0)),)},
        InputChannel.OBJECTS,
        FaultKind.WRONG_TYPE,
    ),
    (
        {"objects": (UnexpectedObject(1.0, (1.0, 0.0)),)},  # type: ignore[arg-type]
        InputChannel.OBJECTS,
        FaultKind.WRONG_TYPE,
    ),
    (
        {"objects": (UnexpectedObject(1.0, (1.0, "0", 0.0)),)},  # type: ignore[arg-type]
        InputChannel.OBJECTS,
        FaultKind.WRONG_TYPE,
    ),
    ({"objects": ("person",)}, InputChannel.OBJECTS, FaultKind.WRONG_TYPE),
    ({"contact_surface": "table"}, InputChannel.CONTACT_SURFACE, FaultKind.WRONG_TYPE),
    ({"timestamp": "now"}, InputChannel.TIMESTAMP, FaultKind.WRONG_TYPE),
    ({"timestamp": True}, InputChannel.TIMESTAMP, FaultKind.WRONG_TYPE),
]


@pytest.mark.parametrize(("kw", "channel", "kind"), WRONG_TYPES)
def test_wrong_types_are_faults_never_exceptions(
    kw: dict[str, object], channel: InputChannel, kind: FaultKind
) -> None:
    mon = InputMonitor()
    mon.check(ok(0.0, d_uo=1.7))
    values = {"timestamp": 0.01, "d_uo": 2.0, "r_fall": 0.1, "l_battery": 0.9, **kw}
    faults = mon.check(SafetyInputs(**values))  # type: ignore[arg-type]
    assert (channel, kind) in kinds(faults)
    assert all(f.describe() for f in faults)
    if channel is InputChannel.D_UO:
        assert mon.d_uo == 1.7, "the last valid value is held, the bad one never used"


def test_numbers_and_bools_of_numpy_and_int_are_accepted() -> None:
    mon = InputMonitor()
    x = SafetyInputs(
        timestamp=0,
        d_uo=np.float32(2.0),  # type: ignore[arg-type]
        r_fall=np.float64(0.1),
        l_battery=1,
        f_uc=np.bool_(False),  # type: ignore[arg-type]
        d_uo_rate=np.int64(0),  # type: ignore[arg-type]
        objects=(
            UnexpectedObject(1.0, (np.float32(1.0), 0, np.float64(0.0))),  # type: ignore[arg-type]
            UnexpectedObject(1.5, np.array([1.0, 2.0, 0.0]), static=True),  # type: ignore[arg-type]
        ),
    )
    assert mon.check(x) == ()
    assert mon.d_uo == 2.0 and isinstance(mon.d_uo, float)


def test_sanitized_sample_replaces_the_faulty_fields_by_neutral_values() -> None:
    mon = InputMonitor()
    x = ok(0.0, f_uc="yes", f_evasion=None, task="walk", operator_release="idle")
    faults = mon.check(x)
    clean = sanitized(x, faults, 0.0)
    assert clean.f_uc is False and clean.f_evasion is True
    assert clean.task is TaskKind.NONE and clean.operator_release is None
    # A discarded sample (timestamp) carries no information at all.
    mon.check(ok(1.0))
    back = ok(0.5, f_uc=True, operator_release=RobotState.IDLE)
    faults = mon.check(back)
    assert faults[0].kind is FaultKind.TIME_NOT_INCREASING
    clean = sanitized(back, faults, 1.0)
    assert clean.f_uc is False and clean.operator_release is None and clean.timestamp == 1.0
