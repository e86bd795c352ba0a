"""Visual tracking (thesis sec. 6.2): image-based visual servoing of a pan/tilt head.

The thesis proposes the behavior (keep the gaze on the closest unexpected object in the field
of view, "be on the lookout") and casts it as image-space visual servoing; the law below is the
classical IBVS of a point feature (Chaumette & Hutchinson, "Visual servo control, Part I",
IEEE RAM 2006), restricted to the two rotations of a humanoid's neck. Pure numpy: the image
measurement comes from :mod:`coexistence.plants.mujoco.head_camera` (or any detector).

Frames. ``c``: the vision camera frame, x right, y down, z along the optical axis. A MuJoCo
camera frame (x right, y up, looking along -z) maps to it by ``R_c = R_mj diag(1, -1, -1)``;
every function here takes the MuJoCo rotation (``data.cam_xmat``), columns = axes in world.

Feature: the normalized image coordinates of the target's centroid relative to the principal
point, s = (x, y) = ((u - W/2) / f, (v - H/2) / f) (pixels u right, v down, focal f px); the
desired feature is the image centre, s* = 0, so the error is e = s.

Interaction matrix of a static point under a camera angular velocity omega_c (frame c), the
rotational half of the point-feature matrix::

    de/dt = L_w(x, y) omega_c,   L_w = [[ x y,    -(1 + x^2),  y],
                                        [ 1 + y^2, -x y,       -x]]

Pan/tilt head (rotation only, the camera centre is taken as fixed): omega_c = a_pan w_pan +
a_tilt w_tilt with a_pan = R_c^T e_z (the world vertical in frame c) and a_tilt = (-1, 0, 0)
(the camera's left axis). With J = L_w [a_pan a_tilt] (2 x 2) the law is::

    (w_pan, w_tilt) = -lambda J^+ e            =>   de/dt = -lambda e

(exponential decay along a straight line in the image) while J has full rank. J is singular
only when the target's line of sight is vertical (panning then cannot move it). The rates are
limited to ``max_rate`` by scaling both by the same factor, which keeps the image motion's
direction, so the error still decreases, only slower.

Sign conventions: w_pan > 0 turns the optical axis to the left (counter-clockwise about world
+z seen from above, the sign of a neck yaw joint about the torso's +z); w_tilt > 0 turns it down
(about the camera's left axis, the sign of a neck pitch joint about the head's +y: NAO's
``HeadPitch``). The full-body IK takes a gaze point: command
``gaze_point(p_cam, next_gaze_direction(R_cam, correction, dt), distance)`` each period.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, SensorInputError, require_finite, require_positive

FloatArray = NDArray[np.float64]

MJ_TO_VISION = np.diag([1.0, -1.0, -1.0])
"""MuJoCo camera axes (x right, y up, z back) to vision axes (x right, y down, z forward)."""


class PinholeIntrinsics(Protocol):
    """What the law needs of a camera: image size (px) and focal length (px)."""

    @property
    def width(self) -> int: ...

    @property
    def height(self) -> int: ...

    @property
    def focal(self) -> float: ...


@dataclass(frozen=True)
class VisualServoParameters:
    """Gains of the tracking law.

    Attributes:
        gain: lambda, the exponential decay rate of the image error (1/s).
        max_rate: limit of |w_pan| and |w_tilt| (rad/s).
    """

    gain: float = 4.0
    max_rate: float = 2.0

    def __post_init__(self) -> None:
        require_positive("visual servo gain lambda (1/s)", self.gain)
        require_positive("visual servo max_rate (rad/s)", self.max_rate)


@dataclass(frozen=True)
class GazeCorrection:
    """The head rates of one step of the law.

    Attributes:
        pan_rate: w_pan, about world +z (rad/s); > 0 turns the gaze left.
        tilt_rate: w_tilt, about the camera's left axis (rad/s); > 0 turns the gaze down.
        error: the image error e = (x, y) it was computed from (normalized, shape (2,)).
        saturated: whether the rates were scaled down to ``max_rate``.
    """

    pan_rate: float
    tilt_rate: float
    error: FloatArray
    saturated: bool = False


def image_error(
    centroid: FloatArray | tuple[float, float], camera: PinholeIntrinsics
) -> FloatArray:
    """e = ((u - W/2) / f, (v - H/2) / f): the normalized image coordinates (2,) of the pixel
    ``centroid`` (u right, v down, px) relative to the principal point (the image centre)."""
    c = np.asarray(centroid, dtype=float)
    if c.shape != (2,):
        raise SensorInputError(f"centroid must have shape (2,) (u, v px), got {c.shape}")
    if not np.isfinite(c).all():
        raise SensorInputError(f"centroid must be finite, got {c}")
    require_positive("focal length (px)", float(camera.focal))
    return (c - np.array([camera.width / 2.0, camera.height / 2.0])) / camera.focal


def rotation_interaction_matrix(error: FloatArray) -> FloatArray:
    """L_w (2, 3): image velocity of the point at ``error`` (x, y) per camera angular velocity
    (rad/s, vision frame c)."""
    x, y = float(error[0]), float(error[1])
    return np.array([[x * y, -(1.0 + x * x), y], [1.0 + y * y, -x * y, -x]])


def pan_tilt_jacobian(error: FloatArray, camera_rotation: FloatArray) -> FloatArray:
    """J (2, 2): image velocity of the point at ``error`` per (w_pan, w_tilt) (rad/s), for a
    camera of world rotation ``camera_rotation`` (3, 3) (MuJoCo camera frame)."""
    r_vision = np.asarray(camera_rotation, dtype=float) @ MJ_TO_VISION
    axes = np.column_stack([r_vision[2, :], [-1.0, 0.0, 0.0]])  # a_pan = R_c^T e_z, a_tilt
    return rotation_interaction_matrix(error) @ axes


def gaze_correction(
    error: FloatArray, camera_rotation: FloatArray, parameters: VisualServoParameters
) -> GazeCorrection:
    """(w_pan, w_tilt) = -lambda J^+ e, rate-limited (see the module docstring).

    Args:
        error: e = (x, y), normalized image coordinates of the target (2,), from
            :func:`image_error`.
        camera_rotation: the camera's world rotation (3, 3), MuJoCo camera frame.
        parameters: gain and rate limit.
    """
    e = np.asarray(error, dtype=float)
    if e.shape != (2,):
        raise SensorInputError(f"image error must have shape (2,), got {e.shape}")
    if not np.isfinite(e).all():
        raise SensorInputError(f"image error must be finite, got {e}")
    rotation = _rotation(camera_rotation)
    rates = -parameters.gain * (np.linalg.pinv(pan_tilt_jacobian(e, rotation)) @ e)
    peak = float(np.max(np.abs(rates)))
    saturated = peak > parameters.max_rate
    if saturated:
        rates *= parameters.max_rate / peak
    return GazeCorrection(float(rates[0]), float(rates[1]), e.copy(), saturated)


def angular_velocity(camera_rotation: FloatArray, correction: GazeCorrection) -> FloatArray:
    """The camera's angular velocity (3,) (rad/s, world) of ``correction``:
    w_pan e_z + w_tilt l, l the camera's left axis (minus the MuJoCo camera's x axis)."""
    rotation = _rotation(camera_rotation)
    left = -rotation[:, 0]
    return correction.pan_rate * np.array([0.0, 0.0, 1.0]) + correction.tilt_rate * left


def next_gaze_direction(
    camera_rotation: FloatArray, correction: GazeCorrection, dt: float
) -> FloatArray:
    """The unit direction (3,) (world) of the optical axis after turning the camera of world
    rotation ``camera_rotation`` (3, 3) (MuJoCo frame, axis -z) at the rates of ``correction``
    for ``dt`` (s) (constant angular velocity, Rodrigues' formula)."""
    require_positive("dt (s)", dt)
    rotation = _rotation(camera_rotation)
    axis = -rotation[:, 2]
    axis = axis / np.linalg.norm(axis)
    rotvec = angular_velocity(rotation, correction) * dt
    angle = float(np.linalg.norm(rotvec))
    if angle < 1e-12:
        return axis
    k = rotvec / angle
    turned = (
        axis * math.cos(angle)
        + np.cross(k, axis) * math.sin(angle)
        + k * float(k @ axis) * (1.0 - math.cos(angle))
    )
    return turned / np.linalg.norm(turned)


def gaze_point(camera_position: FloatArray, direction: FloatArray, distance: float) -> FloatArray:
    """The point (3,) (m, world) ``distance`` (m) from ``camera_position`` (3,) along
    ``direction`` (3,) (normalized here): the target of the full-body IK's gaze task."""
    position = np.asarray(camera_position, dtype=float)
    d = np.asarray(direction, dtype=float)
    if position.shape != (3,) or d.shape != (3,):
        raise ParameterError(
            f"camera position and direction must have shape (3,), got {position.shape} and "
            f"{d.shape}"
        )
    require_finite("camera position (m)", position)
    require_finite("gaze direction", d)
    require_positive("gaze distance (m)", distance)
    norm = float(np.linalg.norm(d))
    if norm < 1e-9:
        raise ParameterError(f"gaze direction must be non-zero, got {d}")
    return position + distance * d / norm


def _rotation(camera_rotation: FloatArray) -> FloatArray:
    rotation = np.asarray(camera_rotation, dtype=float)
    if rotation.shape != (3, 3):
        raise ParameterError(f"camera rotation must have shape (3, 3), got {rotation.shape}")
    require_finite("camera rotation", rotation)
    return rotation
