"""Closed-form bounded CoM (eq. 3.7-3.9).

The bound checked here: with S = max |ZMP slope| and A = |x_s(t_0) - z(t_0)|,
x_u(t) - z(t) = eta * int_0^inf exp(-eta u) (z(t + u) - z(t)) du, and |z(t + u) - z(t)| <= S u,
so |x_u - z| <= S / eta. The stable part x_s - z is a convex combination (weights
exp(-eta (t - t_0)) and 1 - exp(-eta (t - t_0))) of A and of a term bounded by S / eta in the same
way, so |x_s - z| <= max(A, S / eta). Hence |x_c - z| = |(x_u - z) + (x_s - z)| / 2
<= (S / eta + max(A, S / eta)) / 2.
"""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from hypothesis import given
from hypothesis import strategies as st

from coexistence.errors import ParameterError
from coexistence.gait.closed_form import BoundedComTrajectory
from coexistence.gait.footsteps import FootstepPlan, Side, plan_along_poses, straight_walk_poses
from coexistence.gait.lipm import LipModel
from coexistence.gait.timing import GaitTiming
from coexistence.gait.zmp import PiecewiseLinearZmp, zmp_from_plan

from .plans import random_plans

ETA = LipModel(com_height=0.26).eta


def reference_bvp(
    zmp: PiecewiseLinearZmp, c0: np.ndarray, t_end: float, h: float
) -> tuple[np.ndarray, np.ndarray]:
    """Independent solution: the two-point boundary problem c'' = eta^2 (c - z), c(t_0) = c0,
    c(t_end) = z(t_end) (at rest over the last ZMP), by second-order finite differences on a
    uniform grid (a sparse tridiagonal solve)."""
    t = np.arange(zmp.times[0], t_end + h / 2, h)
    n = t.size
    z = zmp.evaluate(t)
    inner = n - 2
    main = np.full(inner, -2.0 / h**2 - ETA**2)
    off = np.full(inner - 1, 1.0 / h**2)
    a = sp.diags([off, main, off], [-1, 0, 1], format="csc")
    c = np.empty((n, 2))
    for axis in range(2):
        rhs = -(ETA**2) * z[1:-1, axis]
        rhs[0] -= c0[axis] / h**2
        rhs[-1] -= z[-1, axis] / h**2
        c[1:-1, axis] = spla.spsolve(a, rhs)
        c[0, axis], c[-1, axis] = c0[axis], z[-1, axis]
    return t, c


def test_constant_zmp_gives_com_at_rest_on_it() -> None:
    zmp = PiecewiseLinearZmp(np.array([0.0]), np.array([[0.3, -0.2]]))
    s = BoundedComTrajectory(zmp, ETA).sample(np.linspace(0, 5, 11))
    np.testing.assert_allclose(s.com, [[0.3, -0.2]] * 11, atol=1e-15)
    np.testing.assert_allclose(s.com_velocity, 0.0, atol=1e-15)


def test_single_ramp_matches_analytic_unstable_component() -> None:
    """ZMP ramp 0 -> 1 over [0, T]: x_u(t) = z(t) + s/eta (1 - exp(-eta (T - t))) on [0, T]."""
    big_t = 2.0
    zmp = PiecewiseLinearZmp(np.array([0.0, big_t]), np.array([[0.0, 0.0], [1.0, 0.5]]))
    traj = BoundedComTrajectory(zmp, ETA)
    t = np.linspace(0.0, big_t, 50)
    xu, _ = traj.components(t)
    slope = np.array([0.5, 0.25])
    expected = zmp.evaluate(t) + slope / ETA * (1.0 - np.exp(-ETA * (big_t - t)))[:, None]
    np.testing.assert_allclose(xu, expected, atol=1e-14)


def walk_plan(n: int = 10) -> FootstepPlan:
    poses = straight_walk_poses(n, 0.08, turn_per_step=0.05)
    return plan_along_poses(
        poses,
        first_support=Side.RIGHT,
        step_width=0.1,
        timing=GaitTiming(0.425, 0.122),
        start_time=1.0,
    )


def test_satisfies_lip_ode_along_whole_trajectory() -> None:
    """Finite differences of the closed form reproduce c' and c'' = eta^2 (c - z) (eq. 3.1)."""
    plan = walk_plan()
    traj = BoundedComTrajectory(zmp_from_plan(plan, settle_time=1.0), ETA)
    h = 1e-4
    t = np.linspace(0.0, plan.end_time + 2.0, 3001)[1:]
    s0, sp_, sm = traj.sample(t), traj.sample(t + h), traj.sample(t - h)
    velocity_fd = (sp_.com - sm.com) / (2 * h)
    acceleration_fd = (sp_.com - 2 * s0.com + sm.com) / h**2
    np.testing.assert_allclose(velocity_fd, s0.com_velocity, atol=1e-7)
    np.testing.assert_allclose(acceleration_fd, ETA**2 * (s0.com - s0.zmp), atol=1e-4)


