"""State estimation from proprioception: the typed inputs and outputs of the estimator.

What a humanoid measures without ground truth (an IMU on the base, joint encoders, a normal
force per foot) is a :class:`SensorReadings`; what the estimator gives the walking loop is a
:class:`BodyEstimate` (base pose, CoM, CoM velocity, coarse ZMP, the sole poses as
:class:`~coexistence.control.drift.MeasuredSole`). The forward kinematics of the robot is a
:class:`BodyKinematics` (joint positions -> the soles and the CoM in the IMU frame), so the
estimator (:class:`~coexistence.control.estimation_odometry.KinematicOdometry`) runs on any
kinematic model: the MuJoCo description in simulation, Pinocchio or the vendor's model on
the real robot.

Frames: "world" is the odometry frame (z up, fixed at the initial pose); the base frame is
the IMU's (rigid with the root body).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from coexistence.control.drift import MeasuredSole
from coexistence.errors import SensorInputError
from coexistence.gait.footsteps import Side
from coexistence.gait.lipm import LipState

FloatArray = NDArray[np.float64]


def _vector(name: str, value: FloatArray, shape: tuple[int, ...]) -> None:
    if value.shape != shape:
        raise SensorInputError(f"{name} must have shape {shape}, got {value.shape}")
    if not np.isfinite(value).all():
        raise SensorInputError(f"{name} must be finite, got {value!r}")


@dataclass(frozen=True)
class SensorReadings:
    """One sample of the robot's proprioceptive sensors.

    Attributes:
        time: sample time (s).
        gyro: angular velocity of the base (3,) (rad/s, IMU frame).
        accelerometer: specific force (3,) (m/s^2, IMU frame): acceleration minus gravity,
            (0, 0, +9.81) at rest upright.
        joint_positions: encoder angles (n,) (rad), in the kinematics' joint order.
        joint_velocities: (n,) (rad/s), same order.
        foot_forces: normal ground-reaction force on the (left, right) foot (N).
    """

    time: float
    gyro: FloatArray
    accelerometer: FloatArray
    joint_positions: FloatArray
    joint_velocities: FloatArray
    foot_forces: tuple[float, float]

    def __post_init__(self) -> None:
        if not math.isfinite(self.time):
            raise SensorInputError(f"time must be finite, got {self.time!r}")
        _vector("gyro (rad/s)", self.gyro, (3,))
        _vector("accelerometer (m/s^2)", self.accelerometer, (3,))
        n = self.joint_positions.shape
        if len(n) != 1:
            raise SensorInputError(f"joint_positions must be (n,), got shape {n}")
        _vector("joint_positions (rad)", self.joint_positions, n)
        _vector("joint_velocities (rad/s)", self.joint_velocities, n)
        _vector("foot_forces (N)", np.asarray(self.foot_forces, dtype=float), (2,))


@dataclass(frozen=True)
class Pose:
    """A rigid pose: ``rotation`` (3, 3) and ``position`` (3,) (m) of a frame in a parent."""

    rotation: FloatArray
    position: FloatArray

    @property
    def yaw(self) -> float:
        """Heading of the frame's x axis about the parent's z (rad)."""
        return math.atan2(float(self.rotation[1, 0]), float(self.rotation[0, 0]))


@dataclass(frozen=True)
class BodyFrames:
    """The forward kinematics of one configuration, in the IMU (base) frame: the sole frames
    (centre of the sole rectangle, z along the sole normal) and the whole-body CoM (3,) (m)."""

    left_sole: Pose
    right_sole: Pose
    com: FloatArray

    def sole(self, side: Side) -> Pose:
        return self.left_sole if side is Side.LEFT else self.right_sole


class BodyKinematics(Protocol):
    """The robot's forward kinematics: joint angles (n,) (rad) -> :class:`BodyFrames`."""

    @property
    def n_joints(self) -> int: ...

    def frames(self, joint_positions: FloatArray) -> BodyFrames: ...


@dataclass(frozen=True)
class BodyEstimate:
    """The estimated state (world = odometry frame).

    Attributes:
        time: s.
        base: pose of the base (IMU) frame in the world.
        com: CoM (3,) (m); com_velocity: (3,) (m/s).
        zmp: (2,) (m): the foot-force-weighted mean of the loaded sole centres (a coarse
            centre of pressure: one normal force per foot), the CoM projection without
            contact.
        soles: the sole poses by side (world), with the contact read from the foot forces.
        stance: the feet the odometry is anchored on this sample (empty: none loaded, the
            base moved with its last velocity).
    """

    time: float
    base: Pose
    com: FloatArray
    com_velocity: FloatArray
    zmp: FloatArray
    soles: Mapping[Side, MeasuredSole]
    stance: tuple[Side, ...]

    def lip_state(self) -> LipState:
        """The horizontal LIP state (m, m/s, world)."""
        return LipState(self.com[:2].copy(), self.com_velocity[:2].copy(), self.zmp.copy())

    @property
    def yaw(self) -> float:
        """Base heading (rad, world)."""
        return self.base.yaw
