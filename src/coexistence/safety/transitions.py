"""The transitions of Fig. 4.2, and those driven by the nominal task.

The figure itself is an image; the edges below are read from the text of sec. 4.3.1, behavior
by behavior (trigger state -> state during action -> release state). Self-loops (visual
tracking, footstep adaptation, velocity/force scaling, and add contact from manipulation) are
not transitions. A transition caused by a behavior must be in :data:`BEHAVIOR_TRANSITIONS` of
that behavior; a transition caused by a change of the nominal task must be in
:data:`TASK_TRANSITIONS`; the one composed edge :data:`FALL_RELEASE_INTO_STOP` (the operator
releases falling while a stop condition is present) is the only other.
"""

from __future__ import annotations

from itertools import permutations
from types import MappingProxyType

from coexistence.safety.states import OPERATIONAL_STATES, Behavior, RobotState

_I, _M, _L = RobotState.IDLE, RobotState.MANIPULATION, RobotState.LOCOMOTION
_F, _S = RobotState.FALLING, RobotState.STOPPING

Edge = tuple[RobotState, RobotState]

#: Edges each behavior may cause: trigger and release.
BEHAVIOR_TRANSITIONS = MappingProxyType(
    {
        # Any state -> falling; released by the operator to the state they choose.
        Behavior.SAFE_FALL: frozenset(
            {(_I, _F), (_M, _F), (_L, _F), (_S, _F), (_F, _I), (_F, _M), (_F, _L)}
        ),
        # Any state but falling -> stopping (f_evasion = FALSE included); released to the
        # previous state (E1), to idle (evasion infeasible) or by the operator.
        Behavior.EMERGENCY_STOP: frozenset(
            {(_I, _S), (_M, _S), (_L, _S), (_S, _I), (_S, _M), (_S, _L)}
        ),
        # Idle -> locomotion during the maneuver -> idle.
        Behavior.EVASION: frozenset({(_I, _L), (_L, _I)}),
        # Idle -> manipulation during the action -> back to idle (from manipulation: self-loop).
        Behavior.ADD_CONTACT: frozenset({(_I, _M), (_M, _I)}),
    }
)

#: Every edge of Fig. 4.2.
FIG_4_2_TRANSITIONS: frozenset[Edge] = frozenset().union(*BEHAVIOR_TRANSITIONS.values())

#: The operator releases falling while E1/E2/E3 holds: the released state's emergency stop in
#: the same tick, logged as the one edge falling -> stopping (cause: the emergency stop; the
#: stop's previous state is the operator's state). Not an edge of Fig. 4.2 by itself.
FALL_RELEASE_INTO_STOP: Edge = (_F, _S)

#: Edges driven by the nominal task (not safety behaviors): between operational states.
TASK_TRANSITIONS: frozenset[Edge] = frozenset(permutations(OPERATIONAL_STATES, 2))


def is_allowed(source: RobotState, target: RobotState, behavior: Behavior | None) -> bool:
    """True if ``behavior`` (``None`` = the nominal task) may move the robot source -> target."""
    if behavior is None:
        return (source, target) in TASK_TRANSITIONS
    if behavior is Behavior.EMERGENCY_STOP and (source, target) == FALL_RELEASE_INTO_STOP:
        return True
    return (source, target) in BEHAVIOR_TRANSITIONS.get(behavior, frozenset())
