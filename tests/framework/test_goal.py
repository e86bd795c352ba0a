"""Goal-reaching law: direction, saturation, slow-down and arrival."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.behaviors.footstep_adaptation import FootstepAdaptationParameters, obstacle_term
from coexistence.errors import ParameterError
from coexistence.framework.goal import (
    GoalReachingParameters,
    detour_direction,
    goal_reached,
    goal_reference,
)
from coexistence.world.motion import unicycle_step
from coexistence.world.shapes import Disc, Polygon

P = GoalReachingParameters()


def test_goal_ahead_is_walked_to_at_full_speed_without_turning() -> None:
    ref = goal_reference((0.0, 0.0), 0.0, (2.0, 0.0), P)
    assert (ref.vx, ref.vy, ref.omega) == pytest.approx((P.v_max, 0.0, 0.0))


def test_goal_behind_turns_on_the_spot_at_the_saturated_rate() -> None:
    ref = goal_reference((0.0, 0.0), 0.0, (-2.0, 0.1), P)
    assert ref.vx == 0.0 and abs(ref.omega) == P.omega_max


def test_slows_down_near_the_goal_and_stops_within_tolerance() -> None:
    near = goal_reference((0.0, 0.0), 0.0, (0.15, 0.0), P)
    assert near.vx == pytest.approx(P.v_max * 0.15 / P.slow_distance)
    assert goal_reference((0.0, 0.0), 0.0, (0.05, 0.0), P).is_zero
    assert goal_reached((0.0, 0.0), (0.05, 0.0), P)


@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(-math.pi, math.pi))
def test_a_unicycle_under_the_law_reaches_any_goal(gx: float, gy: float, theta: float) -> None:
    pose = np.array([0.0, 0.0, theta])
    for _ in range(6000):
        if goal_reached(pose[:2], (gx, gy), P):
            break
        ref = goal_reference(pose[:2], float(pose[2]), (gx, gy), P)
        pose = unicycle_step(pose, ref.vx, ref.omega, 0.01)
    assert goal_reached(pose[:2], (gx, gy), P)


def test_bad_parameters() -> None:
    with pytest.raises(ParameterError, match="v_max"):
        GoalReachingParameters(v_max=0.0)


CYLINDER = Disc(np.array([1.0, 0.0]), 0.2)
ADAPTATION = FootstepAdaptationParameters()


def _detour(com: tuple[float, float], heading: float, goal: tuple[float, float]) -> float | None:
    term = obstacle_term(CYLINDER, np.array(com), heading, ADAPTATION)
    detour = detour_direction(com, goal, (term,), (CYLINDER,), clearance=0.3)
    return detour.direction if detour is not None else None


def test_a_goal_behind_an_obstacle_is_aimed_past_it_at_the_clearance() -> None:
    # p_obs = (0.8, 0) dead ahead: theta_avo = +pi/2 (counter-clockwise), the tangent to the
    # 0.3 m circle around p_obs from the origin is asin(0.3 / 0.8) to the left
    assert _detour((0.0, 0.0), 0.0, (3.0, 0.0)) == pytest.approx(math.asin(0.3 / 0.8))
    # an obstacle on the left of the heading (bearing > 0): passed on its right
    com, heading = (0.0, 0.0), -0.1
    term = obstacle_term(CYLINDER, np.array(com), heading, ADAPTATION)
    assert term.bearing > 0.0
    assert _detour(com, heading, (3.0, 0.0)) == pytest.approx(-math.asin(0.3 / 0.8))


def test_within_the_clearance_the_detour_is_the_tangent_theta_avo() -> None:
    com = (0.7, 0.0)  # 0.1 m from p_obs = (0.8, 0)
    term = obstacle_term(CYLINDER, np.array(com), 0.0, ADAPTATION)
    assert _detour(com, 0.0, (3.0, 0.0)) == pytest.approx(term.theta_avo)
    assert term.theta_avo == pytest.approx(math.pi / 2)


def test_a_clear_path_needs_no_detour() -> None:
    assert _detour((0.0, 0.0), 0.0, (0.0, 3.0)) is None  # the goal to the left
    assert _detour((0.0, 0.0), 0.0, (0.4, 0.0)) is None  # the goal before the obstacle
    assert detour_direction((0.0, 0.0), (3.0, 0.0), (), (CYLINDER,), clearance=0.3) is None


def test_a_side_closed_by_a_second_obstacle_is_not_taken_and_the_side_is_kept() -> None:
    # theta_avo's side of the cylinder is to the left (dead ahead: counter-clockwise); a box
    # left of that aim closes it, so the detour goes right; the choice is kept for the same
    # obstacle even when the robot's heading flips theta_avo's side
    box = Polygon(np.array([[0.9, 0.35], [1.3, 0.35], [1.3, 0.7], [0.9, 0.7]]))
    shapes = (CYLINDER, box)
    com = np.zeros(2)
    terms = tuple(obstacle_term(s, com, 0.0, ADAPTATION, index=i) for i, s in enumerate(shapes))
    first = detour_direction(com, (3.0, 0.0), terms, shapes, clearance=0.3)
    assert first is not None and first.turn == -1
    assert first.direction == pytest.approx(-math.asin(0.3 / 0.8))
    alone = detour_direction(com, (3.0, 0.0), terms[:1], shapes[:1], clearance=0.3)
    assert alone is not None and alone.turn == 1  # without the box: theta_avo's side
    # heading -0.3 rad: the cylinder is on the left, theta_avo's side is now clockwise; the
    # side chosen before is kept for the same obstacle
    turned = (obstacle_term(CYLINDER, com, -0.3, ADAPTATION),)
    fresh = detour_direction(com, (3.0, 0.0), turned, shapes[:1], clearance=0.3)
    assert fresh is not None and fresh.turn == -1
    kept = detour_direction(com, (3.0, 0.0), turned, shapes[:1], clearance=0.3, previous=alone)
    assert kept is not None and kept.turn == 1
    # close to the obstacle (d <= 2 clearance) a closed side is kept: changing turns back
    near = np.array([0.45, 0.0])
    close = tuple(obstacle_term(s, near, 0.0, ADAPTATION, index=i) for i, s in enumerate(shapes))
    stay = detour_direction(near, (3.0, 0.0), close, shapes, clearance=0.3, previous=alone)
    assert stay is not None and stay.turn == 1
    # a box far away closes the side too (a perceived shape beyond the adaptation's range)
    far = detour_direction(com, (3.0, 0.0), terms[:1], shapes[:1], clearance=0.3, farther=(box,))
    assert far is not None and far.turn == -1


def test_the_detour_replaces_the_goal_bearing() -> None:
    params = GoalReachingParameters()
    ref = goal_reference((0.0, 0.0), 0.0, (3.0, 0.0), params, direction=0.2)
    assert ref.omega == pytest.approx(params.k_omega * 0.2)
    assert ref.vx == pytest.approx(params.v_max * math.cos(0.2))
