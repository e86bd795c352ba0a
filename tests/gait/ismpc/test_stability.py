"""Stability constraint (eq. 3.15) derived from the boundedness condition (eq. 3.8)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from coexistence.gait.ismpc.footstep_timing import GaitClock
from coexistence.gait.ismpc.parameters import TailKind
from coexistence.gait.ismpc.stability import (
    anticipative_tail,
    mirrors_lateral_tail,
    stability_row,
    stability_rows,
)

ETA, DELTA, N = math.sqrt(9.81 / 0.26), 0.01, 60


def test_truncated_weights_are_the_horizon_integral():
    w = stability_row(ETA, DELTA, N, TailKind.TRUNCATED)
    for i in (0, 17, 59):
        exact = quad(lambda t: math.exp(-ETA * t), i * DELTA, (i + 1) * DELTA)[0]
        assert w[i] == pytest.approx(exact, rel=1e-10)


def test_periodic_weights_are_eq_3_15():
    w = stability_row(ETA, DELTA, N, TailKind.PERIODIC)
    i = np.arange(1, N + 1)
    printed = (
        (1 / ETA)
        * (1 - math.exp(-DELTA * ETA))
        / (1 - math.exp(-N * DELTA * ETA))
        * np.exp(-(i - 1) * DELTA * ETA)
    )
    np.testing.assert_allclose(w, printed, rtol=1e-12)
    zdot = np.random.default_rng(0).normal(size=N)  # repeated forever
    periods = sum(math.exp(-ETA * N * DELTA * p) for p in range(200))
    truncated = stability_row(ETA, DELTA, N, TailKind.TRUNCATED)
    assert w @ zdot == pytest.approx(periods * (truncated @ zdot), rel=1e-12)


def test_anticipative_tail_integrates_the_conjectured_zmp_velocity():
    clock = GaitClock(n_single=20, n_double=10, n_samples=N, n_initial=30)
    sample, vx = 95, 0.1
    tail = anticipative_tail(
        eta=ETA,
        delta=DELTA,
        clock=clock,
        sample=sample,
        step_yaw=0.0,
        step_side=1,
        vx=vx,
        vy=0.0,
        yaw_per_step=0.0,
        lateral_distance=0.125,
        step_duration=0.3,
    )
    # x: every double support beyond the horizon moves the ZMP by vx T_s at vx T_s / T_ds
    t_h = N * DELTA
    total = 0.0
    for j in range(1, 60):
        a = (clock.touchdown_sample(j) - sample) * DELTA
        b = a + 0.1
        if b <= t_h:
            continue
        lo = max(a, t_h)
        total += vx * 0.3 / 0.1 * (math.exp(-ETA * lo) - math.exp(-ETA * b)) / ETA
    assert tail[0] == pytest.approx(total, rel=1e-9)


def _tail(vx: float, vy: float, **box: float) -> np.ndarray:
    clock = GaitClock(n_single=20, n_double=10, n_samples=N, n_initial=30)
    return anticipative_tail(
        eta=ETA,
        delta=DELTA,
        clock=clock,
        sample=95,
        step_yaw=0.05,
        step_side=-1,
        vx=vx,
        vy=vy,
        yaw_per_step=0.05,
        lateral_distance=0.125,
        step_duration=0.3,
        **box,
    )


def test_anticipative_tail_clips_conjectured_steps_to_the_footstep_box():
    """At 0.3 m/s a NAO step would be v_x T_s = 0.09 m, beyond x_f^max = 0.05 m (eq. 3.14):
    the tail conjectures the largest feasible step instead, i.e. the tail of v_x = 0.05 / T_s
    (and of v_y = 0.025 / T_s laterally)."""
    box = {"feasibility_x": 0.05, "feasibility_y": 0.025}
    clipped = _tail(0.3, -0.2, **box)
    expected = _tail(0.05 / 0.3, -0.025 / 0.3)
    np.testing.assert_allclose(clipped, expected, rtol=1e-12)
    assert np.abs(_tail(0.3, -0.2) - clipped).max() > 1e-4  # the unclipped tail differs
    np.testing.assert_allclose(_tail(0.1, 0.05, **box), _tail(0.1, 0.05), rtol=1e-12)


def test_mirrored_periodic_row_sums_the_alternating_series():
    """T_h an odd number of steps: the lateral ZMP velocities of the next T_h are the
    horizon's mirrored (a gait period is two steps), so the tail alternates in sign."""
    assert mirrors_lateral_tail(30, 30, TailKind.PERIODIC)
    assert not mirrors_lateral_tail(60, 30, TailKind.PERIODIC)
    assert not mirrors_lateral_tail(50, 30, TailKind.PERIODIC)
    assert not mirrors_lateral_tail(30, 30, TailKind.ANTICIPATIVE)
    rows = stability_rows(ETA, DELTA, 30, TailKind.PERIODIC, n_step=30)
    truncated = stability_row(ETA, DELTA, 30, TailKind.TRUNCATED)
    zdot = np.random.default_rng(1).normal(size=30)
    decay = math.exp(-ETA * 30 * DELTA)
    alternating = sum((-decay) ** p for p in range(200))
    assert rows[1] @ zdot == pytest.approx(alternating * (truncated @ zdot), rel=1e-12)
    np.testing.assert_array_equal(rows[0], stability_row(ETA, DELTA, 30, TailKind.PERIODIC))
    same = stability_rows(ETA, DELTA, 60, TailKind.PERIODIC, n_step=30)
    np.testing.assert_array_equal(same[0], same[1])
