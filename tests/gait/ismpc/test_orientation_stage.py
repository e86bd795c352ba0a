"""First stage (eq. 3.11) and its eq. 5.13 hook."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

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


def _reference(theta_0, m, omega, ts, theta_max, costs):
    """eq. 3.11 with the extra terms, independent of the code's matrix assembly: the cost is
    written from its definition (sums over the footsteps), its Hessian and gradient read off
    by evaluating it (exact for a quadratic), and the optimum found by enumerating which
    differences sit at +-theta_max (3^M equality-constrained solves, the cheapest feasible)."""

    def steps(theta):
        return np.diff(np.concatenate([[theta_0], theta]))

    def cost(theta):
        tracking = sum(((dj / ts) - omega) ** 2 for dj in steps(theta))
        return tracking + sum(c.weight * (theta[c.footstep] - c.target) ** 2 for c in costs)

    unit = np.eye(m)
    c0 = cost(np.zeros(m))
    h = np.array(
        [[cost(unit[i] + unit[j]) - cost(unit[i]) - cost(unit[j]) + c0 for j in range(m)]
         for i in range(m)]
    )  # fmt: skip
    g = np.array([(cost(unit[i]) - cost(-unit[i])) / 2.0 for i in range(m)])
    d = np.eye(m) - np.eye(m, k=-1)  # theta_j - theta_(j-1); theta_0 enters on the right
    e0 = np.zeros(m)
    e0[0] = theta_0
    best, best_cost = None, math.inf
    for pattern in np.array(np.meshgrid(*[[-1, 0, 1]] * m)).T.reshape(-1, m):
        rows = np.flatnonzero(pattern)
        kkt = np.block([[h, d[rows].T], [d[rows], np.zeros((len(rows), len(rows)))]])
        rhs = np.concatenate([-g, e0[rows] + pattern[rows] * theta_max])
        theta = np.linalg.solve(kkt, rhs)[:m]
        if np.all(np.abs(steps(theta)) <= theta_max + 1e-9) and cost(theta) < best_cost:
            best, best_cost = theta, cost(theta)
    return best


@settings(max_examples=60, deadline=None)
@given(
    theta_0=st.floats(-1.0, 1.0),
    m=st.integers(1, 4),
    omega=st.floats(-1.0, 1.0),
    theta_max=st.floats(0.05, 0.4),
    terms=st.lists(
        st.tuples(st.integers(0, 3), st.floats(0.0, 1e3), st.floats(-2.0, 2.0)), max_size=3
    ),
)
def test_extra_costs_give_the_optimum_of_the_definition(theta_0, m, omega, theta_max, terms):
    costs = [OrientationCost(j % m, w, target) for j, w, target in terms]
    theta = plan_orientations(
        theta_0, m, omega=omega, step_duration=0.3, theta_max=theta_max, extra_costs=costs
    )
    reference = _reference(theta_0, m, omega, 0.3, theta_max, costs)
    np.testing.assert_allclose(theta, reference, atol=1e-6)
