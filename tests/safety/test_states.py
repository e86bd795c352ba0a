"""States, behaviors, stop events and actions (sec. 4.3, 4.3.1)."""

from coexistence.safety import (
    OPERATIONAL_STATES,
    OPERATOR_RELEASED_EVENTS,
    OVERRIDE_BEHAVIORS,
    PROACTIVE_BEHAVIORS,
    Behavior,
    RobotState,
    StopAction,
    StopEvent,
)


def test_five_states_seven_behaviors_four_actions() -> None:
    assert {s.value for s in RobotState} == {
        "idle",
        "manipulation",
        "locomotion",
        "falling",
        "stopping",
    }
    assert len(Behavior) == 7
    assert [a.value for a in StopAction] == ["A1", "A2", "A3", "A4"]
    assert OPERATIONAL_STATES == {RobotState.IDLE, RobotState.MANIPULATION, RobotState.LOCOMOTION}


def test_override_and_proactive_partition_the_behaviors() -> None:
    assert OVERRIDE_BEHAVIORS == {Behavior.SAFE_FALL, Behavior.EMERGENCY_STOP}
    assert OVERRIDE_BEHAVIORS | PROACTIVE_BEHAVIORS == set(Behavior)
    assert not OVERRIDE_BEHAVIORS & PROACTIVE_BEHAVIORS
    assert Behavior.SAFE_FALL.is_override and not Behavior.EVASION.is_override


def test_e1_is_released_automatically_e2_e3_by_the_operator() -> None:
    assert not StopEvent.E1.operator_release
    assert StopEvent.E2.operator_release and StopEvent.E3.operator_release
    assert StopEvent.INPUT_FAULT in OPERATOR_RELEASED_EVENTS
    assert StopEvent.EVASION_INFEASIBLE not in OPERATOR_RELEASED_EVENTS
