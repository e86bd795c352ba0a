"""Footstep timing: which footsteps fall in the horizon."""

from __future__ import annotations

import numpy as np

from coexistence.gait.footsteps import PhaseKind
from coexistence.gait.ismpc.footstep_timing import INITIAL_STANCE, GaitClock, horizon_structure

CLOCK = GaitClock(n_single=20, n_double=10, n_samples=60, n_initial=30)


def test_touchdowns_and_phases():
    assert CLOCK.touchdown_sample(1) == 50 and CLOCK.touchdown_sample(2) == 80
    assert CLOCK.phase_kind(29) is PhaseKind.DOUBLE_SUPPORT
    assert CLOCK.phase_kind(30) is PhaseKind.SINGLE_SUPPORT
    assert CLOCK.phase_kind(50) is PhaseKind.DOUBLE_SUPPORT
    assert CLOCK.support_weights(55) == (1 - 1, 1, 0.5)
    assert CLOCK.support_weights(0) == (INITIAL_STANCE, INITIAL_STANCE, 0.0)


def test_weights_sum_to_one_and_decision_footsteps_are_those_touching_down():
    for sample in range(0, 200, 7):
        s = horizon_structure(CLOCK, sample)
        total = s.weight_free.sum(axis=1) + s.weight_fixed.sum(axis=1)
        np.testing.assert_allclose(total, 1.0)
        for r in s.free:
            j = s.step + r
            assert sample < CLOCK.touchdown_sample(j) <= sample + CLOCK.n_samples


def test_two_footsteps_in_a_steady_nao_horizon_and_periodic_keys():
    s = horizon_structure(CLOCK, 100)
    assert s.n_free == 2
    assert CLOCK.offset_key(100) == CLOCK.offset_key(130)
    a, b = horizon_structure(CLOCK, 100), horizon_structure(CLOCK, 130)
    assert a.free == b.free and b.step == a.step + 1
