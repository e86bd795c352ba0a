"""Tests of coexistence.world.frames."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from coexistence.world.frames import (
    poses_to_world,
    rotate_to_frame,
    rotate_to_world,
    to_frame,
    wrap_angle,
    wrap_angles,
)

angles = st.floats(-50.0, 50.0)


@given(angles)
def test_wrap_angle_is_in_range_and_equivalent(a: float) -> None:
    w = wrap_angle(a)
    assert -math.pi < w <= math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-9)
    assert math.isclose(math.sin(w), math.sin(a), abs_tol=1e-9)
    assert math.isclose(float(wrap_angles(np.array([a]))[0]), w, abs_tol=1e-9)


def test_wrap_angle_maps_minus_pi_to_pi() -> None:
    assert wrap_angle(-math.pi) == math.pi
    assert wrap_angles(np.array([-math.pi]))[0] == math.pi


@given(st.floats(-5, 5), st.floats(-5, 5), angles, st.floats(-5, 5), st.floats(-5, 5))
def test_frame_round_trip(x: float, y: float, theta: float, px: float, py: float) -> None:
    pose = np.array([x, y, theta])
    local = to_frame(pose, np.array([px, py]))
    back = poses_to_world(pose, np.array([local[0], local[1], 0.0]))
    np.testing.assert_allclose(back[:2], [px, py], atol=1e-9)
    v = np.array([px, py])
    np.testing.assert_allclose(rotate_to_world(pose, rotate_to_frame(pose, v)), v, atol=1e-9)


def test_to_frame_known_value() -> None:
    # robot at (1, 0) facing +y: the world point (1, 1) is straight ahead
    np.testing.assert_allclose(
        to_frame((1.0, 0.0, math.pi / 2), (1.0, 1.0)), [1.0, 0.0], atol=1e-12
    )


def test_mean_angle_is_the_circular_mean() -> None:
    import math

    import pytest

    from coexistence.world.frames import mean_angle

    assert mean_angle([0.2, 0.4]) == pytest.approx(0.3)
    # across +-pi the arithmetic mean (0) points the opposite way
    assert abs(mean_angle([math.pi - 0.1, -math.pi + 0.1])) == pytest.approx(math.pi)
    assert mean_angle([1.0]) == pytest.approx(1.0)
