"""Robot states, safety behaviors, emergency-stop events and stop actions (thesis sec. 4.3, 4.3.1).

The five robot states of sec. 4.3 generalise what the robot is doing; the seven behaviors of
sec. 4.2 are split into *override* behaviors (safe fall, emergency stop), which stop or put the
current task on hold, and *proactive* behaviors, which adapt it.
"""

from __future__ import annotations

from enum import Enum


class RobotState(Enum):
    """The five robot states of sec. 4.3; at any instant the robot is in exactly one."""

    IDLE = "idle"
    """Standing in double support at a fixed position, no particular task."""
    MANIPULATION = "manipulation"
    """Standing in double support, executing a task that does not require stepping."""
    LOCOMOTION = "locomotion"
    """Moving by taking steps (walking, multi-contact locomotion, stairs)."""
    FALLING = "falling"
    """Balance lost: the safe fall procedure is running."""
    STOPPING = "stopping"
    """An emergency stop is being performed (or is latched, waiting for its release)."""


#: States the operator may reset the robot to, and that a nominal task can drive.
OPERATIONAL_STATES: frozenset[RobotState] = frozenset(
    {RobotState.IDLE, RobotState.MANIPULATION, RobotState.LOCOMOTION}
)


class Behavior(Enum):
    """The seven safety behaviors of sec. 4.2 / 4.3.1."""

    SAFE_FALL = "safe_fall"
    EMERGENCY_STOP = "emergency_stop"
    EVASION = "evasion"
    VISUAL_TRACKING = "visual_tracking"
    FOOTSTEP_ADAPTATION = "footstep_adaptation"
    VELOCITY_FORCE_SCALING = "velocity_force_scaling"
    ADD_CONTACT = "add_contact"

    @property
    def is_override(self) -> bool:
        """True for the override behaviors of sec. 4.2.1 (safe fall, emergency stop)."""
        return self in OVERRIDE_BEHAVIORS


#: Override behaviors (sec. 4.2.1), in priority order: safe fall preempts emergency stop.
OVERRIDE_BEHAVIORS: frozenset[Behavior] = frozenset({Behavior.SAFE_FALL, Behavior.EMERGENCY_STOP})
#: Proactive behaviors (sec. 4.2.2).
PROACTIVE_BEHAVIORS: frozenset[Behavior] = frozenset(set(Behavior) - OVERRIDE_BEHAVIORS)
#: Proactive behaviors that change the robot state while active (idle -> locomotion for evasion,
#: idle -> manipulation for add contact); the others keep the state (self-loops of Fig. 4.2).
STATE_HOLDING_BEHAVIORS: frozenset[Behavior] = frozenset({Behavior.EVASION, Behavior.ADD_CONTACT})


class StopEvent(Enum):
    """Why an emergency stop was triggered (sec. 4.3.1, plus the faults the standards add).

    E1-E3 are the three events of the thesis. ``EVASION_INFEASIBLE`` is the stop invoked by the
    evasion behavior when ``f_evasion`` becomes FALSE; ``PROTECTIVE_SEPARATION`` the speed and
    separation monitoring of ISO/TS 15066 on a moving robot; ``INPUT_FAULT`` and
    ``MOTION_WHILE_STOPPED`` are the fault stops of the input and standstill monitors.
    """

    E1 = "E1"
    """``d_uo < d_stop``: an unexpected object is inside the robot proximal area."""
    E2 = "E2"
    """``f_uc``: an unexpected contact was detected."""
    E3 = "E3"
    """``l_battery < l_battery_low``: battery below the minimum for safe operation."""
    EVASION_INFEASIBLE = "evasion_infeasible"
    """``f_evasion = FALSE`` during an evasion maneuver."""
    PROTECTIVE_SEPARATION = "protective_separation"
    """The robot walks or manipulates (not evading) and a moving object is closer than the
    protective separation S_p of ISO/TS 15066 (``SafetyInputs.separation_margin < 0``): the
    robot stops so that a contact, if any, finds it at standstill. Released like E1, once the
    margin is back above the release hysteresis."""
    INPUT_FAULT = "input_fault"
    """A perception input is NaN/infinite, out of range, missing, stale or out of order."""
    MOTION_WHILE_STOPPED = "motion_while_stopped"
    """The robot kept moving after the time allowed to come to a standstill."""

    @property
    def operator_release(self) -> bool:
        """True if only the operator can release a stop latched with this event."""
        return self in OPERATOR_RELEASED_EVENTS


#: Events whose stop is released only by the operator (E2, E3 by sec. 4.3.1; faults by choice).
OPERATOR_RELEASED_EVENTS: frozenset[StopEvent] = frozenset(
    {StopEvent.E2, StopEvent.E3, StopEvent.INPUT_FAULT, StopEvent.MOTION_WHILE_STOPPED}
)


class StopAction(Enum):
    """The emergency-stop actions A1-A4 of sec. 4.3.1, chosen by the state before the stop."""

    A1 = "A1"
    """From idle on E1/E3 (or a fault): enlarge the support polygon and/or assume a
    low-impact configuration (e.g. fold the arms)."""
    A2 = "A2"
    """From idle on E2: lower joint stiffness on the contacted kinematic chain if it is on the
    upper body; otherwise hold the current pose."""
    A3 = "A3"
    """From manipulation: safely abort the task and stop the motion as soon as possible."""
    A4 = "A4"
    """From locomotion: stop walking as soon as possible, keeping balance."""
