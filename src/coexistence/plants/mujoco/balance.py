"""The :class:`~coexistence.perception.fall_risk.BalanceSample` of a simulated robot (world
frame): measured CoM, CoM velocity and ZMP, the soles measured in contact at their real poses,
the planned touch-down of the swing foot.

Soles: the corners (+-l/2, +-w/2, 0) of each sole rectangle (:class:`FootGeometry`) in its sole
site's frame, placed by the kinematics of the measured configuration ``state.qpos`` and
projected on the floor (a foot rolling on its edge projects a narrower polygon). A sole counts
when ``state.feet`` flags it in contact, or when all four corners are within
:data:`TOUCH_HEIGHT` of the floor: a foot that has just landed bounces off for single 10 ms
periods (zero contact force) while lying flat on the floor, and dropping it from the support
for those periods made r_fall jump to 1 at every second touch-down of a normal walk.

Frames: the locomotion generators plan in the *frame of the plan*; a planned footstep goes to
the world by the footstep drift of the executor (``FullBodyExecutor.drift``,
:func:`~coexistence.plants.mujoco.fullbody_loop.to_world`): :func:`plan_footstep_to_world`.
The LIP height is the measured CoM height above the floor (z = 0). The torso tilt rate is
d/dt acos(z_z) of the torso's z axis z, from its angular velocity w (z' = w x z): with the
horizontal part t = (z_x, z_y) (|t| = sin theta), theta = atan2(|t|, z_z) and
theta' = z_z (t . t') / |t| - |t| z_z' (|t'| for an upright torso).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.gait.footsteps import Footstep, Side
from coexistence.gait.locomotion import LocomotionOutput
from coexistence.gait.support import foot_rectangle
from coexistence.gait.timing import FootGeometry
from coexistence.perception.fall_risk import BalanceSample
from coexistence.plants.mujoco.fullbody_loop import to_world
from coexistence.plants.mujoco.scene import FullBodyScene, sole_site_ids
from coexistence.plants.mujoco.state import FootContact, RobotState
from coexistence.robots import get_robot

FloatArray = NDArray[np.float64]

MIN_COM_HEIGHT = 0.02
"""Floor of the LIP height (m) used for eta when the CoM is (nearly) on the floor."""

TOUCH_HEIGHT = 0.002
"""A sole whose four corners are this close to the floor (m) is support (module docstring)."""

_SCRATCH: dict[int, tuple[mujoco.MjModel, mujoco.MjData]] = {}
_SCRATCH_SIZE = 4


def _scratch(model: mujoco.MjModel) -> mujoco.MjData:
    """A kinematics-only MjData of ``model`` (kept for the last few models)."""
    entry = _SCRATCH.get(id(model))
    if entry is None or entry[0] is not model:
        if len(_SCRATCH) >= _SCRATCH_SIZE:
            _SCRATCH.pop(next(iter(_SCRATCH)))
        entry = (model, mujoco.MjData(model))
        _SCRATCH[id(model)] = entry
    return entry[1]


def _soles(
    scene: FullBodyScene, qpos: ArrayLike, foot: FootGeometry
) -> tuple[FloatArray, FloatArray, float, tuple[bool, bool]]:
    """(left, right) projected sole corners (4, 2) each, the heading (rad) of ``qpos`` and
    whether each sole lies flat on the floor (every corner within :data:`TOUCH_HEIGHT`)."""
    model = scene.model
    data = _scratch(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    return _soles_of(scene, data, foot)


@functools.cache
def _sole_corners(length: float, width: float) -> FloatArray:
    """The corners (4, 3) (m, sole frame) of a sole rectangle, counter-clockwise from the back
    right; read-only."""
    hx, hy = 0.5 * length, 0.5 * width
    local = np.array([[-hx, -hy, 0.0], [hx, -hy, 0.0], [hx, hy, 0.0], [-hx, hy, 0.0]])
    local.setflags(write=False)
    return local


def _soles_of(
    scene: FullBodyScene, data: mujoco.MjData, foot: FootGeometry
) -> tuple[FloatArray, FloatArray, float, tuple[bool, bool]]:
    """:func:`_soles` of ``data`` whose kinematics are computed."""
    local = _sole_corners(foot.length, foot.width)
    corners = []
    flat = []
    sin = cos = 0.0
    for site in sole_site_ids(scene):
        rot = data.site_xmat[site].reshape(3, 3)
        world = data.site_xpos[site] + local @ rot.T
        corners.append(world[:, :2].copy())
        flat.append(bool((world[:, 2] < TOUCH_HEIGHT).all()))
        sin += float(rot[1, 0])
        cos += float(rot[0, 0])
    return corners[0], corners[1], math.atan2(sin, cos), (flat[0], flat[1])


def sole_corners(
    scene: FullBodyScene, qpos: ArrayLike, foot: FootGeometry
) -> tuple[FloatArray, FloatArray]:
    """(left, right) sole corners projected on the floor (m, world), each (4, 2), for the
    configuration ``qpos`` (nq,)."""
    left, right, _, _ = _soles(scene, qpos, foot)
    return left, right


def heading(scene: FullBodyScene, qpos: ArrayLike) -> float:
    """The robot's heading (rad, world) in configuration ``qpos``: the mean yaw of its two
    sole sites."""
    return _soles(scene, qpos, get_robot(scene.robot.name).foot)[2]


def torso_tilt_rate(scene: FullBodyScene, qpos: ArrayLike, qvel: ArrayLike) -> float:
    """d/dt of the torso tilt (rad/s) in the state (qpos (nq,), qvel (nv,)) (module
    docstring)."""
    model = scene.model
    data = _scratch(model)
    data.qpos[:] = qpos
    data.qvel[:] = qvel
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    mujoco.mj_comVel(model, data)
    return _tilt_rate_of(scene, data)


def _tilt_rate_of(scene: FullBodyScene, data: mujoco.MjData) -> float:
    """:func:`torso_tilt_rate` of ``data`` whose kinematics and com velocities are computed."""
    model = scene.model
    velocity = np.zeros(6)
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, scene.torso_body,
                             velocity, 0)  # fmt: skip
    z = data.xmat[scene.torso_body].reshape(3, 3)[:, 2]
    w = velocity[:3]
    zdot = np.array([w[1] * z[2] - w[2] * z[1], w[2] * z[0] - w[0] * z[2],
                     w[0] * z[1] - w[1] * z[0]])  # w x z  # fmt: skip
    t, tdot = z[:2], zdot[:2]
    sin = float(np.hypot(t[0], t[1]))
    if sin < 1e-9:
        return float(np.hypot(tdot[0], tdot[1]))
    # theta = atan2(|t|, z_z) with |z| = 1: theta' = z_z d|t|/dt - |t| z_z'
    return float(z[2]) * float(t @ tdot) / sin - sin * float(zdot[2])


def plan_footstep_to_world(step: Footstep, drift: ArrayLike) -> Footstep:
    """A footstep of the frame of the plan in the world under ``drift`` (x m, y m, yaw rad)."""
    d = np.asarray(drift, dtype=float)
    xy = to_world(d, step.position)
    return Footstep(float(xy[0]), float(xy[1]), step.yaw + float(d[2]), step.side)


def next_touchdown(
    output: LocomotionOutput, feet: FootContact, drift: ArrayLike
) -> Footstep | None:
    """The next foothold (world frame) of a locomotion output (frame of the plan, mapped by
    ``drift``): the swing foot's planned touch-down, or in double support a planned support
    foot that ``feet`` measures off the floor (it bounced or rolled onto an edge: the plan puts
    it down there; without it a pushed JVRC-1 rolling on one sole read r_fall 0.85 in the
    recovered ``fullbody_push_jvrc1``); None when both planned feet are down."""
    foot = output.swing.touch_down if output.swing is not None else None
    if foot is None:
        up = [f for f in output.phase.support
              if not (feet.left if f.side is Side.LEFT else feet.right)]  # fmt: skip
        foot = up[0] if up else None
    return None if foot is None else plan_footstep_to_world(foot, drift)


def balance_sample(
    state: RobotState,
    scene: FullBodyScene,
    foot: FootGeometry,
    *,
    next_touchdown: Footstep | None = None,
    extra_contacts: Sequence[ArrayLike] | ArrayLike = (),
) -> BalanceSample:
    """The balance sample of ``state`` (module docstring).

    Args:
        state: the measured state (world).
        scene: its scene (the model for the sole kinematics).
        foot: the sole rectangle (``get_robot(name).foot``).
        next_touchdown: the swing foot's planned touch-down, world frame (see
            :func:`next_touchdown`); None standing or in double support.
        extra_contacts: ground projections (j, 2) (m, world) of established hand contacts.
    """
    model = scene.model
    data = _scratch(model)  # one kinematics pass of the measured state for soles and tilt rate
    data.qpos[:] = state.qpos
    data.qvel[:] = state.qvel
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    mujoco.mj_comVel(model, data)
    left, right, yaw, flat = _soles_of(scene, data, foot)
    down = (state.feet.left or flat[0], state.feet.right or flat[1])
    soles = [c for c, d in zip((left, right), down, strict=True) if d]
    support = np.vstack(soles) if soles else np.zeros((0, 2))
    nxt = None if next_touchdown is None else foot_rectangle(next_touchdown, foot)
    extra = np.asarray(extra_contacts, dtype=float).reshape(-1, 2)
    return BalanceSample(
        com=state.com,
        com_velocity=state.com_velocity,
        zmp=state.zmp,
        support=support,
        next_foothold=nxt,
        extra_contacts=extra,
        torso_tilt=float(state.torso_tilt),
        com_height=max(MIN_COM_HEIGHT, float(state.com[2])),
        heading=yaw,
        torso_tilt_rate=_tilt_rate_of(scene, data),
    )
