"""Exhaustive check of the state machine: every supervisor state x every discretised input.

Each case restores a memory snapshot, applies one tick and checks the invariants of sec. 4.3.1.
The transitions seen are collected: every Fig. 4.2 edge must be reached, and no other.
"""

from __future__ import annotations

import itertools
import math

from coexistence.safety import (
    BEHAVIOR_TRANSITIONS,
    FIG_4_2_TRANSITIONS,
    TASK_TRANSITIONS,
    Behavior,
    EventKind,
    KinematicChain,
    RobotState,
    SafetyInputs,
    SafetySupervisor,
    StopEvent,
    StopStatus,
    SupervisorConfig,
    SupervisorState,
    TaskKind,
)

from .supervisor_invariants import TH, check_case, expected_action

ID, M, L = RobotState.IDLE, RobotState.MANIPULATION, RobotState.LOCOMOTION
F, S = RobotState.FALLING, RobotState.STOPPING
EV, AC = Behavior.EVASION, Behavior.ADD_CONTACT
TR, FS, SC = Behavior.VISUAL_TRACKING, Behavior.FOOTSTEP_ADAPTATION, Behavior.VELOCITY_FORCE_SCALING

T0 = 10.0  # time of the restored snapshot, s
T1 = 10.01  # time of the checked tick, s

# Discretised inputs: every distance area and every threshold value (strict inequalities).
D_UO = (0.3, 0.5, 0.8, 1.2, 1.35, 1.5, 2.0, 3.0, 5.0)
D_UO_RATE = (-0.5, 0.5)
R_FALL = (0.1, 0.5, 0.9)  # below r_fall_low, between, above r_fall_high
L_BATTERY = (0.05, 0.9)  # low, ok
CONTACT = (None, KinematicChain.LEFT_ARM, KinematicChain.RIGHT_LEG)  # none, upper, lower body
F_CS = (False, True)
TASKS = tuple(TaskKind)
RELEASE = (None, ID, M, L)
F_EVASION = (True, False)
CONTACT_ESTABLISHED = (False, True)
INPUT_DIMENSIONS = (
    D_UO,
    D_UO_RATE,
    R_FALL,
    L_BATTERY,
    CONTACT,
    F_CS,
    TASKS,
    RELEASE,
    F_EVASION,
    CONTACT_ESTABLISHED,
)


def all_snapshots() -> list[SupervisorState]:
    """The supervisor memories checked: every state, with the behaviors and latched stops that
    change how it reacts (holding behavior and its return state, boundary hysteresis of the
    self-loop behaviors, each kind of stop release, each interrupted behavior)."""
    no = frozenset()
    snaps = [SupervisorState(ID, no, time=T0), SupervisorState(ID, frozenset({TR}), time=T0)]
    snaps += [
        SupervisorState(M, no, time=T0),
        SupervisorState(M, frozenset({SC}), time=T0),
        SupervisorState(M, frozenset({AC}), holding_return=ID, time=T0),
        SupervisorState(M, frozenset({AC, SC}), holding_return=M, time=T0),
    ]
    for active in (no, {SC}, {FS}, {SC, FS}):
        snaps.append(SupervisorState(L, frozenset(active), time=T0))
    for active in ({EV}, {EV, SC, FS}):
        snaps.append(SupervisorState(L, frozenset(active), holding_return=ID, time=T0))
    snaps.append(SupervisorState(F, frozenset({Behavior.SAFE_FALL}), time=T0))
    e1, e2, e3 = StopEvent.E1, StopEvent.E2, StopEvent.E3
    stops = [({e1}, prev) for prev in ((ID, None, None), (M, None, None), (L, None, None))]
    stops += [({e1}, (L, EV, ID)), ({e1}, (M, AC, ID))]
    stops += [({e2}, (ID, None, None)), ({e2}, (M, None, None)), ({e2}, (L, None, None))]
    stops += [({e3}, (M, None, None)), ({StopEvent.INPUT_FAULT}, (L, None, None))]
    stops += [({e1, e2}, (ID, None, None)), ({StopEvent.EVASION_INFEASIBLE}, (L, EV, ID))]
    for events, (state, behavior, back) in stops:
        action = expected_action(state, SafetyInputs(0.0, 1.0, 0.0, 1.0, f_uc=e2 in events))
        stop = StopStatus(
            frozenset(events),
            action,
            state,
            T0 - 1.0,
            previous_behavior=behavior,
            previous_return=back,
        )
        snaps.append(SupervisorState(S, frozenset({Behavior.EMERGENCY_STOP}), stop=stop, time=T0))
    return snaps


def test_exhaustive_state_machine() -> None:
    sup = SafetySupervisor(SupervisorConfig(thresholds=TH))
    snapshots = all_snapshots()
    inputs = [
        SafetyInputs(
            timestamp=T1,
            d_uo=d,
            d_uo_rate=rate,
            r_fall=r,
            l_battery=b,
            f_uc=chain is not None,
            contact_chain=chain,
            f_cs=f_cs,
            task=task,
            operator_release=release,
            f_evasion=f_ev,
            contact_established=ce,
        )
        for d, rate, r, b, chain, f_cs, task, release, f_ev, ce in itertools.product(
            *INPUT_DIMENSIONS
        )
    ]
    seen: set[tuple[RobotState, RobotState, Behavior | None]] = set()
    cases = 0
    for snap in snapshots:
        for x in inputs:
            sup.restore(snap)
            out = sup.tick(x)
            check_case(snap, x, out, sup.snapshot())
            for e in out.events:
                if e.kind is EventKind.STATE_CHANGED:
                    seen.add((e.from_state, e.to_state, e.behavior))
            cases += 1
    expected_cases = len(snapshots) * math.prod(len(dim) for dim in INPUT_DIMENSIONS)
    print(f"exhaustive state-machine check: {cases} cases ({len(snapshots)} supervisor states)")
    assert cases == expected_cases

    behavior_edges = {(a, b) for a, b, behavior in seen if behavior is not None}
    task_edges = {(a, b) for a, b, behavior in seen if behavior is None}
    assert behavior_edges == FIG_4_2_TRANSITIONS, "every Fig. 4.2 transition is reachable"
    assert task_edges == TASK_TRANSITIONS
    for a, b, behavior in seen:
        if behavior is not None:
            assert (a, b) in BEHAVIOR_TRANSITIONS[behavior], "no other transition exists"
