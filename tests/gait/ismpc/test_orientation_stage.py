"""First stage (eq. 3.11) and its eq. 5.13 hook."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coexistence.gait.ismpc.orientation_stage import OrientationCost, plan_orientations


def test_closed_form_tracks_omega():
    theta = plan_orientations(0.1, 3, omega=0.2, step_duration=0.3, theta_max=math.pi / 16)
    np.testing.assert_allclose(theta, 0.1 + 0.06 * np.arange(1, 4))


def test_clipped_to_theta_max():
    theta = plan_orientations(0.0, 2, omega=5.0, step_duration=0.3, theta_max=0.1)
    np.testing.assert_allclose(theta, [0.1, 0.2])


def test_extra_cost_pulls_towards_target_within_theta_max():
    free = plan_orientations(0.0, 2, omega=0.0, step_duration=0.3, theta_max=0.2)
    pulled = plan_orientations(
        0.0,
        2,
        omega=0.0,
        step_duration=0.3,
        theta_max=0.2,
        extra_costs=[OrientationCost(1, 1e4, 1.0)],
    )
    assert np.all(free == 0.0)
    assert pulled[1] == pytest.approx(0.4, abs=1e-6)  # two steps of theta_max
    assert np.all(np.abs(np.diff(np.concatenate([[0.0], pulled]))) <= 0.2 + 1e-9)
