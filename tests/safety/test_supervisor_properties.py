"""Property tests: random input streams of thousands of ticks, checked at every tick.

Each tick is checked with the model check's properties (``model_check.check_edge``) against
the memory before it; unlike the breadth-first search, a stream carries the real time, the
values the input monitor holds, the fault signature and the held operator button from tick to
tick. Over the whole run the log is checked too.
"""

from __future__ import annotations

import math
from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st

from coexistence.safety import (
    OPERATIONAL_STATES,
    EventKind,
    RobotState,
    SafetyInputs,
    SafetySupervisor,
    StopEvent,
    SupervisorConfig,
    TaskKind,
    Thresholds,
)

from .model_check import CONFIG, DOMAINS, DT, FAULTS, Effective, Input, check_edge

TH = Thresholds(d_stop=0.5, d_evasion=1.2, d_footstep=1.5, d_track=3.0)
NAMES = tuple(DOMAINS)
#: The model check's domains, weighted toward the values that keep the robot operational
#: (a stop needing the operator otherwise ends most streams early).
WEIGHTED = {
    **DOMAINS,
    "d": (5.0,) * 3 + DOMAINS["d"],
    "task": (TaskKind.NONE,) * 3 + DOMAINS["task"],
    "r": (0.1,) * 6 + DOMAINS["r"],
    "b": (0.9,) * 6 + DOMAINS["b"],
    "contact": ((False, None),) * 9 + DOMAINS["contact"],
    "release": (None,) * 3 + DOMAINS["release"],
    "f_ev": (True,) * 5 + DOMAINS["f_ev"],
    "ce": (False,) * 3 + DOMAINS["ce"],
    "speed": (0.0,) * 4 + DOMAINS["speed"],
}
segment = st.tuples(
    *(st.sampled_from(WEIGHTED[name]) for name in NAMES),
    st.sampled_from((None,) * 60 + tuple(FAULTS)),
    st.integers(min_value=1, max_value=40),
)
streams = st.lists(segment, min_size=60, max_size=90)


@settings(max_examples=30, deadline=None)
@given(streams)
def test_model_check_properties_hold_over_long_random_streams(segments: list[tuple]) -> None:  # type: ignore[type-arg]
    sup = SafetySupervisor(CONFIG)
    held = (0.0, 0.0, 1.0)  # what the monitor assumes before any sample
    t_last: float | None = None
    t = 0.0
    previous_fault = False
    produced = changes = ticks = 0
    for *values, fault, n in segments:
        for j in range(n):
            fault_now = fault if j == 0 else None  # a fault lasts one tick of the segment
            x = Input(**dict(zip(NAMES, values, strict=True)), fault=fault_now, held=held)
            if fault_now == "timestamp not increasing" and t_last is not None:
                stamp = t_last
            elif fault_now == "stale sample" and t_last is not None:
                stamp = t_last + 2.0
            else:
                stamp = t + DT
                if fault_now in ("timestamp not increasing", "stale sample"):
                    x = replace(x, fault=None)
            sample = replace(x.sample(stamp), timestamp=stamp)
            e = Effective.of(x)
            before = sup.snapshot()
            out = sup.tick(sample)
            after = sup.snapshot()
            accepted = x.fault != "timestamp not increasing"
            check_edge(before, e, out, after, stamp if accepted else t, not previous_fault)
            previous_fault = x.fault is not None
            if accepted:
                t = t_last = stamp
                corrupted = x.corrupted
                held = (
                    held[0] if corrupted == "d_uo" else x.d,
                    held[1] if corrupted == "r_fall" else x.r,
                    held[2] if corrupted == "l_battery" else x.b,
                )
            produced += len(out.events)
            changes += before.state is not out.state
            ticks += 1
    assert ticks >= 40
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
            st.sampled_from(
                (None, None, RobotState.IDLE, RobotState.MANIPULATION, RobotState.LOCOMOTION)
            ),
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
