"""The base, CoM and soles from the IMU and the encoders: stance-foot kinematic odometry.

Each sample (:class:`~coexistence.control.estimation.SensorReadings`):

1. orientation R of the base from the :class:`~coexistence.control.estimation_imu.
   ComplementaryFilter` (gyro + accelerometer);
2. forward kinematics of the encoders (:class:`~coexistence.control.estimation.
   BodyKinematics`): sole i at p_i(q) and CoM c(q) in the IMU frame, their velocities
   p_i' = dp_i/dq q', c' = dc/dq q' by a directional finite difference along the encoder
   velocities;
3. stance: a foot is *loaded* when its normal force is at least ``load_threshold`` of the
   robot's weight (none loaded: the most loaded foot above ``contact_threshold``). A loaded
   foot is assumed fixed on the floor: at the sample it becomes loaded its anchor a_i (world)
   is set where the estimate puts it, b + R p_i, at the floor's height (``floor_height``, a
   flat floor); while loaded the anchor does not move;
4. base b = sum_i w_i (a_i - R p_i) / sum_i w_i over the anchored loaded feet, w_i their
   normal forces (the estimate moves smoothly as the weight shifts between the feet); no
   anchored foot: b moves with its last velocity;
5. base velocity: predicted with the accelerometer, b'- = b' + (R a + g) dt, and corrected
   towards the stance-foot kinematics, b'_k = -sum_i w_i [omega_w x R p_i + R p_i'] / sum_i
   w_i (omega_w = R omega), with ``velocity_time_constant``: b' = b'- + (1 - exp(-dt / tau_v))
   (b'_k - b'-) (no anchored foot: b' = b'-). The kinematic velocity carries the encoder
   velocities' noise with the whole body's lever over the stance foot (JVRC-1, 0.05 rad/s per
   joint: 0.1 m/s; fed raw to the capture-point feedback, the robot fell within 3 s); the
   filter keeps it out, the accelerometer keeps its lag out. CoM c_w = b + R c, velocity
   c_w' = b' + omega_w x R c + R c' (c' moves with the limbs' share of the mass only; this
   relative term low-passed with ``relative_time_constant``);
6. soles (b + R p_i, R R_i) with contact when the force is above ``contact_threshold``.

What it cannot see: a stance foot slipping on the floor (translation; its rotation reaches the
estimate through the gyro), the yaw drift of the gyro, kinematic model errors (link lengths,
the sag of the servos is measured by the encoders).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.control.drift import MeasuredSole
from coexistence.control.estimation import (
    BodyEstimate,
    BodyFrames,
    BodyKinematics,
    Pose,
    SensorReadings,
)
from coexistence.control.estimation_imu import ComplementaryFilter, cross
from coexistence.errors import ParameterError, SensorInputError, require_positive
from coexistence.gait.footsteps import Side
from coexistence.gait.lipm import GRAVITY

FloatArray = NDArray[np.float64]

_SIDES = (Side.LEFT, Side.RIGHT)
_GRAVITY = np.array([0.0, 0.0, -GRAVITY])


@dataclass(frozen=True)
class OdometryParameters:
    """Tuning of :class:`KinematicOdometry`.

    Attributes:
        tilt_time_constant: the orientation filter's tilt correction (s).
        load_threshold: a foot carrying at least this fraction of the weight is a stance
            foot (anchored).
        contact_threshold: a foot above this fraction of the weight is in contact.
        velocity_step: step (s) of the directional finite difference along q'.
        velocity_time_constant: the base velocity follows the stance-foot kinematics with
            this time constant (s), predicted with the accelerometer in between.
        relative_time_constant: the CoM's velocity relative to the base is low-passed with this
            time constant (s) (the differentiated encoders' noise; JVRC-1 at 0.44 mrad: the CoP
            on the sole edge 13 % of single support unfiltered).
        floor_height: a stance sole is on a flat floor at this height (m, world): its anchor
            takes this height (None: the height estimated at the touch-down). Without it the
            height drifts at every touch-down (JVRC-1: +4 cm after 23 s; through the CoM-offset
            estimate the IK lowered the CoM by as much and the robot fell at 24 s).
    """

    tilt_time_constant: float = 5.0
    load_threshold: float = 0.2
    contact_threshold: float = 0.05
    velocity_step: float = 1e-3
    velocity_time_constant: float = 0.1
    relative_time_constant: float = 0.03
    floor_height: float | None = 0.0

    def __post_init__(self) -> None:
        require_positive("tilt_time_constant (s)", self.tilt_time_constant)
        require_positive("velocity_step (s)", self.velocity_step)
        require_positive("velocity_time_constant (s)", self.velocity_time_constant)
        require_positive("relative_time_constant (s)", self.relative_time_constant)
        if not 0.0 < self.contact_threshold <= self.load_threshold <= 1.0:
            raise ParameterError(
                "thresholds must satisfy 0 < contact_threshold <= load_threshold <= 1 "
                f"(fractions of the weight), got {self.contact_threshold}, "
                f"{self.load_threshold}"
            )


class KinematicOdometry:
    """Stance-foot kinematic odometry with an IMU orientation filter (module docstring).
    Mutable: one :meth:`update` per sample, in time order.

    Args:
        kinematics: the robot's forward kinematics.
        weight: the robot's weight (N).
        initial_base: the base pose at the first sample (world = odometry frame).
        parameters: tuning.
    """

    def __init__(
        self,
        kinematics: BodyKinematics,
        *,
        weight: float,
        initial_base: Pose,
        parameters: OdometryParameters | None = None,
    ) -> None:
        require_positive("weight (N)", weight)
        self.kinematics = kinematics
        self.parameters = p = parameters or OdometryParameters()
        self._weight = weight
        self.filter = ComplementaryFilter(
            initial_base.rotation, tilt_time_constant=p.tilt_time_constant
        )
        self._base = np.array(initial_base.position, dtype=float)
        self._base_velocity = np.zeros(3)
        self._anchors: dict[Side, FloatArray] = {}
        self._time: float | None = None
        self._velocity_known = False
        self._rate: FloatArray | None = None
        self.estimate: BodyEstimate | None = None

    def update(self, readings: SensorReadings) -> BodyEstimate:
        """Fold in one sample; returns the estimate at its time."""
        q = readings.joint_positions
        if q.shape != (self.kinematics.n_joints,):
            raise SensorInputError(
                f"expected {self.kinematics.n_joints} joint positions, got shape {q.shape}"
            )
        dt = 0.0 if self._time is None else readings.time - self._time
        if self._time is not None and dt <= 0.0:
            raise SensorInputError(
                f"samples must be in time order: {readings.time} s after {self._time} s"
            )
        r = self.filter.rotation if dt == 0.0 else self.filter.update(
            readings.gyro, readings.accelerometer, dt
        )  # fmt: skip
        self._time = readings.time
        h = self.parameters.velocity_step
        frames = self.kinematics.frames(q)
        ahead = self.kinematics.frames(q + h * readings.joint_velocities)
        omega = r @ readings.gyro
        forces = dict(zip(_SIDES, readings.foot_forces, strict=True))
        loaded = self._loaded(forces)
        anchored = [s for s in loaded if s in self._anchors]
        # the base velocity predicted with the accelerometer (world acceleration R a + g)
        predicted = self._base_velocity + dt * (r @ readings.accelerometer + _GRAVITY)
        if anchored:
            w = np.array([forces[s] for s in anchored])
            candidates = [self._anchors[s] - r @ frames.sole(s).position for s in anchored]
            base = np.average(candidates, axis=0, weights=w)
            kinematic = np.average(
                [self._base_velocity_on(r, omega, frames, ahead, s, h) for s in anchored],
                axis=0,
                weights=w,
            )
            if not self._velocity_known:  # the first stance: the kinematics as they are
                self._velocity_known = True
                self._base_velocity = kinematic
            else:
                gain = 1.0 - math.exp(-dt / self.parameters.velocity_time_constant)
                self._base_velocity = predicted + gain * (kinematic - predicted)
        else:
            base = self._base + dt * self._base_velocity
            self._base_velocity = predicted
        rate = self._com_rate(r, omega, frames, ahead, h)
        if self._rate is None or dt == 0.0:
            self._rate = rate
        else:
            tau = self.parameters.relative_time_constant
            self._rate = self._rate + (1.0 - math.exp(-dt / tau)) * (rate - self._rate)
        com_velocity = self._base_velocity + self._rate
        self._base = base
        for side in _SIDES:
            if side not in loaded:
                self._anchors.pop(side, None)
            elif side not in self._anchors:  # touch-down: the foot is where we estimate it
                anchor = base + r @ frames.sole(side).position
                if self.parameters.floor_height is not None:
                    anchor[2] = self.parameters.floor_height  # on the floor
                self._anchors[side] = anchor
        soles = {}
        for side in _SIDES:
            sole = frames.sole(side)
            pose = Pose(r @ sole.rotation, base + r @ sole.position)
            contact = forces[side] >= self.parameters.contact_threshold * self._weight
            soles[side] = MeasuredSole(pose.position[:2].copy(), pose.yaw, bool(contact))
        com = base + r @ frames.com
        total = sum(forces[s] for s in loaded)
        zmp = (
            sum(forces[s] * soles[s].position for s in loaded) / total
            if loaded and total > 0.0
            else com[:2].copy()
        )
        self.estimate = BodyEstimate(
            time=readings.time,
            base=Pose(r.copy(), base.copy()),
            com=com,
            com_velocity=com_velocity,
            zmp=np.asarray(zmp, dtype=float),
            soles=soles,
            stance=tuple(anchored),
        )
        return self.estimate

    def _loaded(self, forces: dict[Side, float]) -> tuple[Side, ...]:
        p, weight = self.parameters, self._weight
        loaded = tuple(s for s in _SIDES if forces[s] >= p.load_threshold * weight)
        if loaded:
            return loaded
        side = max(_SIDES, key=lambda s: forces[s])
        return (side,) if forces[side] >= p.contact_threshold * weight else ()

    @staticmethod
    def _base_velocity_on(
        r: FloatArray, omega: FloatArray, now: BodyFrames, ahead: BodyFrames, side: Side,
        h: float,
    ) -> FloatArray:  # fmt: skip
        """Base velocity (3,) (m/s, world) with the sole of ``side`` fixed (step 5)."""
        sole = now.sole(side).position
        rate = (ahead.sole(side).position - sole) / h
        return -cross(omega, r @ sole) - r @ rate

    @staticmethod
    def _com_rate(
        r: FloatArray, omega: FloatArray, now: BodyFrames, ahead: BodyFrames, h: float
    ) -> FloatArray:
        """Velocity (3,) (m/s, world) of the CoM relative to the base."""
        return cross(omega, r @ now.com) + r @ (ahead.com - now.com) / h
