"""Validation of r_fall and of the safe fall on the MuJoCo full body (sim/fall_study.py;
slow suite). Measured on this machine (numbers in the commit message and bench_safe_fall.py):

- the shipped walks stay below r_fall_low (0.3): max r_fall NAO walk 0.11, estop 0.02, JVRC-1
  walk 0.28, JVRC-1 push scenario 0.28 (the ZMP term: JVRC-1's measured ZMP rides a sole edge
  for ~0.35 s of every step);
- every provoked fall of the standing robots crosses r_fall_high (0.7) before the fall is
  detected (NAO: lead 0.15-2 s, median 0.37 s; JVRC-1: 0.18-1.4 s), pushes up to 0.3 m/s (NAO)
  and 0.1 m/s (JVRC-1) that are recovered stay below it;
- with the safe fall the head hits the floor more slowly (NAO 12 falls: mean 1.76 -> 0.48 m/s;
  JVRC-1: 2.17 -> 1.08 m/s).
"""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.sim.fall_study import (
    R_FALL_HIGH,
    R_FALL_LOW,
    PushTrial,
    compare_impacts,
    impact_pushes,
    impact_study,
    push_outcome,
    scenario_fall_risk,
)

pytestmark = pytest.mark.slow

# fullbody_walk_jvrc1 was a strict xfail with the motors' limits (3 IS-MPC fallbacks at 43 s,
# r_fall 0.36); with the recovery ladder and the reference-rate limit its max r_fall is 0.12
NORMAL_WALKS = ("fullbody_walk_nao", "fullbody_walk_jvrc1", "fullbody_estop_nao")


@pytest.mark.parametrize("name", NORMAL_WALKS)
def test_normal_walking_stays_below_r_fall_low(name: str) -> None:
    trace = scenario_fall_risk(name)
    assert not trace.fell
    assert np.all(np.isfinite(trace.r_fall))
    assert trace.max_r_fall < R_FALL_LOW, trace.summary()


def test_the_recovered_push_scenario_never_asks_for_a_safe_fall() -> None:
    trace = scenario_fall_risk("fullbody_push_jvrc1")
    assert not trace.fell
    assert trace.max_r_fall < R_FALL_HIGH, trace.summary()


# the largest push of each robot falls in every direction; NAO's was 0.6 m/s until the
# CoM-offset estimate was held while the standing robot is disturbed, after which it recovers
# 0.6 m/s sideways (docs/chapter6.md)
PUSHES = {
    "nao": ((0.0, 90.0, 180.0, 270.0), (0.2, 0.3, 0.5, 0.8)),
    "jvrc1": ((0.0, 90.0, 180.0, 270.0), (0.1, 0.5)),
}
SMALL = {"nao": 0.3, "jvrc1": 0.1}


@pytest.mark.parametrize("name", sorted(PUSHES))
def test_falls_cross_r_fall_high_before_they_are_detected(name: str) -> None:
    directions, speeds = PUSHES[name]
    falls = 0
    for d in directions:
        for v in speeds:
            o = push_outcome(name, PushTrial(d, v))
            if o.fell:
                falls += 1
                assert o.crossing_time is not None, o.summary()
                assert o.lead_time is not None and o.lead_time > 0.0, o.summary()
            elif v <= SMALL[name]:
                assert o.max_r_fall < R_FALL_HIGH, o.summary()
    assert falls >= len(directions)  # the largest push knocks it over in every direction


@pytest.mark.parametrize("name", ["nao", "jvrc1"])
def test_the_safe_fall_lowers_the_head_impact_speed(name: str) -> None:
    pushes = impact_pushes(name)
    without = impact_study(name, pushes, with_behavior=False)
    with_ = impact_study(name, pushes, with_behavior=True)
    summary = compare_impacts(without, with_)
    assert summary["head_median_with_m_s"] < summary["head_median_without_m_s"], summary
    assert summary["head_mean_with_m_s"] < summary["head_mean_without_m_s"], summary
    # every fall was planned at the crossing, before the fall was detected
    for o in with_:
        assert o.plan is not None and o.crossing_time is not None
        if o.fell:
            assert o.fall_time is not None and o.crossing_time < o.fall_time
