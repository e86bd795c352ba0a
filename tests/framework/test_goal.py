"""Goal-reaching law: direction, saturation, slow-down and arrival."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.errors import ParameterError
from coexistence.framework.goal import GoalReachingParameters, goal_reached, goal_reference
from coexistence.world.motion import unicycle_step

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
