"""coexistence.export.derived: capture point, support feet, base pose."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.errors import ParameterError
from coexistence.export.derived import (
    base_pose,
    capture_point,
    footprint,
    support_feet,
    yaw_quaternion,
)


def test_capture_point_is_eq_5_15() -> None:
    com = np.array([[0.1, -0.2, 0.26], [1.0, 2.0, 0.8]])
    vel = np.array([[0.3, 0.1, 0.0], [-0.5, 0.0, 0.0]])
    xi = capture_point(com, vel)
    for i in range(2):
        eta = math.sqrt(9.81 / com[i, 2])
        np.testing.assert_allclose(xi[i], com[i, :2] + vel[i, :2] / eta)
    with pytest.raises(ParameterError, match="CoM height"):
        capture_point(np.zeros((1, 3)), np.zeros((1, 3)))


def test_support_feet_are_the_last_touch_downs() -> None:
    steps = np.array(
        [
            [0.0, 0.0, 0.05, 0.0, 1.0],
            [0.0, 0.0, -0.05, 0.0, -1.0],
            [0.5, 0.1, 0.05, 0.1, 1.0],
            [1.0, 0.2, -0.05, 0.2, -1.0],
        ]
    )
    t = np.array([-0.1, 0.0, 0.49, 0.5, 0.99, 1.0, 3.0])
    feet = support_feet(t, steps)
    assert np.all(np.isnan(feet[0]))
    np.testing.assert_array_equal(feet[1], [[0, 0.05, 0], [0, -0.05, 0]])
    np.testing.assert_array_equal(feet[3, 0], [0.1, 0.05, 0.1])
    np.testing.assert_array_equal(feet[4, 1], [0, -0.05, 0])
    np.testing.assert_array_equal(feet[5, 1], [0.2, -0.05, 0.2])
    np.testing.assert_array_equal(feet[6], feet[5])


def test_reduced_base_heading_is_the_circular_mean_of_the_feet() -> None:
    feet = np.array([[[0, 0.05, 3.1], [0, -0.05, -3.1]]])  # across +-pi: mean is pi
    base = base_pose(np.array([[0.3, 0.4, 0.26]]), feet)
    np.testing.assert_allclose(base[0, :3], [0.3, 0.4, 0.0])
    assert abs(abs(footprint(base)[0, 2]) - math.pi) < 1e-9


def test_fullbody_base_is_the_free_joint() -> None:
    q = np.arange(14.0).reshape(2, 7)
    np.testing.assert_array_equal(base_pose(np.zeros((2, 3)), np.zeros((2, 2, 3)), q), q)
    with pytest.raises(ParameterError):
        base_pose(np.zeros((3, 3)), np.zeros((3, 2, 3)), q)


@given(st.floats(-math.pi + 1e-6, math.pi))
def test_footprint_yaw_inverts_yaw_quaternion(yaw: float) -> None:
    base = np.concatenate([[1.0, 2.0, 0.3], yaw_quaternion(np.array(yaw))])[None, :]
    assert abs(math.remainder(footprint(base)[0, 2] - yaw, 2 * math.pi)) < 1e-9
