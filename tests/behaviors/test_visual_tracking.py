"""Visual tracking law (sec. 6.2, IBVS): against an ideal pan/tilt camera and a static point.

The reference camera here is written independently of the module: scipy rotations, a pinhole
projection in the MuJoCo camera frame (x right, y up, looking along -z).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from coexistence.behaviors.visual_tracking import (
    GazeCorrection,
    VisualServoParameters,
    gaze_correction,
    gaze_point,
    image_error,
    next_gaze_direction,
    pan_tilt_jacobian,
)
from coexistence.errors import ParameterError, SensorInputError

# MuJoCo camera looking along world +x, upright: x right = -y_w, y up = z_w, z back = -x_w.
LEVEL = np.column_stack([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])


@dataclass(frozen=True)
class Pinhole:
    width: int = 160
    height: int = 120
    focal: float = 140.0


def camera_rotation(yaw: float, pitch: float, roll: float = 0.0) -> np.ndarray:
    """Yaw about world z (left > 0), pitch down > 0 (about world y), roll about the axis."""
    turn = Rotation.from_euler("ZYX", [yaw, pitch, roll])
    return turn.as_matrix() @ LEVEL


def normalized(rotation: np.ndarray, point: np.ndarray) -> np.ndarray:
    """(x right, y down) = (X, -Y) / -Z of a world point seen from a camera at the origin."""
    p = rotation.T @ point
    assert p[2] < 0.0, "point behind the camera"
    return np.array([p[0], -p[1]]) / -p[2]


def point_at(rotation: np.ndarray, error: tuple[float, float], depth: float) -> np.ndarray:
    """The world point seen at normalized ``error`` at z-depth ``depth``."""
    x, y = error
    return rotation @ (depth * np.array([x, -y, -1.0]))


def turn(rotation: np.ndarray, correction: GazeCorrection, dt: float) -> np.ndarray:
    """Rotate the camera at the pan rate about world z and the tilt rate about its left axis."""
    omega = correction.pan_rate * np.array([0.0, 0.0, 1.0]) - correction.tilt_rate * rotation[:, 0]
    return Rotation.from_rotvec(omega * dt).as_matrix() @ rotation


def servo(
    rotation: np.ndarray, point: np.ndarray, params: VisualServoParameters, dt: float, steps: int
) -> list[np.ndarray]:
    """Errors along a closed loop of ``steps`` steps of ``dt`` (s), the first included."""
    errors = [normalized(rotation, point)]
    for _ in range(steps):
        rotation = turn(rotation, gaze_correction(errors[-1], rotation, params), dt)
        errors.append(normalized(rotation, point))
    return errors


def test_centred_feature_gives_zero_rates():
    for rotation in (LEVEL, camera_rotation(0.7, 0.4, 0.2)):
        correction = gaze_correction(np.zeros(2), rotation, VisualServoParameters())
        assert correction.pan_rate == 0.0 and correction.tilt_rate == 0.0
        assert not correction.saturated


def test_image_error_is_relative_to_the_principal_point():
    camera = Pinhole()
    np.testing.assert_allclose(image_error((80.0, 60.0), camera), [0.0, 0.0])
    np.testing.assert_allclose(image_error((160.0, 0.0), camera), [80.0 / 140.0, -60.0 / 140.0])
    with pytest.raises(SensorInputError):
        image_error((math.nan, 1.0), camera)
    with pytest.raises(SensorInputError):
        image_error((1.0, 2.0, 3.0), camera)  # type: ignore[arg-type]


@pytest.mark.parametrize("yaw, pitch, roll", [(0.0, 0.0, 0.0), (1.0, 0.5, 0.0), (-2.0, -0.4, 0.3)])
@pytest.mark.parametrize("error", [(0.0, 0.0), (0.3, -0.2), (-0.4, 0.35)])
def test_jacobian_matches_finite_differences_of_the_projection(yaw, pitch, roll, error):
    rotation = camera_rotation(yaw, pitch, roll)
    point = point_at(rotation, error, 2.0)
    jacobian = pan_tilt_jacobian(np.array(error), rotation)
    eps = 1e-6
    for column, rates in enumerate(((1.0, 0.0), (0.0, 1.0))):
        moved = turn(rotation, GazeCorrection(*rates, np.zeros(2)), eps)
        derivative = (normalized(moved, point) - normalized(rotation, point)) / eps
        np.testing.assert_allclose(jacobian[:, column], derivative, atol=1e-5)


@pytest.mark.parametrize("yaw, pitch, roll", [(0.0, 0.0, 0.0), (2.5, 0.5, 0.2), (-1.0, -0.3, 0.0)])
def test_small_errors_decay_exponentially_at_the_gain(yaw, pitch, roll):
    params = VisualServoParameters(gain=4.0, max_rate=10.0)
    rotation = camera_rotation(yaw, pitch, roll)
    e0 = (0.05, -0.03)
    dt, duration = 1e-3, 0.5
    errors = servo(rotation, point_at(rotation, e0, 3.0), params, dt, round(duration / dt))
    expected = np.array(e0) * math.exp(-params.gain * duration)
    # exact in continuous time (de/dt = -lambda e); 1 ms steps of the closed loop within 2%
    np.testing.assert_allclose(errors[-1], expected, rtol=0.02)
    half = errors[len(errors) // 2]
    np.testing.assert_allclose(
        half, np.array(e0) * math.exp(-params.gain * duration / 2), rtol=0.02
    )


def test_signs_turn_the_gaze_towards_the_target():
    params = VisualServoParameters()
    right = gaze_correction(np.array([0.2, 0.0]), LEVEL, params)
    left = gaze_correction(np.array([-0.2, 0.0]), LEVEL, params)
    below = gaze_correction(np.array([0.0, 0.2]), LEVEL, params)
    above = gaze_correction(np.array([0.0, -0.2]), LEVEL, params)
    assert right.pan_rate < 0.0 < left.pan_rate  # pan > 0 turns left (about world +z)
    assert above.tilt_rate < 0.0 < below.tilt_rate  # tilt > 0 turns down
    assert abs(right.tilt_rate) < 1e-12 and abs(below.pan_rate) < 1e-12
    # the gaze direction after dt turns the same way: looking along +x, left is +y, down -z
    assert next_gaze_direction(LEVEL, left, 0.1)[1] > 0.0
    assert next_gaze_direction(LEVEL, below, 0.1)[2] < 0.0
    # and the image error of the target shrinks after the turn
    for e, c in (((-0.2, 0.0), left), ((0.0, 0.2), below)):
        point = point_at(LEVEL, e, 2.0)
        assert np.linalg.norm(normalized(turn(LEVEL, c, 0.05), point)) < 0.2


def test_next_gaze_direction_is_the_turned_optical_axis():
    rotation = camera_rotation(0.4, 0.3, 0.1)
    correction = GazeCorrection(0.7, -0.5, np.zeros(2))
    direction = next_gaze_direction(rotation, correction, 0.2)
    expected = -turn(rotation, correction, 0.2)[:, 2]
    np.testing.assert_allclose(direction, expected, atol=1e-12)
    assert np.linalg.norm(direction) == pytest.approx(1.0)
    idle = GazeCorrection(0.0, 0.0, np.zeros(2))
    np.testing.assert_allclose(next_gaze_direction(rotation, idle, 0.01), -rotation[:, 2])


def test_gaze_point_lies_along_the_direction():
    point = gaze_point(np.array([0.0, 0.0, 0.5]), np.array([2.0, 0.0, 0.0]), 1.5)
    np.testing.assert_allclose(point, [1.5, 0.0, 0.5])
    for bad in (0.0, -1.0, math.inf):
        with pytest.raises(ParameterError):
            gaze_point(np.zeros(3), np.array([1.0, 0.0, 0.0]), bad)
    with pytest.raises(ParameterError):
        gaze_point(np.zeros(3), np.zeros(3), 1.0)
    with pytest.raises(ParameterError):
        gaze_point(np.zeros(2), np.array([1.0, 0.0, 0.0]), 1.0)


def test_rate_limit_scales_both_rates_keeping_the_direction():
    free = gaze_correction(np.array([0.5, 0.3]), LEVEL, VisualServoParameters(max_rate=100.0))
    limited = gaze_correction(np.array([0.5, 0.3]), LEVEL, VisualServoParameters(max_rate=0.5))
    assert not free.saturated and limited.saturated
    assert max(abs(limited.pan_rate), abs(limited.tilt_rate)) == pytest.approx(0.5)
    np.testing.assert_allclose(
        np.array([limited.pan_rate, limited.tilt_rate]) * np.hypot(free.pan_rate, free.tilt_rate),
        np.array([free.pan_rate, free.tilt_rate]) * np.hypot(limited.pan_rate, limited.tilt_rate),
    )


@given(
    yaw=st.floats(-math.pi, math.pi),
    pitch=st.floats(-0.6, 0.6),
    roll=st.floats(-0.3, 0.3),
    x=st.floats(-0.5, 0.5),
    y=st.floats(-0.4, 0.4),
    depth=st.floats(0.3, 6.0),
    gain=st.floats(0.5, 8.0),
    max_rate=st.floats(0.2, 4.0),
    dt=st.floats(0.002, 0.02),
)
def test_error_norm_never_increases_for_a_static_point(
    yaw, pitch, roll, x, y, depth, gain, max_rate, dt
):
    rotation = camera_rotation(yaw, pitch, roll)
    params = VisualServoParameters(gain=gain, max_rate=max_rate)
    errors = servo(rotation, point_at(rotation, (x, y), depth), params, dt, 40)
    norms = [float(np.linalg.norm(e)) for e in errors]
    assert all(b <= a + 1e-12 for a, b in itertools.pairwise(norms))
    assert all(math.isfinite(n) for n in norms)


@pytest.mark.parametrize(
    "kwargs",
    [{"gain": 0.0}, {"gain": -1.0}, {"gain": math.nan}, {"max_rate": 0.0}, {"max_rate": math.inf}],
)
def test_bad_parameters_raise(kwargs):
    with pytest.raises(ParameterError):
        VisualServoParameters(**kwargs)


def test_bad_inputs_raise():
    params = VisualServoParameters()
    with pytest.raises(SensorInputError):
        gaze_correction(np.array([math.nan, 0.0]), LEVEL, params)
    with pytest.raises(SensorInputError):
        gaze_correction(np.zeros(3), LEVEL, params)
    with pytest.raises(ParameterError):
        gaze_correction(np.zeros(2), np.eye(2), params)
    with pytest.raises(ParameterError):
        gaze_correction(np.zeros(2), np.full((3, 3), math.nan), params)
    with pytest.raises(ParameterError):
        next_gaze_direction(LEVEL, GazeCorrection(0.0, 0.0, np.zeros(2)), 0.0)


def test_vertical_line_of_sight_gives_finite_rates():
    """Singular J (target straight below a camera looking down): finite, limited rates."""
    rotation = camera_rotation(0.0, math.pi / 2 - 0.3)
    error = normalized(rotation, np.array([0.0, 0.0, -1.0]))
    correction = gaze_correction(error, rotation, VisualServoParameters())
    assert math.isfinite(correction.pan_rate) and math.isfinite(correction.tilt_rate)
    assert max(abs(correction.pan_rate), abs(correction.tilt_rate)) <= 2.0 + 1e-12
