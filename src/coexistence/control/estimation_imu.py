"""Base orientation from the IMU: a complementary filter on SO(3) (Mahony et al., "Nonlinear
complementary filters on the special orthogonal group", IEEE TAC 2008, explicit form).

With R the base (IMU) orientation in the world, omega the gyro (rad/s, IMU frame) and a the
accelerometer (specific force, IMU frame; it points up at rest), the filter integrates

    R' = R [omega + k_p (a / |a|) x (R^T e_z)]_x ,        k_p = 1 / tilt_time_constant,

i.e. the gyro, corrected towards the gravity direction the accelerometer measures: the tilt
(roll, pitch) error decays with the time constant, the accelerations of walking (a few tenths
of g at the step frequency) are filtered out. The correction is perpendicular to the vertical,
so the yaw is the integral of the gyro alone (not observable from gravity): it drifts with the
gyro's bias and noise. A sample whose |a| is more than ``max_acceleration_error`` from g (an
impact) corrects nothing.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, require_positive
from coexistence.gait.lipm import GRAVITY

FloatArray = NDArray[np.float64]


def skew(v: FloatArray) -> FloatArray:
    """[v]_x (3, 3): skew(v) @ w = v x w."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """a x b for (3,) vectors (np.cross costs ~10x more on single vectors)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])  # fmt: skip


def exp_rotation(phi: FloatArray) -> FloatArray:
    """Rotation (3, 3) of the rotation vector ``phi`` (3,) (rad), Rodrigues' formula."""
    angle = float(np.linalg.norm(phi))
    k = skew(phi)
    if angle < 1e-9:
        return np.eye(3) + k
    return np.eye(3) + math.sin(angle) / angle * k + (1.0 - math.cos(angle)) / angle**2 * k @ k


def orthonormalized(r: FloatArray) -> FloatArray:
    """The rotation closest to ``r`` (3, 3) (polar decomposition, via SVD)."""
    u, _, vt = np.linalg.svd(r)
    out = u @ vt
    if np.linalg.det(out) < 0.0:
        u[:, -1] *= -1.0
        out = u @ vt
    return np.asarray(out, dtype=float)


def yaw_rotation(yaw: float) -> FloatArray:
    """Rotation (3, 3) about z by ``yaw`` (rad)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class ComplementaryFilter:
    """Base orientation from gyro and accelerometer (module docstring). Mutable.

    Args:
        initial: the orientation (3, 3) at the first sample (world from IMU).
        tilt_time_constant: time constant (s) of the accelerometer's tilt correction.
        max_acceleration_error: fraction of g beyond which |a| - g skips the correction.
    """

    def __init__(
        self,
        initial: FloatArray,
        *,
        tilt_time_constant: float = 5.0,
        max_acceleration_error: float = 0.3,
    ) -> None:
        require_positive("tilt_time_constant (s)", tilt_time_constant)
        require_positive("max_acceleration_error (fraction of g)", max_acceleration_error)
        r = np.asarray(initial, dtype=float)
        if r.shape != (3, 3) or not np.allclose(r.T @ r, np.eye(3), atol=1e-6):
            raise ParameterError(f"initial orientation must be a (3, 3) rotation, got {r!r}")
        self.rotation = r.copy()
        """Current estimate (3, 3), world from IMU."""
        self._gain = 1.0 / tilt_time_constant
        self._max_error = max_acceleration_error * GRAVITY
        self._steps = 0

    def update(self, gyro: FloatArray, accelerometer: FloatArray, dt: float) -> FloatArray:
        """Fold in one sample (rad/s, m/s^2, IMU frame) over ``dt`` (s); returns the
        orientation (3, 3)."""
        require_positive("dt (s)", dt)
        omega = np.asarray(gyro, dtype=float).copy()
        a = np.asarray(accelerometer, dtype=float)
        norm = float(np.linalg.norm(a))
        if abs(norm - GRAVITY) <= self._max_error:
            up = self.rotation[2, :]  # R^T e_z: the world vertical in the IMU frame
            omega += self._gain * cross(a / norm, up)
        self.rotation = self.rotation @ exp_rotation(omega * dt)
        self._steps += 1
        if self._steps % 100 == 0:
            self.rotation = orthonormalized(self.rotation)
        return self.rotation
