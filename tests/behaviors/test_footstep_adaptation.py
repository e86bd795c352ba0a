"""Footstep adaptation (eq. 5.13/5.14): the weight, the tangent, the half-plane, a closed loop."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from coexistence.behaviors.footstep_adaptation import (
    FootstepAdaptation,
    FootstepAdaptationParameters,
    avoidance_heading,
    obstacle_term,
    obstacle_weight,
    relaxed_point_b,
    sole_circumradius,
    sole_clearance,
)
from coexistence.errors import ParameterError
from coexistence.gait.ismpc import IsMpc, SolverChoice
from coexistence.gait.lipm import LipState, propagate
from coexistence.gait.locomotion import SolveStatus, VelocityReference
from coexistence.robots.nao import NAO_MPC
from coexistence.world.frames import wrap_angle
from coexistence.world.shapes import Disc, Polygon, Segment

PARAMS = FootstepAdaptationParameters(k_obs=0.05, safety_distance=0.05, sole_radius=0.09)


def test_weight_is_one_ahead_and_zero_behind() -> None:
    assert obstacle_weight(0.0) == 1.0
    assert obstacle_weight(math.pi / 2) == pytest.approx(0.0, abs=1e-15)
    assert obstacle_weight(math.pi) == 0.0
    assert obstacle_weight(-2.0) == 0.0
    assert obstacle_weight(math.pi / 3) == pytest.approx(0.5)


@given(
    st.floats(-3.0, 3.0),
    st.floats(-math.pi, math.pi),
    st.floats(0.2, 1.0),
)
@settings(max_examples=100, deadline=None)
def test_obstacle_term_vanishes_behind_the_robot(heading: float, bearing: float, d: float) -> None:
    """Any obstacle in the rear half-plane has w = 0, hence no eq. 5.13 term."""
    centre = d * np.array([math.cos(heading + bearing), math.sin(heading + bearing)])
    term = obstacle_term(Disc(centre, 0.1), np.zeros(2), heading, PARAMS)
    if abs(term.bearing) >= math.pi / 2:
        assert term.cost_weight == 0.0
    else:
        assert term.cost_weight > 0.0
        assert term.cost_weight == pytest.approx(0.05 * math.cos(term.bearing) / term.distance**2)
    hooks = FootstepAdaptation(PARAMS).hooks(np.zeros(2), heading, [Disc(centre, 0.1)], 2)
    if abs(term.bearing) >= math.pi / 2:
        assert hooks.orientation_costs == ()
    assert len(hooks.half_planes) == 2  # the constraint is kept behind the robot too


@given(st.floats(-math.pi, math.pi), st.floats(-1.5, 1.5))
def test_avoidance_heading_is_the_forward_tangent(heading: float, bearing: float) -> None:
    theta_obs = heading + bearing
    theta_avo = avoidance_heading(theta_obs, heading)
    assert abs(abs(wrap_angle(theta_avo - theta_obs)) - math.pi / 2) < 1e-9
    assert math.cos(theta_avo - heading) >= -1e-12  # points forwards
    assert abs(theta_avo - heading) <= math.pi + 1e-12  # unwrapped next to the heading
    if bearing > 1e-9:  # obstacle on the left: turn right
        assert wrap_angle(theta_avo - heading) < 0.0


def test_half_plane_geometry_for_a_disc() -> None:
    term = obstacle_term(Disc(np.array([1.0, 0.0]), 0.2), np.zeros(2), 0.0, PARAMS)
    np.testing.assert_allclose(term.closest_point, [0.8, 0.0])
    np.testing.assert_allclose(term.normal, [-1.0, 0.0])
    np.testing.assert_allclose(term.point_b, [0.8 - 0.05 - 0.09, 0.0])
    assert term.distance == pytest.approx(0.8)
    assert term.margin([0.0, 0.0]) == pytest.approx(0.66)
    assert term.margin([0.7, 0.3]) < 0.0


@pytest.mark.parametrize(
    "shape",
    [
        Disc(np.array([0.7, 0.3]), 0.15),
        Segment(np.array([0.5, -1.0]), np.array([0.6, 1.0]), 0.05),
        Polygon(np.array([[0.5, 0.2], [0.9, 0.2], [0.9, 0.6], [0.5, 0.6]])),
    ],
)
@given(x=st.floats(-1.0, 1.0), y=st.floats(-1.0, 1.0), yaw=st.floats(-math.pi, math.pi))
@settings(max_examples=60, deadline=None)
def test_a_sole_allowed_by_the_half_plane_keeps_lambda(
    shape: Disc | Segment | Polygon, x: float, y: float, yaw: float
) -> None:
    """Convex obstacle: any sole whose centre obeys eq. 5.14 is at least lambda away."""
    mpc = NAO_MPC
    params = FootstepAdaptationParameters.for_mpc(mpc, safety_distance=0.05)
    term = obstacle_term(shape, np.zeros(2), 0.0, params)
    if term.margin([x, y]) >= 0.0:
        assert sole_clearance([(x, y, yaw)], mpc.foot, [shape]) >= 0.05 - 1e-9


def test_a_stance_inside_the_half_plane_moves_b_back_to_it() -> None:
    params = FootstepAdaptationParameters(safety_distance=0.1, sole_radius=0.1)
    disc = Disc(np.array([1.0, 0.0]), 0.2)
    term = obstacle_term(disc, np.array([0.0, 0.0]), 0.0, params)  # B = (0.6, 0), n = (-1, 0)
    np.testing.assert_allclose(term.point_b, [0.6, 0.0])
    clear = np.array([[0.5, 0.05], [0.4, -0.05]])
    np.testing.assert_allclose(relaxed_point_b(term, clear), [0.6, 0.0])  # the thesis's B
    inside = np.array([[0.7, 0.05], [0.55, -0.05]])  # the left foot 0.1 m past B
    b = relaxed_point_b(term, inside)
    np.testing.assert_allclose(b, [0.7, 0.0])
    assert min(term.normal @ (f - b) for f in inside) == pytest.approx(0.0)  # feasible now
    hooks = FootstepAdaptation(params).hooks(np.zeros(2), 0.0, [disc], 3, stance=inside)
    assert all(np.allclose(h.point, [0.7, 0.0]) for h in hooks.half_planes)
    assert len(hooks.half_planes) == 3
    # steps of 0.04 m: footstep j may be (j + 1) 0.04 m short of the stance's 0.1 m shortfall
    np.testing.assert_allclose(relaxed_point_b(term, inside, 0.04), [0.66, 0.0])
    np.testing.assert_allclose(relaxed_point_b(term, inside, 0.1), [0.6, 0.0])  # recoverable
    reach = dataclasses.replace(params, step_reach=0.04)
    planes = FootstepAdaptation(reach).hooks(np.zeros(2), 0.0, [disc], 3, stance=inside)
    xs = [h.point[0] for h in planes.half_planes]
    np.testing.assert_allclose(xs, [0.66, 0.62, 0.6])


def test_far_obstacles_are_ignored_and_parameters_validated() -> None:
    hooks = FootstepAdaptation(PARAMS).hooks(np.zeros(2), 0.0, [Disc(np.array([5.0, 0]), 0.1)], 2)
    assert hooks.terms == () and hooks.half_planes == ()
    with pytest.raises(ParameterError):
        FootstepAdaptationParameters(activation_distance=0.0)
    assert sole_circumradius(NAO_MPC.foot) == pytest.approx(0.5 * math.hypot(0.16, 0.088), rel=0.2)


@given(
    heading=st.floats(-math.pi, math.pi),
    bearing=st.floats(-1.5, 1.5),
    turn=st.sampled_from([-1, 1]),
)
@settings(max_examples=100, deadline=None)
@example(heading=0.124, bearing=0.123046875, turn=-1)  # the same side, 4e-16 rad apart
def test_passing_puts_the_tangent_on_the_detours_side(
    heading: float, bearing: float, turn: int
) -> None:
    theta_obs = heading + bearing
    point = np.array([0.5 * math.cos(theta_obs), 0.5 * math.sin(theta_obs)])
    far = Disc(np.array([0.0, -0.9]), 0.05)
    hooks = FootstepAdaptation(PARAMS).hooks(np.zeros(2), heading, [Disc(point, 0.05), far], 3)
    moved = hooks.passing(hooks.terms[0].closest_point, turn)
    term, other = moved.terms
    # theta_obs + turn pi/2, within pi of the heading: turn = +1 leaves the obstacle on the
    # robot's right (the counter-clockwise tangent)
    assert math.cos(term.theta_avo - (theta_obs + turn * 0.5 * math.pi)) == pytest.approx(1.0)
    assert abs(term.theta_avo - heading) <= math.pi + 1e-9
    assert other == hooks.terms[1]
    assert moved.half_planes == hooks.half_planes
    expected = [
        (j, t.cost_weight, t.theta_avo) for t in moved.terms if t.cost_weight > 0 for j in range(3)
    ]
    assert [(c.footstep, c.weight, c.target) for c in moved.orientation_costs] == expected
    forward = -1 if hooks.terms[0].bearing > 0.0 else 1  # avoidance_heading's side
    assert (moved is hooks) == (turn == forward)


def _walk_to(obstacle: Disc | Segment, duration: float) -> tuple[IsMpc, list[float], set]:
    p = NAO_MPC
    fa = FootstepAdaptation(FootstepAdaptationParameters.for_mpc(p, safety_distance=0.05))
    mpc = IsMpc.standing(p, solver=SolverChoice.REFERENCE)
    state = LipState.at_rest([0.0, 0.0])
    heading, margins, statuses = 0.0, [], set()
    for k in range(round(duration / p.delta)):
        t = k * p.delta
        hooks = fa.hooks_for(mpc, t, state.com, heading, [obstacle])
        out = mpc.step(
            t,
            state,
            VelocityReference(0.1, 0.0, 0.0),
            orientation_costs=hooks.orientation_costs,
            half_planes=hooks.half_planes,
        )
        statuses.add(out.status)
        sol = mpc.last_solution
        if hooks.terms and out.status is SolveStatus.OK and sol is not None:
            margins += [term.margin(f.position) for term in hooks.terms for f in sol.footsteps]
        heading = out.phase.support[-1].yaw
        state = propagate(state, p.lip, out.zmp_velocity, p.delta)
    return mpc, margins, statuses


@pytest.mark.parametrize(
    "obstacle",
    [
        Disc(np.array([0.8, 0.03]), 0.15),  # a cylinder almost straight ahead
        Segment(np.array([0.7, -1.0]), np.array([0.9, 1.0]), 0.03),  # an oblique wall across
    ],
)
def test_walking_at_an_obstacle_never_steps_in_the_forbidden_half_plane(
    obstacle: Disc | Segment,
) -> None:
    mpc, margins, statuses = _walk_to(obstacle, 9.0)
    p = mpc.parameters
    feet = mpc.fixed_footsteps
    rows = [(f.x, f.y, f.yaw) for f in feet.values()]
    assert margins and min(margins) >= -1e-9
    assert SolveStatus.FAILED not in statuses
    assert sole_clearance(rows, p.foot, [obstacle]) >= 0.05 - 1e-9
    # it did turn away: the last footstep's yaw is no longer straight ahead
    last = feet[max(feet)]
    assert abs(last.yaw) > 0.1
