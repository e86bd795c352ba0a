"""Gravity-sag feed-forward for the position servos of a walking robot.

A position servo holds a load torque tau only with an error: kp (u - q) = tau, i.e. it sags by
tau / kp (about 0.01 rad on a loaded leg). In single support that sag tilts the whole robot
towards the swing side, so the swing foot strikes the floor early. The feed-forward adds the
expected sag to the set points, u = q_cmd + tau_ff / kp, with the quasi-static joint torques of
the commanded configuration q_cmd (nq,) carrying the weight through the planned contacts:

    tau_ff = g(q_cmd) - sum_feet J_foot(q_cmd)^T w_foot,

g the gravity generalized force (``qfrc_bias`` at zero velocity), J_foot (6, nv) the sole-site
Jacobian and w_foot = (force (3,) N, moment (3,) N m, world) the foot's share of the weight:
the whole weight on the support foot in single support, applied at the planned ZMP clipped to
the sole; in double support split between the feet by where the planned ZMP lies between them.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError
from coexistence.robots.fullbody import FullBodyConstants

FloatArray = NDArray[np.float64]


class SagFeedForward:
    """Quasi-static sag feed-forward (module docstring) for one robot in a scene model.

    Args:
        model: the scene model (position actuators on hinge joints; robot free joint first).
        robot: the robot's constants (sole sites, root body, foot size from the foot geoms).
    """

    def __init__(self, model: mujoco.MjModel, robot: FullBodyConstants) -> None:
        kp = model.actuator_gainprm[:, 0]
        if np.any(kp <= 0.0):
            raise ParameterError("every actuator must be a position servo with kp > 0")
        self._model = model
        self._data = mujoco.MjData(model)
        self._inv_kp = 1.0 / kp
        self._dof = model.jnt_dofadr[model.actuator_trnid[:, 0]].copy()
        root = model.body(robot.root_body).id
        self._weight = float(model.body_subtreemass[root] * -model.opt.gravity[2])
        self._sites = (model.site(robot.left_foot.sole_site).id,
                       model.site(robot.right_foot.sole_site).id)  # fmt: skip
        self._half = model.geom(robot.left_foot.geom).size[:2].copy()
        self._jac = np.zeros((6, model.nv))

    def offsets(
        self, q: FloatArray, zmp: FloatArray, left_share: float, left_down: bool, right_down: bool
    ) -> FloatArray:
        """Set-point offsets tau_ff / kp (nu,) (rad) for configuration ``q`` (nq,), planned ZMP
        ``zmp`` (2,) (m, world) and the left foot's share of the weight (0..1)."""
        m, d = self._model, self._data
        d.qpos[:] = q
        d.qvel[:] = 0.0
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_rne(m, d, 0, d.qfrc_bias)
        tau = d.qfrc_bias.copy()
        shares = (left_share, 1.0 - left_share)
        for site, share, down in zip(self._sites, shares, (left_down, right_down), strict=True):
            if not down or share <= 0.0:
                continue
            centre = d.site_xpos[site]
            rot = d.site_xmat[site].reshape(3, 3)
            local = rot[:2, :2].T @ (zmp - centre[:2])
            cop = rot[:2, :2] @ np.clip(local, -self._half, self._half) if share >= 1.0 else 0.0
            fz = share * self._weight
            ax, ay = (np.zeros(2) + cop).tolist()
            # force (0, 0, fz) and its moment arm x force about the sole site, arm = (ax, ay, 0)
            wrench = np.array([0.0, 0.0, fz, ay * fz - 0.0 * 0.0, 0.0 * 0.0 - ax * fz,
                               ax * 0.0 - ay * 0.0])  # fmt: skip
            mujoco.mj_jacSite(m, d, self._jac[:3], self._jac[3:], site)
            tau -= self._jac.T @ wrench
        return tau[self._dof] * self._inv_kp
