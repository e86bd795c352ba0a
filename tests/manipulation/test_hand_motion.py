"""Cartesian hand motion (manipulation/hand_motion.py): speed bound s v_max (sec. 6.3),
waypoints reached, scale 0 holds, continuous velocity."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.errors import LifecycleError, ParameterError
from coexistence.manipulation.hand_motion import HandMotion, HandMotionParameters, braking_speed

DT = 0.01
PARAMS = HandMotionParameters(max_speed=0.1, max_acceleration=0.5)
SQUARE = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.1, 0.1, 0.0], [0.0, 0.1, 0.05]])

points = st.lists(
    st.tuples(*(st.floats(-0.3, 0.3) for _ in range(3))), min_size=1, max_size=5
)  # fmt: skip


def run(motion: HandMotion, scales):
    return [motion.step(k * DT, DT, s) for k, s in enumerate(scales)]


@given(waypoints=points, scales=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=300))
def test_speed_never_exceeds_the_scaled_limit(waypoints, scales):
    motion = HandMotion(waypoints, PARAMS, start=(0.0, 0.0, 0.0))
    before = motion.position
    for k, s in enumerate(scales):
        command = motion.step(k * DT, DT, s)
        assert command.speed <= s * PARAMS.max_speed * (1.0 + 1e-9) + 1e-12
        np.testing.assert_allclose(command.target - before, command.velocity * DT, atol=1e-12)
        before = command.target


@given(waypoints=points, scale=st.floats(0.05, 1.0))
def test_velocity_is_continuous_at_a_constant_scale(waypoints, scale):
    motion = HandMotion(waypoints, PARAMS, start=(0.0, 0.0, 0.0))
    velocity = np.zeros(3)
    for command in run(motion, [scale] * 400):
        change = np.linalg.norm(command.velocity - velocity)
        # a target within arrival_tolerance of its waypoint counts as arrived and stops: the
        # last speed may exceed a dt by up to arrival_tolerance / dt
        bound = PARAMS.max_acceleration * DT + PARAMS.arrival_tolerance / DT
        assert change <= bound * (1.0 + 1e-6) + 1e-12
        velocity = command.velocity


def test_scale_drop_cuts_the_speed_at_once_and_scale_zero_holds():
    motion = HandMotion(SQUARE, PARAMS)
    commands = run(motion, [1.0] * 50 + [0.3] + [0.0] * 50)
    assert commands[49].speed == pytest.approx(PARAMS.max_speed)
    assert commands[50].speed == pytest.approx(0.3 * PARAMS.max_speed)
    for c in commands[51:]:
        assert c.speed == 0.0
        np.testing.assert_array_equal(c.target, commands[50].target)


@pytest.mark.parametrize("scale", [1.0, 0.3])
def test_cyclic_motion_visits_every_waypoint_in_order(scale):
    motion = HandMotion(SQUARE, PARAMS)
    visits = []
    for command in run(motion, [scale] * round(12.0 / scale / DT)):
        for i, w in enumerate(SQUARE):
            if np.linalg.norm(command.target - w) < 1e-6 and (not visits or visits[-1] != i):
                visits.append(i)
    assert visits[:5] == [1, 2, 3, 0, 1]


def test_cruise_speed_is_the_scaled_maximum_on_a_long_segment():
    for s in (1.0, 0.3):
        motion = HandMotion([[0, 0, 0], [1.0, 0, 0]], PARAMS, cyclic=False)
        speeds = [c.speed for c in run(motion, [s] * 200)]
        assert max(speeds) == pytest.approx(s * PARAMS.max_speed)


def test_non_cyclic_motion_stops_on_its_last_waypoint():
    motion = HandMotion(SQUARE, PARAMS, cyclic=False)
    commands = run(motion, [1.0] * 1000)
    assert motion.finished
    np.testing.assert_array_equal(commands[-1].target, SQUARE[-1])
    assert commands[-1].speed == 0.0
    assert commands[-1].waypoint == len(SQUARE) - 1


def test_starts_at_rest_from_the_given_start():
    motion = HandMotion(SQUARE, PARAMS, start=(0.0, 0.0, 0.1))
    first = motion.step(0.0, DT, 1.0)
    assert first.waypoint == 0
    assert first.speed == pytest.approx(PARAMS.max_acceleration * DT)


@given(distance=st.floats(1e-6, 0.5))
def test_braking_speed_covers_the_distance_in_a_staircase(distance):
    a = PARAMS.max_acceleration
    v, left = braking_speed(distance, a, DT), distance
    while v > 1e-12:
        left -= v * DT
        v -= a * DT
    assert left == pytest.approx(0.0, abs=1e-12)
    assert v > -a * DT  # the last speed was in (0, a dt]


def test_validation():
    with pytest.raises(ParameterError, match="max_speed"):
        HandMotionParameters(max_speed=0.0)
    with pytest.raises(ParameterError, match="shape"):
        HandMotion(np.zeros((2, 2)))
    with pytest.raises(ParameterError, match="finite"):
        HandMotion([[0.0, np.nan, 0.0]])
    motion = HandMotion(SQUARE)
    with pytest.raises(ParameterError, match="scale"):
        motion.step(0.0, DT, 1.5)
    motion.step(1.0, DT)
    with pytest.raises(LifecycleError):
        motion.step(0.5, DT)
