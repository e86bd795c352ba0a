"""Coupling task: ``q[follower] = q[leader]`` (NAO's two hip yaw-pitch joints are one motor).

Used as an equality constraint of the IK problem (exact), mirroring the model's joint
equality. Error ``e = q_f - q_l`` (rad), Jacobian the row ``e_f - e_l`` of the velocity space.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np


class JointCouplingTask(mink.Task):
    """``q_follower - q_leader = 0`` for each (follower, leader) hinge pair."""

    def __init__(self, model: mujoco.MjModel, pairs: tuple[tuple[str, str], ...]) -> None:
        super().__init__(cost=np.ones(len(pairs)), gain=1.0)
        self.k = len(pairs)
        self._qadr = np.array(
            [[model.jnt_qposadr[model.joint(n).id] for n in pair] for pair in pairs], dtype=int
        )
        self._jacobian = np.zeros((len(pairs), model.nv))
        for row, pair in enumerate(pairs):
            follower, leader = (model.jnt_dofadr[model.joint(n).id] for n in pair)
            self._jacobian[row, follower] = 1.0
            self._jacobian[row, leader] = -1.0

    def compute_error(self, configuration: mink.Configuration) -> np.ndarray:
        q = configuration.q
        return q[self._qadr[:, 0]] - q[self._qadr[:, 1]]

    def compute_jacobian(self, configuration: mink.Configuration) -> np.ndarray:
        return self._jacobian
