"""The supervisor event log: every state transition and behavior change, with its cause.

Events are produced on transitions only, never on every tick (a persisting condition is logged
once, when it appears).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from coexistence.safety.input_monitor import InputFault
from coexistence.safety.states import Behavior, RobotState, StopAction, StopEvent


class EventKind(Enum):
    """What happened."""

    STATE_CHANGED = "state changed"
    BEHAVIOR_STARTED = "behavior started"
    BEHAVIOR_ENDED = "behavior ended"
    STOP_EVENT_LATCHED = "stop event latched"
    FAULT_DETECTED = "fault detected"
    RELEASE_REFUSED = "release refused"


class Cause(Enum):
    """Why it happened: the condition of sec. 4.3.1 that held (or the extension that fired)."""

    R_FALL_HIGH = "r_fall > r_fall_high"
    STOP_EVENT = "emergency stop event"
    STOP_CLEARED = "stop release condition met"
    OPERATOR_RELEASE = "operator release"
    APPROACHING = "d_stop < d_uo < d_evasion and d_uo_rate < 0"
    APPROACH_PREDICTED = "d_stop < d_uo < d_track, approach predicted and f_evasion"
    EVASION_AREA_LEFT = "d_uo > d_evasion"
    CONTACT_NEEDED = "r_fall_low < r_fall < r_fall_high and f_cs"
    CONTACT_ESTABLISHED = "additional contact established"
    TRACK_AREA_ENTERED = "d_evasion < d_uo < d_track"
    TRACK_AREA_LEFT = "d_uo > d_track"
    FOOTSTEP_AREA_ENTERED = "d_uo < d_footstep"
    FOOTSTEP_AREA_LEFT = "d_uo > d_footstep"
    FOOTSTEPS_ADAPTED = "footsteps successfully adapted"
    SCALE_AREA_ENTERED = "d_uo < d_scale"
    SCALE_AREA_LEFT = "d_uo > d_scale"
    STATE_LEFT = "the state no longer allows the behavior"
    TASK_CHANGED = "nominal task changed"
    INPUT_FAULT = "input fault"
    STOP_CONDITION_PRESENT = "a stop condition is still present"


@dataclass(frozen=True, slots=True)
class SupervisorEvent:
    """One entry of the event log.

    Attributes:
        time: timestamp of the tick, s.
        kind: what happened.
        from_state: robot state before the tick.
        to_state: robot state after the tick (equal to ``from_state`` unless the state changed).
        behavior: the behavior that started, ended or caused the transition (``None`` for a
            transition driven by the nominal task).
        cause: the condition that held.
        stop_events: the events of the emergency stop involved (empty otherwise).
        stop_action: the action A1-A4 chosen on entering stopping, else ``None``.
        faults: the input faults detected (for ``FAULT_DETECTED`` and fault stops).
    """

    time: float
    kind: EventKind
    from_state: RobotState
    to_state: RobotState
    behavior: Behavior | None
    cause: Cause
    stop_events: frozenset[StopEvent] = frozenset()
    stop_action: StopAction | None = None
    faults: tuple[InputFault, ...] = ()

    def describe(self) -> str:
        """One human-readable line."""
        if self.behavior is not None:
            what = self.behavior.value
        else:
            what = "task" if self.kind is EventKind.STATE_CHANGED else "inputs"
        text = f"t={self.time:.3f} s {self.kind.value}: {what}"
        if self.from_state is not self.to_state:
            text += f" {self.from_state.value} -> {self.to_state.value}"
        else:
            text += f" in {self.to_state.value}"
        text += f" ({self.cause.value})"
        if self.stop_events:
            text += " events " + ",".join(sorted(e.value for e in self.stop_events))
        if self.stop_action is not None:
            text += f" action {self.stop_action.value}"
        if self.faults:
            text += "; " + "; ".join(f.describe() for f in self.faults)
        return text
