"""Hand task (manipulation task generator, thesis sec. 4.5.2): a hand site reaches a point.

Position only, e = p_site - p_target (3,) (m, world), with the Jacobian of the site's position
restricted to the joints of the hand's own arm: the hand task can move only its arm, never the
legs, the floating base or the other arm. The balance tasks (feet, CoM) are thus unaffected by
where the hand is asked to go; the arm's mass shifts the CoM, which the CoM task corrects with
the legs as for any posture. The hand's orientation is left to the arm posture, which stays in
the problem as a low-cost regularisation (the arm returns to it once the target is removed).

Why restricted: with the full-body Jacobian, a target out of reach pulled on the whole body
against the CoM task (cost ratio 1:10): NAO's CoM gave way by 4 mm; JVRC-1 leaned until a leg
joint met its limit, then its CoM was 18 mm and a sole 2 mm off their targets.

``lm_damping`` (mink's Levenberg-Marquardt damping: that times the squared weighted error is
added to the Hessian) keeps the arm's step bounded when the target is out of its reach or the
arm is at a joint limit: without it NAO lifting its hand straight up beside the hip (closer to
the shoulder than its folded arm allows) swung its arm at up to 380 rad/s, and the arm's whip
moved the CoM by 11 mm (with the full-body Jacobian: the other arm, 200 rad/s).
"""

from __future__ import annotations

from collections.abc import Sequence

import mink
import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.control.references import HandTarget

FloatArray = NDArray[np.float64]


class HandTask(mink.Task):
    """Position of ``hand_site`` by the joints ``arm_joints`` (MuJoCo names) only.

    Args:
        model: the robot model.
        hand_site: the hand frame (site name).
        arm_joints: the joints the task may move (the hand's arm, shoulder to wrist).
        default_cost: the cost (1/m) of a target without its own.
        lm_damping: Levenberg-Marquardt damping (dimensionless).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        hand_site: str,
        arm_joints: Sequence[str],
        *,
        default_cost: float,
        lm_damping: float = 1.0,
    ) -> None:
        super().__init__(cost=np.full(3, default_cost), gain=1.0, lm_damping=lm_damping)
        self.k = 3
        self.default_cost = default_cost
        self._model = model
        self._site = model.site(hand_site).id
        self._dofs = np.array([model.jnt_dofadr[model.joint(n).id] for n in arm_joints])
        self._jacp = np.zeros((3, model.nv))
        self._jacobian = np.zeros((3, model.nv))
        self.target = np.zeros(3)
        """The current target (3,) (m, world)."""

    def update(self, target: HandTarget | None) -> bool:
        """Aim at ``target.position`` (m); returns False (task inactive) when it is None."""
        if target is None:
            return False
        self.cost[:] = self.default_cost if target.cost is None else target.cost
        self.target = np.asarray(target.position, dtype=float)
        return True

    def compute_error(self, configuration: mink.Configuration) -> FloatArray:
        return np.asarray(configuration.data.site_xpos[self._site] - self.target)

    def compute_jacobian(self, configuration: mink.Configuration) -> FloatArray:
        mujoco.mj_jacSite(self._model, configuration.data, self._jacp, None, self._site)
        self._jacobian[:, self._dofs] = self._jacp[:, self._dofs]
        return self._jacobian
