"""Social-navigation metrics against closed-form values."""

import math

import numpy as np
import pytest

from coexistence.errors import ParameterError
from coexistence.sim.navigation_metrics import navigation_metrics

DT = 0.001
T = np.arange(0.0, 10.0 + DT / 2, DT)


def _passing(offset: float, speed: float = 1.0) -> np.ndarray:
    """One person walking along y = offset from x = -5 at ``speed``: (n, 1, 2)."""
    return np.stack([-5.0 + speed * T, np.full_like(T, offset)], axis=1)[:, None, :]


def test_person_passing_a_still_robot():
    m = navigation_metrics(T, np.zeros((T.size, 2)), _passing(1.0), [0.25], robot_radius=0.15)
    assert m.min_distance_to_people_m == pytest.approx(1.0, abs=1e-6)
    assert not m.collision and m.min_time_to_collision_s is None  # 1 m > 0.4 m: never meet
    # |d| < 1.2 while |x| < sqrt(1.2^2 - 1): 2 sqrt(0.44) s at 1 m/s; never within 0.45 m
    assert m.time_in_personal_zone_s == pytest.approx(2 * math.sqrt(0.44), abs=3 * DT)
    assert m.time_in_intimate_zone_s == 0.0
    assert m.time_in_social_zone_s == pytest.approx(
        2 * (math.sqrt(3.6**2 - 1) - math.sqrt(0.44)), abs=3 * DT
    )
    assert m.path_length_m == 0.0 and m.time_not_moving_s == pytest.approx(10.0)
    assert m.success is None and m.timeout is None
    # mean of sqrt(1 + x^2) for x uniform on [-5, 5]
    mean = (5 * math.sqrt(26) + math.asinh(5)) / 10
    assert m.mean_distance_to_people_m == pytest.approx(mean, rel=1e-4)


def test_head_on_time_to_collision_and_contact():
    m = navigation_metrics(T, np.zeros((T.size, 2)), _passing(0.0), [0.25], robot_radius=0.15)
    # at t = 0 the person is 5 m away closing at 1 m/s: contact at 5 - 0.4 = 4.6 s
    assert m.collision
    assert m.min_time_to_collision_s == 0.0  # once in contact the time to collision is 0
    first = navigation_metrics(
        T[:100], np.zeros((100, 2)), _passing(0.0)[:100], [0.25], robot_radius=0.15
    )
    assert first.min_time_to_collision_s == pytest.approx(4.6 - T[99], abs=1e-6)


def test_protective_separation():
    # still robot, person closing at 1 m/s: S_p = 1.0 (T_r + T_s) + S_s + C + Z_d + Z_r with
    # the defaults 0.1 + 1.0, 0.3, 0.1, 0.1, 0.05 = 1.65 m of clearance, i.e. a centre
    # distance of 2.05 m: respected while x <= -2.05; walking away (no closing speed) S_p is
    # 0.55 m, a centre distance of 0.95 m: respected again once x >= 0.95
    m = navigation_metrics(T, np.zeros((T.size, 2)), _passing(0.0), [0.25], robot_radius=0.15)
    expected = (5.0 - 2.05) + (10.0 - 5.0 - 0.95)
    assert m.time_protective_separation_respected_s == pytest.approx(expected, abs=5 * DT)
    assert m.time_with_people_s == pytest.approx(10.0)


def test_goal_and_path():
    robot = np.stack([0.5 * T, np.zeros_like(T)], axis=1)
    heading = np.where(T < 5.0, 0.0, 0.3)
    m = navigation_metrics(T, robot, np.zeros((T.size, 0, 2)), [], robot_radius=0.15,
                           goal=[2.0, 0.0], goal_tolerance=0.1, robot_heading=heading)  # fmt: skip
    assert m.success and not m.timeout
    assert m.time_to_goal_s == pytest.approx(1.9 / 0.5, abs=DT)
    assert m.path_length_m == pytest.approx(1.9, abs=DT)
    assert m.cumulative_heading_change_rad == 0.0  # the turn comes after the goal
    late = navigation_metrics(T, robot, np.zeros((T.size, 0, 2)), [], robot_radius=0.15,
                              goal=[20.0, 0.0], robot_heading=heading)  # fmt: skip
    assert late.timeout and not late.success
    assert late.cumulative_heading_change_rad == pytest.approx(0.3)
    assert late.path_length_m == pytest.approx(5.0)


def test_absent_people_are_ignored():
    humans = _passing(0.0)
    humans[:, 0] = np.nan
    m = navigation_metrics(T, np.zeros((T.size, 2)), humans, [0.25], robot_radius=0.15)
    assert m.min_distance_to_people_m is None and not m.collision and m.time_with_people_s == 0


def test_bad_inputs():
    with pytest.raises(ParameterError):
        navigation_metrics(T, np.zeros((T.size, 3)), _passing(1.0), [0.25], robot_radius=0.15)
    with pytest.raises(ParameterError):
        navigation_metrics(T[::-1], np.zeros((T.size, 2)), _passing(1.0), [0.25],
                           robot_radius=0.15)  # fmt: skip
    with pytest.raises(ParameterError):
        navigation_metrics(T, np.zeros((T.size, 2)), _passing(1.0), [0.25, 0.2],
                           robot_radius=0.15)  # fmt: skip
