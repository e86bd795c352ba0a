"""The gaze point of the head task (control/gaze.py): the first-order filter and the neck's
yaw range, against closed forms."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from coexistence.control.gaze import GazeFilter, GazeParameters, point_ahead, within_neck_range
from coexistence.errors import ParameterError

NECK = GazeParameters(neck_yaw=math.radians(70.0), time_constant=0.3, neck_margin=0.1)


def test_point_ahead_is_on_the_heading() -> None:
    p = point_ahead([1.0, 2.0, 0.3], math.pi / 2, 1.5, 0.8)
    np.testing.assert_allclose(p, [1.0, 3.5, 0.8], atol=1e-12)


def test_the_filter_starts_ahead_then_follows_with_its_time_constant() -> None:
    """Bearing, range and height about the head each follow the first-order law (the yaw
    rate limit out of the way)."""
    f = GazeFilter(dataclasses.replace(NECK, max_yaw_rate=100.0))
    ahead = np.array([1.0, 0.0, 0.5])
    target = np.array([1.0, 0.5, 0.8])  # 26.6 deg left: within the neck range
    assert np.array_equal(f.step(0.01, ahead, target, [0.0, 0.0], 0.0), ahead)
    n = 30  # 0.3 s = one time constant: 1 - e^-1 of the way
    for _ in range(n):
        g = f.step(0.01, ahead, target, [0.0, 0.0], 0.0)
    done = 1.0 - math.exp(-n * 0.01 / 0.3)
    bearing = done * math.atan2(0.5, 1.0)
    r = 1.0 + done * (math.hypot(1.0, 0.5) - 1.0)
    expected = [r * math.cos(bearing), r * math.sin(bearing), 0.5 + done * 0.3]
    np.testing.assert_allclose(g, expected, atol=1e-12)


def test_the_gaze_turns_through_the_front_at_most_at_its_yaw_rate() -> None:
    """From the left end of the range to the right end (206 deg apart through the front, 154
    through the back): never behind, never faster than max_yaw_rate (NAO fell when the head
    swept from a person behind to the scan ahead, the point crossing the head)."""
    neck = GazeParameters(neck_yaw=math.radians(113.0), side_switch_time=0.0)
    f = GazeFilter(neck)
    ahead = np.array([1.0, 0.0, 0.5])
    f.step(0.01, ahead, None, [0.0, 0.0], 0.0)
    limit = neck.neck_yaw - neck.neck_margin
    for _ in range(300):
        g = f.step(0.01, ahead, _target(math.radians(150.0)), [0.0, 0.0], 0.0)
    assert math.atan2(g[1], g[0]) == pytest.approx(limit, abs=1e-3)
    yaws = [math.atan2(g[1], g[0])]
    for _ in range(400):
        g = f.step(0.01, ahead, _target(math.radians(-150.0)), [0.0, 0.0], 0.0)
        yaws.append(math.atan2(g[1], g[0]))
    steps = np.diff(yaws)
    assert np.all(steps <= 1e-12)  # monotonically to the right, through the front
    assert np.max(np.abs(steps)) <= neck.max_yaw_rate * 0.01 + 1e-12
    assert min(yaws) == pytest.approx(-limit, abs=5e-3) and max(map(abs, yaws)) <= limit + 1e-9


@given(
    bearing=st.floats(-math.pi, math.pi),
    heading=st.floats(-math.pi, math.pi),
    r=st.floats(0.1, 5.0),
)
@example(bearing=-math.pi, heading=0.0, r=0.109375)  # straight behind (found by hypothesis)
def test_neck_range_keeps_the_distance_and_clips_the_bearing(bearing, heading, r) -> None:
    head = np.array([0.3, -0.2])
    goal = np.array([head[0] + r * math.cos(bearing), head[1] + r * math.sin(bearing), 1.2])
    out = within_neck_range(goal, head, heading, NECK)
    d = out[:2] - head
    assert math.hypot(*d) == pytest.approx(r, rel=1e-9)
    assert out[2] == goal[2]
    limit = NECK.neck_yaw - NECK.neck_margin
    relative = math.remainder(bearing - heading, 2 * math.pi)
    achieved = math.remainder(math.atan2(d[1], d[0]) - heading, 2 * math.pi)
    if abs(relative) <= limit:
        np.testing.assert_allclose(out, goal, atol=1e-12)
    elif math.pi - abs(relative) < 1e-9:  # straight behind: either side is the nearer one
        assert abs(achieved) == pytest.approx(limit, abs=1e-9)
    else:
        assert achieved == pytest.approx(math.copysign(limit, relative), abs=1e-9)


def test_bad_parameters_and_inputs_are_refused() -> None:
    with pytest.raises(ParameterError, match="neck_margin"):
        GazeParameters(neck_yaw=0.1, neck_margin=0.2)
    with pytest.raises(ParameterError, match="time_constant"):
        GazeParameters(neck_yaw=1.0, time_constant=0.0)
    f = GazeFilter(NECK)
    with pytest.raises(ParameterError, match="finite"):
        f.step(0.01, [1.0, 0.0, 0.5], [math.nan, 0.0, 0.5], [0.0, 0.0], 0.0)


def test_a_target_behind_keeps_the_side_the_head_looks_to() -> None:
    """A target nearly behind, its bearing flickering across the back (perception noise), is
    held at one end of the range: the goal does not jump between the two ends."""
    f = GazeFilter(NECK)
    head, heading = np.array([0.0, 0.0]), 0.0
    ahead = np.array([1.0, 0.0, 0.5])
    f.step(0.01, ahead, None, head, heading)
    f.step(0.01, ahead, np.array([-0.2, 1.0, 0.5]), head, heading)  # look left first
    goals = []
    for k in range(40):
        y = 0.05 if k % 2 else -0.05  # right behind, flickering left and right
        goals.append(f.step(0.01, ahead, np.array([-3.0, y, 0.5]), head, heading))
    assert all(g[1] > 0.0 for g in goals[5:])  # stays on the left
    limit = NECK.neck_yaw - NECK.neck_margin
    out = within_neck_range([-3.0, -0.05, 0.5], head, heading, NECK, side=1.0)
    assert math.atan2(out[1], out[0]) == pytest.approx(limit, abs=1e-9)
    out = within_neck_range([-3.0, -0.05, 0.5], head, heading, NECK)  # no side: the nearer end
    assert math.atan2(out[1], out[0]) == pytest.approx(-limit, abs=1e-9)


def _target(bearing: float, r: float = 2.0) -> np.ndarray:
    return np.array([r * math.cos(bearing), r * math.sin(bearing), 0.5])


def test_two_targets_beyond_the_range_in_turn_do_not_swing_the_head() -> None:
    """Two people behind at +-130 deg, the closest in turn every tick (NAO fell in the 2-3
    people encounters): the gaze stays at one end of the range."""
    f = GazeFilter(NECK)
    ahead = np.array([1.0, 0.0, 0.5])
    f.step(0.01, ahead, None, [0.0, 0.0], 0.0)
    for _ in range(50):  # settle on the left: a target at 100 deg, beyond the 60 deg range
        g = f.step(0.01, ahead, _target(math.radians(100.0)), [0.0, 0.0], 0.0)
    sides = []
    for k in range(300):
        bearing = math.radians(130.0) if k % 2 else math.radians(-130.0)
        g = f.step(0.01, ahead, _target(bearing), [0.0, 0.0], 0.0)
        sides.append(math.atan2(g[1], g[0]))
    limit = NECK.neck_yaw - NECK.neck_margin
    assert min(sides) > 0.0  # never turned to the right
    assert max(sides) == pytest.approx(limit, abs=1e-3)


def test_a_target_that_stays_on_the_other_side_is_followed_after_the_switch_time() -> None:
    f = GazeFilter(NECK)
    ahead = np.array([1.0, 0.0, 0.5])
    f.step(0.01, ahead, None, [0.0, 0.0], 0.0)
    for _ in range(100):
        f.step(0.01, ahead, _target(math.radians(120.0)), [0.0, 0.0], 0.0)
    yaws = []
    for _ in range(400):  # the target moves to -120 deg and stays there for 4 s
        g = f.step(0.01, ahead, _target(math.radians(-120.0)), [0.0, 0.0], 0.0)
        yaws.append(math.atan2(g[1], g[0]))
    switch = NECK.side_switch_time
    assert min(yaws[: int(switch / 0.01) - 1]) > 0.0  # held on the left for switch_time
    assert yaws[-1] == pytest.approx(-(NECK.neck_yaw - NECK.neck_margin), abs=0.05)