@given(st.integers(1, 12), st.integers(0, 2**31 - 1))
def test_equals_independent_boundary_value_solution(n_knots: int, seed: int) -> None:
    """Constant, ramp and random piecewise-linear ZMP profiles against the FD solution."""
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.05, 0.6, n_knots)) - 0.05
    points = rng.uniform(-0.1, 0.1, (n_knots, 2))
    zmp = PiecewiseLinearZmp(times, points)
    c0 = points[0] + rng.uniform(-0.02, 0.02, 2)
    t_end = times[-1] + 4.0
    t_ref, c_ref = reference_bvp(zmp, c0, t_end, h=2e-4)
    c = BoundedComTrajectory(zmp, ETA, c0).sample(t_ref).com
    np.testing.assert_allclose(c, c_ref, atol=2e-6)


@given(random_plans(max_steps=500))
def test_bounded_and_at_rest_for_long_random_plans(plan: FootstepPlan) -> None:
    traj = BoundedComTrajectory(zmp_from_plan(plan), ETA)
    t = np.linspace(plan.start_time, plan.end_time + 3.0, 4000)
    s = traj.sample(t)
    assert np.all(np.isfinite(s.com)) and np.all(np.isfinite(s.com_velocity))
    assert np.max(np.abs(s.com - s.zmp)) <= traj.abs_deviation_bound() + 1e-12
    final = traj.sample([plan.end_time + 3.0])
    rest = 0.5 * (plan.foot(plan.n_steps - 1).position + plan.foot(plan.n_steps).position)
    np.testing.assert_allclose(final.com[0], rest, atol=1e-5)
    np.testing.assert_allclose(final.com_velocity[0], 0.0, atol=1e-4)


def test_500_step_walk_has_no_blow_up() -> None:
    plan = plan_along_poses(
        straight_walk_poses(500, 0.08),
        first_support=Side.LEFT,
        step_width=0.1,
        timing=GaitTiming(0.2, 0.1),
    )
    traj = BoundedComTrajectory(zmp_from_plan(plan), ETA)
    s = traj.sample(np.linspace(0.0, plan.end_time + 2.0, 20000))
    assert np.max(np.abs(s.com - s.zmp)) <= traj.abs_deviation_bound()
    assert s.com[-1, 0] == pytest.approx(0.08 * 499, abs=1e-6)  # 499 advancing steps


def test_initial_velocity_is_set_by_boundedness() -> None:
    """eq. 3.8: x_c(t_0) + x_c'(t_0) / eta equals the discounted future ZMP."""
    plan = walk_plan()
    zmp = zmp_from_plan(plan)
    traj = BoundedComTrajectory(zmp, ETA)
    tau = np.linspace(zmp.times[0], zmp.times[-1] + 5.0, 400001)
    weights = ETA * np.exp(-ETA * (tau - tau[0]))
    integral = np.trapezoid(weights[:, None] * zmp.evaluate(tau), tau, axis=0)
    np.testing.assert_allclose(traj.initial_com + traj.initial_velocity / ETA, integral, atol=1e-7)


def test_rejects_bad_inputs() -> None:
    zmp = PiecewiseLinearZmp(np.array([0.0, 1.0]), np.zeros((2, 2)))
    with pytest.raises(ParameterError, match="eta"):
        BoundedComTrajectory(zmp, -1.0)
    with pytest.raises(ParameterError, match="initial_com"):
        BoundedComTrajectory(zmp, ETA, np.array([np.nan, 0.0]))
    with pytest.raises(ParameterError, match="first ZMP knot"):
        BoundedComTrajectory(zmp, ETA).sample([-1.0])
    with pytest.raises(ParameterError, match="strictly increasing"):
        PiecewiseLinearZmp(np.array([0.0, 0.0]), np.zeros((2, 2)))
    with pytest.raises(ParameterError, match="finite"):
        PiecewiseLinearZmp(np.array([0.0, np.nan]), np.zeros((2, 2)))


def test_rest_start_moves_the_first_knot_so_the_com_starts_at_rest() -> None:
    from coexistence.gait.closed_form import rest_start_zmp

    plan = plan_along_poses(
        straight_walk_poses(6, 0.08),
        first_support=Side.RIGHT,
        step_width=0.1,
        timing=GaitTiming(0.425, 0.122),
        initial_double_support=0.3,
    )
    zmp = zmp_from_plan(plan)
    assert np.max(np.abs(BoundedComTrajectory(zmp, ETA).initial_velocity)) > 0.05
    c0 = zmp.points[0]
    shifted, z0 = rest_start_zmp(zmp, ETA, c0)
    traj = BoundedComTrajectory(shifted, ETA, c0)
    np.testing.assert_allclose(traj.initial_velocity, 0.0, atol=1e-12)
    np.testing.assert_allclose(shifted.points[1:], zmp.points[1:])
    # The anticipatory shift is towards the swing foot (left, +y) and inside the stance.
    assert 0.0 < z0[1] < 0.05 + 0.044
