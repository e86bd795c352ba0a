"""State feedback measured from the simulator: CoM, ZMP from contact forces, contacts, tilt,
fall.

Measured ZMP (centre of pressure of the ground reaction on the floor plane z = h, world frame).
With contact i at p_i = (x_i, y_i, z_i) exerting force f_i = (fx_i, fy_i, fz_i) on the robot,
the moment about p = (x, y, h) has no horizontal component when

    x = sum_i (x_i fz_i - (z_i - h) fx_i) / sum_i fz_i,
    y = sum_i (y_i fz_i - (z_i - h) fy_i) / sum_i fz_i,

(exact for point forces; the (z_i - h) terms only matter because MuJoCo's contact points sit
inside the penetration, a fraction of a millimetre below the floor). In static equilibrium the
ZMP equals the CoM's ground projection; it is undefined (``None``) without ground contact.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.control.gait_phase import FootForces
from coexistence.gait.lipm import LipState
from coexistence.plants.mujoco.scene import FullBodyScene

FloatArray = NDArray[np.float64]

CONTACT_FORCE_THRESHOLD = 1e-3
"""Fraction of the robot's weight above which a foot counts as in contact."""


class FallReason(enum.Enum):
    """Why the robot was declared fallen."""

    ROOT_TOO_LOW = "root below its minimum height"
    TORSO_TILTED = "torso tilted beyond its threshold"
    BODY_ON_FLOOR = "a body other than the feet touches the floor"


@dataclass(frozen=True)
class FootContact:
    """Normal ground-reaction force on each foot (N) and whether it is in contact."""

    left_force: float
    right_force: float
    left: bool
    right: bool

    @property
    def double_support(self) -> bool:
        """Both feet on the ground (any force above :data:`CONTACT_FORCE_THRESHOLD`; the
        gait phase is :mod:`coexistence.control.gait_phase` from :attr:`forces`)."""
        return self.left and self.right

    @property
    def forces(self) -> FootForces:
        """The normal forces (N) as a foot-force reading (what a robot's sole sensors give)."""
        return FootForces(self.left_force, self.right_force)


@dataclass(frozen=True)
class RobotState:
    """What the robot's sensors would give, from the simulator (world frame, SI units).

    Attributes:
        time: simulated time (s).
        com: CoM position (m), shape (3,); com_velocity: (m/s), shape (3,).
        zmp: measured ZMP on the floor (m), shape (2,); ``None`` without ground contact.
        feet: contact forces and flags.
        root_position: root-body origin (m), shape (3,).
        torso_tilt: angle between the torso's z axis and the vertical (rad).
        fell: the robot has fallen (latched); fall_reason: the first reason seen.
        qpos: robot configuration, shape (nq,); qvel: shape (nv,).
    """

    time: float
    com: FloatArray
    com_velocity: FloatArray
    zmp: FloatArray | None
    feet: FootContact
    root_position: FloatArray
    torso_tilt: float
    fell: bool
    fall_reason: FallReason | None
    qpos: FloatArray
    qvel: FloatArray

    def lip_state(self) -> LipState:
        """The horizontal LIP state for the gait generator (ZMP = CoM projection if none)."""
        zmp = self.zmp if self.zmp is not None else self.com[:2]
        return LipState(com=self.com[:2].copy(), com_velocity=self.com_velocity[:2].copy(),
                        zmp=np.asarray(zmp, dtype=float).copy())  # fmt: skip


FloorContact = tuple[int, FloatArray, FloatArray]
"""One robot-floor contact: (robot geom id, point (3,) m, force on the robot (3,) N, world)."""


def robot_floor_contacts(scene: FullBodyScene, data: mujoco.MjData) -> list[FloorContact]:
    """Every robot-floor contact as (robot geom id, point (3,) m, force on the robot (3,) N)."""
    out: list[FloorContact] = []
    if data.ncon == 0:
        return out
    floor = scene.floor_geom
    contact = data.contact
    geom = contact.geom  # (ncon, 2)
    force6 = np.zeros(6)
    for i in np.flatnonzero((geom[:, 0] == floor) | (geom[:, 1] == floor)).tolist():
        if geom[i, 0] == floor:
            robot_geom, sign = int(geom[i, 1]), 1.0
        else:
            robot_geom, sign = int(geom[i, 0]), -1.0
        mujoco.mj_contactForce(scene.model, data, i, force6)
        # Contact frame rows: normal (from geom1 to geom2) then tangents; the force acts on geom2.
        world = contact.frame[i].reshape(3, 3).T @ force6[:3]
        out.append((robot_geom, contact.pos[i].copy(), sign * world))
    return out


def measure_zmp(
    contacts: list[FloorContact], *, floor_height: float = 0.0,
    min_force: float = 1e-6,
) -> FloatArray | None:  # fmt: skip
    """The ZMP (2,) (m) of the contact forces (formula in the module docstring), or ``None``
    when the total normal force is below ``min_force`` (N)."""
    total = mx = my = 0.0
    for _, p, f in contacts:  # scalar arithmetic: a handful of contacts every control period
        px, py, pz = p.tolist()
        fx, fy, fz = f.tolist()
        total += fz
        mx += px * fz - (pz - floor_height) * fx
        my += py * fz - (pz - floor_height) * fy
    if total < min_force:
        return None
    return np.array([mx / total, my / total])


def foot_contact(scene: FullBodyScene, contacts: list[FloorContact], weight: float) -> FootContact:
    """Normal force on each foot geom and the contact flags (force > threshold x weight)."""
    left_geom, right_geom = scene.foot_geoms
    left = sum(f[2] for g, _, f in contacts if g == left_geom)
    right = sum(f[2] for g, _, f in contacts if g == right_geom)
    threshold = CONTACT_FORCE_THRESHOLD * weight
    return FootContact(float(left), float(right), bool(left > threshold), bool(right > threshold))


def torso_tilt(scene: FullBodyScene, data: mujoco.MjData) -> float:
    """Angle between the torso body's z axis and the world vertical (rad)."""
    zz = float(data.xmat[scene.torso_body][8])
    return math.acos(max(-1.0, min(1.0, zz)))


def detect_fall(
    scene: FullBodyScene, data: mujoco.MjData, contacts: list[FloorContact]
) -> FallReason | None:
    """The first fall condition that holds (thresholds from the robot constants), or None."""
    fall = scene.robot.fall
    if data.xpos[scene.root_body][2] < fall.min_root_height:
        return FallReason.ROOT_TOO_LOW
    if torso_tilt(scene, data) > fall.max_tilt:
        return FallReason.TORSO_TILTED
    feet = set(scene.foot_geoms)
    if any(g not in feet for g, _, _ in contacts):
        return FallReason.BODY_ON_FLOOR
    return None
