"""The edges of Fig. 4.2 and of the nominal task."""

from coexistence.safety import (
    BEHAVIOR_TRANSITIONS,
    FIG_4_2_TRANSITIONS,
    TASK_TRANSITIONS,
    Behavior,
    RobotState,
    is_allowed,
)

ID, M, L = RobotState.IDLE, RobotState.MANIPULATION, RobotState.LOCOMOTION
F, S = RobotState.FALLING, RobotState.STOPPING


def test_fig_4_2_edges() -> None:
    assert len(FIG_4_2_TRANSITIONS) == 17
    assert all(a is not b for a, b in FIG_4_2_TRANSITIONS), "self-loops are not transitions"
    assert (F, S) not in FIG_4_2_TRANSITIONS, "no emergency stop from falling"
    assert {(a, b) for a, b in FIG_4_2_TRANSITIONS if b is F} == {(ID, F), (M, F), (L, F), (S, F)}
    assert BEHAVIOR_TRANSITIONS[Behavior.EVASION] == {(ID, L), (L, ID)}
    assert BEHAVIOR_TRANSITIONS[Behavior.ADD_CONTACT] == {(ID, M), (M, ID)}


def test_task_edges_only_between_operational_states() -> None:
    assert len(TASK_TRANSITIONS) == 6
    assert is_allowed(ID, L, None) and not is_allowed(ID, S, None)
    assert not is_allowed(M, L, Behavior.EVASION)
    assert not is_allowed(L, M, Behavior.ADD_CONTACT)
    assert not is_allowed(ID, L, Behavior.VISUAL_TRACKING)
