"""The model check of the supervisor (``model_check.py``): every reachable memory, every edge.

The default suite runs the reduced input abstraction, the slow suite the full one; both print
the number of memories, edges and the time (docs/supervisor.md reports them).
"""

from __future__ import annotations

import pytest

from coexistence.safety import (
    FALL_RELEASE_INTO_STOP,
    FIG_4_2_TRANSITIONS,
    TASK_TRANSITIONS,
    Behavior,
    RobotState,
    StopEvent,
)

from .model_check import Result, Violation, model_check
from .supervisor_mutants import MUTANTS, mutant

ID, M, L = RobotState.IDLE, RobotState.MANIPULATION, RobotState.LOCOMOTION
F, S = RobotState.FALLING, RobotState.STOPPING
SF, ES = Behavior.SAFE_FALL, Behavior.EMERGENCY_STOP
EV, AC = Behavior.EVASION, Behavior.ADD_CONTACT
TR, FS, SC = Behavior.VISUAL_TRACKING, Behavior.FOOTSTEP_ADAPTATION, Behavior.VELOCITY_FORCE_SCALING
E1, E2, E3 = StopEvent.E1, StopEvent.E2, StopEvent.E3
MW = StopEvent.MOTION_WHILE_STOPPED

#: The operational memory families ch. 4 allows with d_evasion < d_footstep < d_scale < d_track
#: (tracking only in idle; evasion inside d_evasion, so with scaling, or, triggered early by a
#: predicted approach, anywhere inside d_track; add contact in manipulation, from idle or from
#: manipulation), written from the thesis, not from a run.
FAMILIES = {
    (ID, frozenset()),
    (ID, frozenset({TR})),
    (M, frozenset()),
    (M, frozenset({SC})),
    (M, frozenset({AC})),
    (M, frozenset({AC, SC})),
    (L, frozenset()),
    (L, frozenset({SC})),
    (L, frozenset({FS, SC})),
    (L, frozenset({EV})),
    (L, frozenset({EV, SC})),
    (L, frozenset({EV, FS, SC})),
    (F, frozenset({SF})),
    (S, frozenset({ES})),
}


def _check_coverage(result: Result) -> None:
    families = {(key[0], key[1]) for key in result.keys}
    assert families == FAMILIES, "every memory family of ch. 4 is reached, and no other"
    stops = [key[3] for key in result.keys if key[0] is S]
    latched = {stop[0] for stop in stops}
    assert frozenset({E2, E3}) in latched, "E2 and E3 latched together"
    alone = {e for e in StopEvent if frozenset({e}) in latched}
    assert alone == set(StopEvent) - {MW}, "each stop event alone (motion only after a stop)"
    assert any(MW in events for events in latched)
    previous = {(stop[2], stop[3]) for stop in stops if E3 in stop[0]}
    assert (ID, None) in previous, "an E3 stop from idle"
    assert {(ID, None), (M, None), (L, None), (L, EV), (M, AC)} <= {(s[2], s[3]) for s in stops}
    behavior_edges = {(a, b) for a, b, behavior in result.transitions if behavior is not None}
    task_edges = {(a, b) for a, b, behavior in result.transitions if behavior is None}
    assert behavior_edges == FIG_4_2_TRANSITIONS | {FALL_RELEASE_INTO_STOP}
    assert task_edges == TASK_TRANSITIONS


def test_model_check_reduced_abstraction() -> None:
    result = model_check(reduced=True)
    print(
        f"model check (reduced): {result.memories} memories, {result.edges} edges, "
        f"{result.seconds:.1f} s"
    )
    _check_coverage(result)


@pytest.mark.slow
def test_model_check_full_abstraction() -> None:
    result = model_check(reduced=False)
    print(
        f"model check (full): {result.memories} memories, {result.edges} edges, "
        f"{result.seconds:.1f} s"
    )
    _check_coverage(result)


def test_model_check_finds_the_fall_release_gap_with_its_shortest_sequence() -> None:
    """The supervisor as it was before issue 20 (the fall release ignoring a stop condition)
    fails the check with a two-tick counterexample: fall, then release with a stop present."""
    (gap,) = [m for m in MUTANTS if m.name.startswith("fall release ignores")]
    with pytest.raises(Violation) as caught:
        model_check(mutant(gap).SafetySupervisor, reduced=True)
    message = str(caught.value)
    assert "shortest input sequence (2 ticks" in message
    lines = message.splitlines()
    assert "from idle" in lines[2] and "r_fall=0.9" in lines[2]
    assert "from falling" in lines[3] and "release=" in lines[3]
