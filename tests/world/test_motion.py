"""Tests of coexistence.world.motion."""

import math

import numpy as np
import pytest

from coexistence.errors import ParameterError, SensorInputError
from coexistence.world.motion import (
    PursuerMotion,
    StraightLineMotion,
    Track,
    WaypointMotion,
    observe,
    steer_towards,
    unicycle_step,
)


def test_straight_line_waits_then_moves_at_constant_velocity() -> None:
    m = StraightLineMotion((1.0, 2.0), (0.5, -0.25), start_time=2.0)
    np.testing.assert_allclose(m.position(0.0), [1.0, 2.0])
    np.testing.assert_allclose(m.position(np.array([2.0, 4.0])), [[1.0, 2.0], [2.0, 1.5]])
    np.testing.assert_allclose(m.velocity(np.array([1.0, 3.0])), [[0.0, 0.0], [0.5, -0.25]])


def test_straight_line_towards_target() -> None:
    m = StraightLineMotion.towards((3.0, 4.0), (0.0, 0.0), 1.0)
    np.testing.assert_allclose(m.position(5.0), [0.0, 0.0], atol=1e-12)
    with pytest.raises(ParameterError, match="differ"):
        StraightLineMotion.towards((1.0, 1.0), (1.0, 1.0), 1.0)


def test_waypoints_follow_the_polyline_at_speed_then_stop() -> None:
    m = WaypointMotion([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], speed=0.5, start_time=1.0)
    assert m.end_time == pytest.approx(5.0)
    np.testing.assert_allclose(
        m.position(np.array([0.0, 3.0, 4.0, 9.0])), [[0, 0], [1, 0], [1, 0.5], [1, 1]]
    )
    np.testing.assert_allclose(m.velocity(np.array([2.0, 4.0, 6.0])), [[0.5, 0], [0, 0.5], [0, 0]])


def test_waypoint_velocity_is_the_derivative_of_position() -> None:
    m = WaypointMotion([[0.0, 0.0], [1.0, 2.0], [-1.0, 3.0]], speed=0.7)
    t = np.linspace(0.1, m.end_time - 0.1, 37)
    t = t[np.abs(t - math.hypot(1, 2) / 0.7) > 1e-3]  # not on the corner
    h = 1e-6
    fd = (m.position(t + h) - m.position(t - h)) / (2 * h)
    np.testing.assert_allclose(m.velocity(t), fd, atol=1e-5)


def test_unicycle_step_is_exact_on_a_circle() -> None:
    pose = np.array([0.0, 0.0, 0.0])
    v, omega = 0.2, 0.5  # radius 0.4, centre (0, 0.4)
    for _ in range(100):
        pose = unicycle_step(pose, v, omega, 0.1)
        assert math.hypot(pose[0], pose[1] - 0.4) == pytest.approx(0.4, abs=1e-12)
    assert pose[2] == pytest.approx(math.remainder(5.0, 2 * math.pi))
    np.testing.assert_allclose(
        unicycle_step((1, 1, math.pi / 2), 2.0, 0.0, 0.5), [1, 2, math.pi / 2]
    )


def test_steer_towards_takes_the_short_way_round() -> None:
    assert steer_towards(0.0, 0.5, 0.2) == 0.2
    assert steer_towards(0.0, -0.5, 0.2) == -0.2
    assert steer_towards(3.0, -3.0, 0.2) == 0.2  # through pi, not back through 0
    assert steer_towards(1.0, 1.0, 0.2) == 0.0


def test_unicycle_pursuer_turns_towards_the_target_at_constant_speed() -> None:
    motion = PursuerMotion((0.0, 0.0), speed=0.5, heading=0.0, turn_rate=1.0)
    state = motion.initial_state()
    start = state.position.copy()
    state.step(0.1, target=(0.0, 5.0))  # target on the left: turn counter-clockwise
    assert state.heading == pytest.approx(0.1)
    assert np.linalg.norm(state.position - start) == pytest.approx(0.05, rel=1e-3)
    assert state.time == pytest.approx(0.1)
    for _ in range(100):
        state.step(0.1, target=(0.0, 5.0))
    assert state.heading == pytest.approx(
        math.atan2(5.0 - state.position[1], -state.position[0]), abs=0.11
    )


def test_point_pursuer_reaches_the_target_and_stays() -> None:
    state = PursuerMotion((0.0, 0.0), speed=1.0).initial_state()
    state.step(0.5, target=(1.0, 0.0))
    np.testing.assert_allclose(state.position, [0.5, 0.0])
    state.step(1.0, target=(1.0, 0.0))
    np.testing.assert_allclose(state.position, [1.0, 0.0])
    state.step(1.0, target=(1.0, 0.0))  # on the target: no direction, stays put, no NaN
    np.testing.assert_allclose(state.position, [1.0, 0.0])


def test_pursuer_waits_for_its_start_time_and_refuses_bad_targets() -> None:
    state = PursuerMotion((0.0, 0.0), speed=1.0, start_time=1.0).initial_state()
    state.time = 0.0
    state.step(0.5, target=(1.0, 0.0))
    np.testing.assert_allclose(state.position, [0.0, 0.0])
    state.step(1.0, target=(5.0, 0.0))  # active for the last 0.5 s of the step only
    np.testing.assert_allclose(state.position, [0.5, 0.0])
    with pytest.raises(SensorInputError):
        state.step(0.1, target=(math.nan, 0.0))


def test_track_validation_window_and_append() -> None:
    track = Track(np.array([0.0, 0.1, 0.2, 0.3]), np.arange(8.0).reshape(4, 2))
    assert len(track.window(0.15)) == 2
    assert len(track.window(0.0)) == 1
    longer = track.appended(0.4, (9.0, 9.0))
    assert len(longer) == 5 and longer.last_time == 0.4
    with pytest.raises(SensorInputError, match="strictly increasing"):
        Track(np.array([0.0, 0.0]), np.zeros((2, 2)))
    with pytest.raises(SensorInputError, match="finite"):
        Track(np.array([0.0, 1.0]), np.array([[0.0, math.nan], [1.0, 1.0]]))
    with pytest.raises(SensorInputError, match="shape"):
        Track(np.array([0.0, 1.0]), np.zeros((3, 2)))


def test_observe_adds_the_requested_noise() -> None:
    m = StraightLineMotion((0.0, 0.0), (1.0, 0.0))
    t = np.linspace(0.0, 1.0, 2000)
    exact = observe(m, t)
    np.testing.assert_allclose(exact.positions, m.position(t))
    noisy = observe(m, t, noise_std=0.01, rng=np.random.default_rng(3))
    assert float(np.std(noisy.positions - exact.positions)) == pytest.approx(0.01, rel=0.05)
