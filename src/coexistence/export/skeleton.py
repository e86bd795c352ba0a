"""The full body's joints and links from a run's ``q``, by MuJoCo forward kinematics.

``q`` (n, nq) is the measured configuration of ``trajectory.npz``: the free joint (x, y, z m;
quaternion w, x, y, z) then the hinge joints (rad) in MJCF order. The stick figure is the body
origins ``xpos`` (world, m) joined to their parents' origins.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Skeleton:
    """Links of a full body over time.

    Attributes:
        joint_names: the hinge joints, MJCF order (their angles are ``q[:, 7:]``).
        body_names: the bodies drawn (every body but the world).
        parents: (b,) index into ``body_names`` of each body's parent, -1 for the root.
        points: (m, b, 3) body origins in the world frame (m) at the sampled indices.
        indices: (m,) sample indices of ``points``.
    """

    joint_names: tuple[str, ...]
    body_names: tuple[str, ...]
    parents: NDArray[np.int64]
    points: FloatArray
    indices: NDArray[np.int64]


def hinge_joint_names(robot: str, nq: int) -> tuple[str, ...]:
    """Names of the hinge joints of ``robot``'s MJCF, checked against ``nq`` = 7 + hinges."""
    model = _model(robot)
    if model.nq != nq:
        raise ParameterError(f"q has {nq} columns, the {robot} model has nq = {model.nq}")
    return _hinges(model)


def skeleton(robot: str, q: FloatArray, indices: NDArray[np.int64]) -> Skeleton:
    """The skeleton of ``robot`` at samples ``indices`` of ``q`` (n, nq)."""
    model = _model(robot)
    if q.ndim != 2 or q.shape[1] != model.nq:
        raise ParameterError(f"q must be (n, {model.nq}) for {robot}, got {q.shape}")
    data = mujoco.MjData(model)
    points = np.empty((len(indices), model.nbody - 1, 3))
    for row, i in enumerate(indices):
        data.qpos[:] = q[i]
        mujoco.mj_kinematics(model, data)
        points[row] = data.xpos[1:]
    parents = np.array([int(p) - 1 for p in model.body_parentid[1:]], dtype=np.int64)
    return Skeleton(
        joint_names=_hinges(model),
        body_names=tuple(model.body(b).name for b in range(1, model.nbody)),
        parents=parents,
        points=points,
        indices=np.asarray(indices, dtype=np.int64),
    )


def _hinges(model: mujoco.MjModel) -> tuple[str, ...]:
    return tuple(
        model.joint(j).name
        for j in range(model.njnt)
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
    )


def _model(robot: str) -> mujoco.MjModel:
    from coexistence.robots import get_fullbody

    return mujoco.MjModel.from_xml_path(str(get_fullbody(robot).model_path))
