"""Quantities every exporter draws, derived from a run's arrays (world frame, SI units).

- the capture point, eq. 5.15: ``xi = c + c_dot / eta`` with ``eta = sqrt(g / z_CoM)``
  (eq. 3.2), ``z_CoM`` the CoM height of each sample;
- the feet: each foot rests where it last touched down (``footsteps``), so the swing is not
  drawn; before a side's first touch-down its pose is NaN;
- the robot base: the free joint of ``q`` on the full body; on the reduced model the CoM's
  ground point with the heading of the two feet (their circular mean).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError
from coexistence.gait.lipm import GRAVITY

FloatArray = NDArray[np.float64]


def capture_point(com: FloatArray, com_vel: FloatArray) -> FloatArray:
    """Capture point (n, 2) m of CoM ``com`` (n, 3) m and velocity ``com_vel`` (n, 3) m/s,
    eq. 5.15 with ``eta = sqrt(g / z)`` per sample."""
    z = com[:, 2]
    if np.any(z <= 0.0):
        raise ParameterError(f"CoM height must be > 0 m for eta = sqrt(g/z), min {z.min():g}")
    eta = np.sqrt(GRAVITY / z)
    return com[:, :2] + com_vel[:, :2] / eta[:, None]


def support_feet(t: FloatArray, footsteps: FloatArray) -> FloatArray:
    """Feet poses (n, 2, 3): [:, 0] left, [:, 1] right, each (x m, y m, yaw rad), the last
    touch-down of that side at or before ``t`` (n,) s; NaN before the first."""
    feet = np.full((t.shape[0], 2, 3), np.nan)
    for column, side in ((0, 1.0), (1, -1.0)):
        steps = footsteps[footsteps[:, 4] == side]
        if steps.shape[0] == 0:
            continue
        steps = steps[np.argsort(steps[:, 0], kind="stable")]
        index = np.searchsorted(steps[:, 0], t, side="right") - 1
        valid = index >= 0
        feet[valid, column] = steps[index[valid], 1:4]
    return feet


def base_pose(com: FloatArray, feet: FloatArray, q: FloatArray | None = None) -> FloatArray:
    """Base pose (n, 7): position (x, y, z) m and quaternion (w, x, y, z).

    With the full body's ``q`` (n, nq >= 7), its free joint. Otherwise the CoM's ground point
    at height 0 with yaw the circular mean of the feet ``feet`` (n, 2, 3) that are known."""
    if q is not None:
        if q.ndim != 2 or q.shape[1] < 7 or q.shape[0] != com.shape[0]:
            raise ParameterError(f"q must be (n, >=7) with n = {com.shape[0]}, got {q.shape}")
        return q[:, :7].copy()
    yaw = np.zeros(com.shape[0])
    for i in range(com.shape[0]):
        known = feet[i, :, 2][np.isfinite(feet[i, :, 2])]
        if known.size:
            yaw[i] = math.atan2(float(np.sum(np.sin(known))), float(np.sum(np.cos(known))))
    pose = np.zeros((com.shape[0], 7))
    pose[:, :2] = com[:, :2]
    pose[:, 3] = np.cos(yaw / 2.0)
    pose[:, 6] = np.sin(yaw / 2.0)
    return pose


def footprint(base: FloatArray) -> FloatArray:
    """Ground pose (n, 3) (x m, y m, yaw rad) under base poses ``base`` (n, 7), the yaw of
    the quaternion (w, x, y, z): atan2(2 (w z + x y), 1 - 2 (y^2 + z^2))."""
    w, x, y, z = base[:, 3], base[:, 4], base[:, 5], base[:, 6]
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.stack([base[:, 0], base[:, 1], yaw], axis=1)


def yaw_quaternion(yaw: FloatArray) -> FloatArray:
    """Quaternions (..., 4) (w, x, y, z) of rotations by ``yaw`` (...) rad about z."""
    y = np.asarray(yaw, dtype=float)
    return np.stack([np.cos(y / 2), np.zeros_like(y), np.zeros_like(y), np.sin(y / 2)], axis=-1)
