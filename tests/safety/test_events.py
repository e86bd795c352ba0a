"""Event log entries."""

from coexistence.safety import (
    Behavior,
    Cause,
    EventKind,
    RobotState,
    StopAction,
    StopEvent,
    SupervisorEvent,
)


def test_describe_names_states_cause_events_and_action() -> None:
    event = SupervisorEvent(
        1.5,
        EventKind.STATE_CHANGED,
        RobotState.LOCOMOTION,
        RobotState.STOPPING,
        Behavior.EMERGENCY_STOP,
        Cause.STOP_EVENT,
        frozenset({StopEvent.E2}),
        StopAction.A4,
    )
    text = event.describe()
    assert "locomotion -> stopping" in text and "E2" in text and "A4" in text
    assert "t=1.500 s" in text


def test_task_transition_is_described_as_task() -> None:
    event = SupervisorEvent(
        0.0,
        EventKind.STATE_CHANGED,
        RobotState.IDLE,
        RobotState.MANIPULATION,
        None,
        Cause.TASK_CHANGED,
    )
    assert "task idle -> manipulation" in event.describe()
