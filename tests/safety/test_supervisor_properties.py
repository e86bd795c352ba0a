"""Property tests: random piecewise-constant input streams of thousands of ticks.

The invariants of sec. 4.3.1 are checked at every tick against the memory before the tick
(release rules, latching, priorities, allowed transitions), and over the whole run (the log).
"""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st

from coexistence.safety import (
    OPERATIONAL_STATES,
    EventKind,
    KinematicChain,
    RobotState,
    SafetyInputs,
    SafetySupervisor,
    StopEvent,
    SupervisorConfig,
    TaskKind,
)

from .supervisor_invariants import TH, check_case

D_UO = (0.3, 0.5, 0.8, 1.2, 1.35, 1.5, 2.0, 3.0, 5.0)
R_FALL = (0.1, 0.1, 0.1, 0.5, 0.9)
RELEASE = (None, None, RobotState.IDLE, RobotState.MANIPULATION, RobotState.LOCOMOTION)

segment = st.tuples(
    st.sampled_from(D_UO),
    st.sampled_from((-0.5, 0.0, 0.5)),
    st.sampled_from(R_FALL),
    st.sampled_from((0.05, 0.9, 0.9, 0.9)),
    st.sampled_from((None, None, None, KinematicChain.HEAD, KinematicChain.LEFT_LEG)),
    st.booleans(),
    st.sampled_from(tuple(TaskKind)),
    st.sampled_from(RELEASE),
    st.sampled_from((True, True, False)),
    st.booleans(),
    st.booleans(),
    st.integers(min_value=40, max_value=200),
)
streams = st.lists(segment, min_size=25, max_size=40)


def expand(segments: list[tuple]) -> list[SafetyInputs]:  # type: ignore[type-arg]
    """Piecewise-constant inputs at 100 Hz; the operator release lasts one tick."""
    out = []
    k = 0
    for d, rate, r, b, chain, f_cs, task, release, f_ev, ce, fa, n in segments:
        for j in range(n):
            out.append(
                SafetyInputs(
                    timestamp=0.01 * k,
                    d_uo=d,
                    d_uo_rate=rate,
                    r_fall=r,
                    l_battery=b,
                    f_uc=chain is not None,
                    contact_chain=chain,
                    f_cs=f_cs,
                    task=task,
                    operator_release=release if j == 0 else None,
                    f_evasion=f_ev,
                    contact_established=ce,
                    footsteps_adapted=fa,
                )
            )
            k += 1
    return out


@given(streams)
def test_invariants_hold_over_long_random_streams(segments: list[tuple]) -> None:  # type: ignore[type-arg]
    inputs = expand(segments)
    assert len(inputs) >= 1000
    sup = SafetySupervisor(SupervisorConfig(thresholds=TH))
    changes = 0
    produced = 0
    for x in inputs:
        before = sup.snapshot()
        out = sup.tick(x)
        after = sup.snapshot()
        check_case(before, x, out, after)
        changes += before.state is not out.state
        produced += len(out.events)
        if before.state is RobotState.STOPPING and out.state is RobotState.STOPPING:
            assert before.stop is not None and after.stop is not None
            assert after.stop.started_at == before.stop.started_at, "one latched stop"
    log = sup.event_log
    assert len(log) == produced, "every event is in the log, once"
    assert sum(e.kind is EventKind.STATE_CHANGED for e in log) == changes
    times = [e.time for e in log]
    assert times == sorted(times)


fault_value = st.sampled_from((1.0, 2.0, 0.3, 5.0, math.nan, math.inf, -1.0, None))


@given(
    st.lists(
        st.tuples(
            fault_value,
            st.sampled_from((0.1, 0.1, 0.5, math.nan, 1.5, None)),
            st.sampled_from((0.9, 0.9, -math.inf, None)),
            st.sampled_from((0.01, 0.01, 0.01, 0.0, -0.05, 0.5)),
            st.sampled_from(RELEASE),
            st.integers(min_value=40, max_value=80),
        ),
        min_size=25,
        max_size=40,
    )
)
def test_faulty_inputs_stop_and_never_raise(segments: list[tuple]) -> None:  # type: ignore[type-arg]
    ticks = [
        (d, r, b, dt if j == 0 else 0.01, rel if j == 0 else None)
        for d, r, b, dt, rel, n in segments
        for j in range(n)
    ]
    assert len(ticks) >= 1000
    sup = SafetySupervisor(SupervisorConfig(thresholds=TH))
    t = 0.0
    for d, r, b, dt, release in ticks:
        t += dt
        before = sup.snapshot()
        out = sup.tick(SafetyInputs(t, d, r, b, operator_release=release))
        if out.faults:
            if before.state is RobotState.FALLING:
                assert out.state is RobotState.FALLING, "no release while a fault is present"
            else:
                assert out.state in (RobotState.STOPPING, RobotState.FALLING)
            if out.state is RobotState.STOPPING:
                stop = sup.snapshot().stop
                assert stop is not None and StopEvent.INPUT_FAULT in stop.events
        if (
            before.stop is not None
            and StopEvent.INPUT_FAULT in before.stop.events
            and out.state in OPERATIONAL_STATES
        ):
            assert out.state is release, "a fault stop is released only by the operator"
    fault_ticks = [e for e in sup.event_log if e.kind is EventKind.FAULT_DETECTED]
    assert all(e.faults for e in fault_ticks)
