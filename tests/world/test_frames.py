"""Tests of coexistence.world.frames."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from coexistence.world.frames import (
    PlanFrame,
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


coordinates = st.floats(-20.0, 20.0)


@given(coordinates, coordinates, angles, coordinates, coordinates)
def test_one_point_is_mapped_as_a_row_of_points_is_bit_for_bit(
    x: float, y: float, yaw: float, px: float, py: float
) -> None:
    """The scalar path of a single point (2,) gives the same floats as the array path (a
    (1, 2) row), and the two maps of the frame of the plan are each other's inverse."""
    point, row = np.array([px, py]), np.array([[px, py]])
    pose = np.array([x, y, yaw])
    frame = PlanFrame(x, y, yaw)
    for one, many in (
        (to_frame(pose, point), to_frame(pose, row)),
        (rotate_to_world(pose, point), rotate_to_world(pose, row)),
        (frame.to_world(point), frame.to_world(row)),
        (frame.to_plan(point), frame.to_plan(row)),
    ):
        assert one.shape == (2,) and many.shape == (1, 2)
        assert np.array_equal(one, many[0])
    # the array path written out once more, independently of the code
    c, s = math.cos(yaw), math.sin(yaw)
    assert np.array_equal(
        frame.to_world(point), np.array([c * px - s * py + x, s * px + c * py + y])
    )
    np.testing.assert_allclose(frame.to_plan(frame.to_world(point)), point, atol=1e-9)
