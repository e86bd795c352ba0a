"""Planar poses and frame changes, and the frame of the plan (:class:`PlanFrame`).

A pose is (x (m), y (m), theta (rad)) of a body frame in the world frame, shape (3,) or (n, 3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def wrap_angle(angle: float) -> float:
    """Angle wrapped to (-pi, pi] (rad)."""
    wrapped = math.remainder(angle, 2.0 * math.pi)  # in [-pi, pi]
    return math.pi if wrapped == -math.pi else wrapped


def wrap_angles(angles: ArrayLike) -> FloatArray:
    """Vectorised :func:`wrap_angle`, same shape as ``angles``."""
    a = np.asarray(angles, dtype=float)
    wrapped = np.asarray(np.remainder(a + math.pi, 2.0 * math.pi) - math.pi)
    return np.where(wrapped == -math.pi, math.pi, wrapped)


def mean_angle(angles: ArrayLike) -> float:
    """Circular mean (rad) of ``angles`` (n,) (rad): atan2(sum sin, sum cos), e.g. the heading
    of a pair of feet (the arithmetic mean is wrong across +-pi)."""
    if isinstance(angles, list | tuple) and angles and all(type(v) is float for v in angles):
        # the loop's pair of yaws: the same sums as below, from 0.0 in the same order
        s = c = 0.0
        for v in angles:
            s += math.sin(v)
            c += math.cos(v)
        return math.atan2(s, c)
    a = np.asarray(angles, dtype=float)
    return math.atan2(float(np.sum(np.sin(a))), float(np.sum(np.cos(a))))


def to_frame(pose: ArrayLike, points: ArrayLike) -> FloatArray:
    """World points (..., 2) expressed in the frame of ``pose`` (3,) (m)."""
    x, y, theta = (float(v) for v in np.asarray(pose, dtype=float))
    return _to_frame(x, y, math.cos(theta), math.sin(theta), np.asarray(points, dtype=float))


def _to_frame(x: float, y: float, c: float, s: float, p: FloatArray) -> FloatArray:
    """:func:`to_frame` with the pose's origin and the cosine and sine of its angle (one point
    (2,) in scalar arithmetic: the same operations as the array form)."""
    if p.shape == (2,):
        dx, dy = float(p[0]) - x, float(p[1]) - y
        return np.array([c * dx + s * dy, -s * dx + c * dy])
    ax, ay = p[..., 0] - x, p[..., 1] - y
    return np.stack([c * ax + s * ay, -s * ax + c * ay], axis=-1)


def rotate_to_frame(pose: ArrayLike, vectors: ArrayLike) -> FloatArray:
    """World vectors (..., 2) (free vectors: velocities, directions) in the frame of ``pose``."""
    theta = float(np.asarray(pose, dtype=float)[2])
    c, s = math.cos(theta), math.sin(theta)
    v = np.asarray(vectors, dtype=float)
    return np.stack([c * v[..., 0] + s * v[..., 1], -s * v[..., 0] + c * v[..., 1]], axis=-1)


def rotate_to_world(pose: ArrayLike, vectors: ArrayLike) -> FloatArray:
    """Vectors (..., 2) given in the frame of ``pose``, expressed in the world frame."""
    theta = float(np.asarray(pose, dtype=float)[2])
    return _rotate(math.cos(theta), math.sin(theta), np.asarray(vectors, dtype=float))


def _rotate(c: float, s: float, v: FloatArray) -> FloatArray:
    """Vectors (..., 2) rotated by the angle of cosine ``c`` and sine ``s`` (one vector (2,) in
    scalar arithmetic: the same operations as the array form)."""
    if v.shape == (2,):
        v0, v1 = float(v[0]), float(v[1])
        return np.array([c * v0 - s * v1, s * v0 + c * v1])
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def poses_to_world(pose: ArrayLike, local_poses: ArrayLike) -> FloatArray:
    """Poses (..., 3) given in the frame of ``pose`` (3,), expressed in the world frame."""
    origin = np.asarray(pose, dtype=float)
    local = np.asarray(local_poses, dtype=float)
    xy = rotate_to_world(origin, local[..., :2]) + origin[:2]
    theta = local[..., 2] + origin[2]
    return np.concatenate([xy, theta[..., None]], axis=-1)


@dataclass(frozen=True)
class PlanFrame:
    """Where the frame of the plan (the walking generator's: its footsteps, CoM and ZMP) lies
    in the world: world = R(yaw) plan + (x, y), (m, m, rad). The identity on a robot whose
    feet land where they are planned (the reduced model); on the full body it is the footstep
    drift estimate (the planar motion taking the planned footsteps to the real soles)."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0

    @classmethod
    def from_array(cls, drift: ArrayLike) -> PlanFrame:
        """From (x, y, yaw) (3,) (m, m, rad)."""
        x, y, yaw = (float(v) for v in np.asarray(drift, dtype=float))
        return cls(x, y, yaw)

    @property
    def pose(self) -> FloatArray:
        """(x, y, yaw) (3,) (m, m, rad)."""
        return np.array([self.x, self.y, self.yaw])

    def to_world(self, points: ArrayLike) -> FloatArray:
        """Plan-frame points (..., 2) (m) in the world."""
        p = np.asarray(points, dtype=float)
        return _rotate(math.cos(self.yaw), math.sin(self.yaw), p) + np.array([self.x, self.y])

    def to_plan(self, points: ArrayLike) -> FloatArray:
        """World points (..., 2) (m) in the frame of the plan."""
        p = np.asarray(points, dtype=float)
        return _to_frame(self.x, self.y, math.cos(self.yaw), math.sin(self.yaw), p)
