"""Tests of the approach direction n_obs and the approach test."""

import math

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from coexistence.behaviors.evasion.direction import (
    ApproachDetection,
    ApproachStatus,
    estimate_approach,
    fit_velocity,
)
from coexistence.errors import ParameterError
from coexistence.world.motion import StraightLineMotion, Track, observe

PERCEPTION = np.arange(0.0, 0.5, 1.0 / 30.0)  # 0.5 s at 30 Hz


def _finite(estimate) -> bool:  # type: ignore[no-untyped-def]
    values = [
        estimate.position,
        estimate.velocity,
        estimate.relative_position,
        estimate.relative_velocity,
        estimate.n_obs,
        estimate.distance,
        estimate.closing_speed,
        estimate.heading_error,
        estimate.theta_obs,
    ]
    return all(np.all(np.isfinite(v)) for v in values)


def test_least_squares_fit_is_exact_on_a_straight_line() -> None:
    m = StraightLineMotion((2.0, 1.0), (-0.5, 0.25))
    position, velocity = fit_velocity(observe(m, PERCEPTION))
    np.testing.assert_allclose(velocity, [-0.5, 0.25], atol=1e-12)
    np.testing.assert_allclose(position, m.position(PERCEPTION[-1]), atol=1e-12)


@given(
    bearing=st.floats(-math.pi, math.pi),
    speed=st.floats(0.5, 1.5),
    distance=st.floats(1.5, 4.0),
    seed=st.integers(0, 2**16),
)
@example(bearing=1.0, speed=0.5, distance=2.0, seed=309)  # 0.435 m/s: 3.6 sigma, not 10 %
def test_direction_is_right_on_noisy_tracks(
    bearing: float, speed: float, distance: float, seed: int
) -> None:
    """An obstacle aimed at the robot, tracked at 30 Hz over 0.5 s with 1 cm noise: n_obs is
    within 0.15 rad of the true approach side (4 sigma of the fit's angle error is ~0.14 rad at
    0.5 m/s) and the obstacle is approaching, its speed within 4 sigma of the fit: 1 cm noise
    on 15 samples over 0.5 s gives sigma_v = 0.01 / sqrt(sum (t - t_mean)^2) = 0.018 m/s, so
    0.08 m/s (a 10 % tolerance was 2.8 sigma at 0.5 m/s and failed on seed 309)."""
    start = distance * np.array([math.cos(bearing), math.sin(bearing)])
    m = StraightLineMotion.towards(start, (0.0, 0.0), speed)
    track = observe(m, PERCEPTION, noise_std=0.01, rng=np.random.default_rng(seed))
    e = estimate_approach(track, (0.0, 0.0, 0.0))
    error = math.remainder(e.theta_obs - bearing, 2 * math.pi)
    assert abs(error) < 0.15
    assert e.status is ApproachStatus.APPROACHING and e.approaching
    assert e.closing_speed == pytest.approx(speed, abs=0.08)
    assert np.linalg.norm(e.n_obs) == pytest.approx(1.0)


def test_n_obs_is_in_the_robot_frame() -> None:
    m = StraightLineMotion.towards((3.0, 1.0), (1.0, 1.0), 0.8)  # comes from +x in the world
    track = observe(m, PERCEPTION)
    robot = (1.0, 1.0, math.pi / 2)  # facing +y: the obstacle comes from the robot's right
    e = estimate_approach(track, robot)
    np.testing.assert_allclose(e.n_obs, [0.0, -1.0], atol=1e-12)
    assert e.theta_obs == pytest.approx(-math.pi / 2)
    assert e.relative_position[1] < 0.0


def test_crossing_and_receding_obstacles_are_not_approaching() -> None:
    crossing = observe(StraightLineMotion((2.0, -1.0), (0.0, 0.8)), PERCEPTION)
    e = estimate_approach(crossing, (0.0, 0.0, 0.0))
    assert e.status is ApproachStatus.OUTSIDE_CONE and not e.approaching
    receding = observe(StraightLineMotion((1.0, 0.0), (0.8, 0.0)), PERCEPTION)
    e = estimate_approach(receding, (0.0, 0.0, 0.0))
    assert e.status is ApproachStatus.TOO_SLOW and e.closing_speed < 0.0
    slow = observe(StraightLineMotion((1.0, 0.0), (-0.01, 0.0)), PERCEPTION)
    assert estimate_approach(slow, (0.0, 0.0, 0.0)).status is ApproachStatus.TOO_SLOW
    # still closing in (it is below the robot, moving up): with a full cone it counts
    wide = ApproachDetection(cone_half_angle=math.pi)
    e = estimate_approach(crossing, (0, 0, 0), detection=wide)
    assert e.status is ApproachStatus.APPROACHING and e.closing_speed > 0.05


