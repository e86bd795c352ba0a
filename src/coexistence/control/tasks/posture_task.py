"""Posture task: arms at the manipulation generator's posture (thesis sec. 4.5.2), the head
at rest when there is no gaze target, and every other joint weakly towards the nominal
standing posture (resolves the redundancy of the legs and the waist). The arm of a hand with a
position target keeps its posture at a lower cost, as a regularisation of the hand task (the
arm's redundancy), so that it returns to it once the target is removed."""

from __future__ import annotations

import mink
import mujoco
import numpy as np

from coexistence.control.references import WholeBodyReference
from coexistence.errors import ParameterError
from coexistence.robots.fullbody import FullBodyConstants


class ArmsAndRestPostureTask:
    """A mink posture task with per-joint costs (1/rad) and a per-step target.

    Args:
        model: the robot model; ``rest_q`` (nq,) the nominal configuration.
        arm_cost, head_cost, rest_cost: costs of the arm joints, of the head joints when no gaze
            target is set, and of every other joint.
        reaching_arm_cost: cost of the joints of an arm whose hand has a position target
            (default: ``arm_cost``).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        robot: FullBodyConstants,
        rest_q: np.ndarray,
        *,
        arm_cost: float,
        head_cost: float,
        rest_cost: float,
        reaching_arm_cost: float | None = None,
    ) -> None:
        self.task = mink.PostureTask(model, cost=rest_cost)
        self._rest_q = rest_q.copy()
        self._target = rest_q.copy()

        def qadr(names: tuple[str, ...]) -> np.ndarray:
            return np.array([model.jnt_qposadr[model.joint(n).id] for n in names], dtype=int)

        def dofadr(names: tuple[str, ...]) -> np.ndarray:
            return np.array([model.jnt_dofadr[model.joint(n).id] for n in names], dtype=int)

        self._left_q = qadr(robot.arm_joints_left)
        self._right_q = qadr(robot.arm_joints_right)
        cost = np.full(model.nv, rest_cost)
        cost[:6] = 0.0  # the floating base is set by the other tasks
        cost[dofadr(robot.arm_joints)] = arm_cost
        head = dofadr(robot.head_joints)
        self._cost_gaze, self._cost_rest = cost.copy(), cost.copy()
        self._cost_gaze[head] = rest_cost
        self._cost_rest[head] = head_cost
        self._left_dof = dofadr(robot.arm_joints_left)
        self._right_dof = dofadr(robot.arm_joints_right)
        self._reaching_cost = arm_cost if reaching_arm_cost is None else reaching_arm_cost
        self._cost = cost.copy()
        self.task.set_cost(self._cost_rest)
        self._nominal: tuple[bool, bool, bool] | None = None
        """(gaze, left reaching, right reaching) of the nominal target set last (None: none)."""

    def update(
        self,
        reference: WholeBodyReference,
        *,
        gaze_active: bool,
        reaching: tuple[bool, bool] = (False, False),
    ) -> None:
        """Set the arm targets from ``reference.arm_posture`` (nominal when ``None``);
        ``reaching``: (left, right) hand has a position target (lower arm cost). The nominal
        target with the same costs as the last step is left as it is."""
        posture = reference.arm_posture
        key = (bool(gaze_active), bool(reaching[0]), bool(reaching[1]))
        if posture is None and key == self._nominal:
            return
        self._nominal = key if posture is None else None
        self._target[:] = self._rest_q
        if posture is not None:
            if posture.left.shape != self._left_q.shape or posture.right.shape != (
                self._right_q.shape
            ):
                raise ParameterError(
                    f"arm posture shapes {posture.left.shape}, {posture.right.shape}; expected "
                    f"{self._left_q.shape}, {self._right_q.shape}"
                )
            self._target[self._left_q] = posture.left
            self._target[self._right_q] = posture.right
        self.task.set_target(self._target)
        self._cost[:] = self._cost_gaze if gaze_active else self._cost_rest
        if reaching[0]:
            self._cost[self._left_dof] = self._reaching_cost
        if reaching[1]:
            self._cost[self._right_dof] = self._reaching_cost
        self.task.set_cost(self._cost)