def test_the_robot_velocity_is_subtracted() -> None:
    m = StraightLineMotion((2.0, 0.0), (0.3, 0.0))  # walks away as fast as the robot follows
    e = estimate_approach(observe(m, PERCEPTION), (0.0, 0.0, 0.0), robot_velocity=(0.9, 0.0))
    np.testing.assert_allclose(e.relative_velocity, [-0.6, 0.0], atol=1e-12)
    assert e.approaching


def test_only_the_history_window_is_fitted() -> None:
    t = np.arange(0.0, 2.0, 0.05)
    # moves +y for 1.5 s, then straight at the robot along -x
    p = np.where((t < 1.5)[:, None], np.stack([2.0 + 0 * t, -1.5 + t], 1), 0.0)
    late = t >= 1.5
    p[late] = np.stack([2.0 - 0.8 * (t[late] - 1.5), 0.0 * t[late]], 1)
    e = estimate_approach(
        Track(t, p), (0.0, 0.0, 0.0), detection=ApproachDetection(history_window=0.4)
    )
    np.testing.assert_allclose(e.velocity, [-0.8, 0.0], atol=1e-9)


def test_single_observation_is_defined_and_not_approaching() -> None:
    e = estimate_approach(Track(np.array([1.0]), np.array([[2.0, 0.0]])), (0.0, 0.0, 0.0))
    assert e.status is ApproachStatus.INSUFFICIENT_HISTORY and not e.approaching
    assert _finite(e)
    np.testing.assert_allclose(e.velocity, [0.0, 0.0])
    np.testing.assert_allclose(e.n_obs, [1.0, 0.0])  # the bearing
    assert e.time_to_contact == math.inf


def test_zero_relative_velocity_gives_the_bearing() -> None:
    track = Track(PERCEPTION, np.tile([0.0, -2.0], (PERCEPTION.size, 1)))
    e = estimate_approach(track, (0.0, 0.0, 0.0))
    assert e.status is ApproachStatus.TOO_SLOW and _finite(e)
    np.testing.assert_allclose(e.n_obs, [0.0, -1.0], atol=1e-12)


@pytest.mark.parametrize("velocity", [(0.0, 0.0), (-0.5, 0.0)])
def test_obstacle_exactly_at_the_robot_is_defined(velocity: tuple[float, float]) -> None:
    m = StraightLineMotion((1.0, 1.0), velocity, start_time=10.0)  # stands on the robot
    track = observe(m, PERCEPTION)
    e = estimate_approach(track, (1.0, 1.0, 0.3))
    assert e.status is ApproachStatus.AT_ROBOT and e.approaching
    assert _finite(e) and e.distance == 0.0
    assert np.linalg.norm(e.n_obs) == pytest.approx(1.0)
    assert e.time_to_contact == 0.0


def test_obstacle_at_the_robot_with_velocity_uses_the_velocity() -> None:
    t = PERCEPTION
    p = np.stack([0.5 * (t - t[-1]), 0.0 * t], axis=1)  # arrives at the origin moving +x
    e = estimate_approach(Track(t, p), (0.0, 0.0, 0.0))
    assert e.status is ApproachStatus.AT_ROBOT
    np.testing.assert_allclose(e.n_obs, [-1.0, 0.0], atol=1e-9)


def test_bad_inputs_are_refused() -> None:
    track = observe(StraightLineMotion((1.0, 0.0), (-1.0, 0.0)), PERCEPTION)
    with pytest.raises(ParameterError, match="shape"):
        estimate_approach(track, (0.0, 0.0))
    with pytest.raises(ParameterError, match="finite"):
        estimate_approach(track, (0.0, math.nan, 0.0))
    with pytest.raises(ParameterError):
        ApproachDetection(cone_half_angle=0.0)
    with pytest.raises(ParameterError):
        ApproachDetection(min_closing_speed=-1.0)
