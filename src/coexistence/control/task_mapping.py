"""From a locomotion output to the whole-body IK reference (see
:mod:`coexistence.plants.mujoco.fullbody_loop`, step 3, and "CoM offset compensation" and
"Capture-point feedback" there): the CoM at the plan's next sample, minus the estimated offset
between the measured and the IK model's CoM, plus the capture-point feedback
``k (xi_plan - xi_measured) / eta`` (xi = c + c_dot / eta, eq. 5.15); the support feet on their
footsteps, the swing foot on its trajectory; the torso at the feet heading; the head ahead."""

from __future__ import annotations

import math
from typing import Protocol

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.control.kinematic_controller import KinematicController
from coexistence.control.loop_settings import LoopSettings
from coexistence.control.references import ArmPosture, HandTargets, WholeBodyReference
from coexistence.errors import ParameterError, require_positive
from coexistence.gait.footsteps import Footstep
from coexistence.gait.locomotion import LocomotionOutput
from coexistence.gait.swing import FootPose
from coexistence.world.frames import mean_angle

FloatArray = NDArray[np.float64]


class MeasuredCom(Protocol):
    """The measured CoM: ``com`` (3,) (m) and ``com_velocity`` (3,) (m/s), plan frame."""

    @property
    def com(self) -> FloatArray: ...

    @property
    def com_velocity(self) -> FloatArray: ...


def foot_pose(step: Footstep, z: float = 0.0) -> FootPose:
    """The sole pose of a footstep on the floor (z in m)."""
    return FootPose(np.array([step.x, step.y, z]), float(step.yaw))


class TaskMapper:
    """Maps a :class:`LocomotionOutput` and the measured state to a
    :class:`WholeBodyReference` (module docstring, step 3); owns the CoM-offset estimate.

    Args:
        controller: the IK (its model and robot give the CoM of a commanded configuration).
        settings: mapping parameters.
        eta: LIP eta (1/s), for the capture-point feedback.
    """

    def __init__(
        self, controller: KinematicController, settings: LoopSettings, *, eta: float
    ) -> None:
        require_positive("eta (1/s)", eta)
        self.settings = settings
        self.eta = eta
        self._model = controller.model
        self._data = mujoco.MjData(controller.model)
        self._root = controller.model.body(controller.robot.root_body).id
        self._gaze = controller.model.site(controller.robot.gaze_site).id
        self.offset = np.zeros(3)
        self._last_support: tuple[FootPose, FootPose] | None = None

    def model_com(self, q: FloatArray) -> FloatArray:
        """CoM (3,) (m, world) of configuration ``q`` (nq,) in the IK model."""
        self._data.qpos[:] = q
        mujoco.mj_kinematics(self._model, self._data)
        mujoco.mj_comPos(self._model, self._data)
        return np.array(self._data.subtree_com[self._root])

    def update_offset(
        self, measured_com: FloatArray, q_command: FloatArray, dt: float, *, hold: bool = False
    ) -> None:
        """Low-pass the offset between the measured CoM and the commanded one (first order,
        time constant ``offset_time_constant``); ``hold``: keep the estimate as it is (a
        disturbance, see ``LoopSettings.offset_hold_error``)."""
        model_com = self.model_com(q_command)  # also places the gaze site for reference()
        if hold:
            return
        tau = self.settings.offset_time_constant
        error = measured_com - model_com
        if tau == 0.0:  # incremental mapping: the IK CoM moves by the plan's increment
            self.offset = error
            return
        self.offset += (1.0 - math.exp(-dt / tau)) * (error - self.offset)

    def reference(
        self,
        t: float,
        dt: float,
        state: MeasuredCom,
        output: LocomotionOutput,
        *,
        head_target: FloatArray | None = None,
        hands: HandTargets | None = None,
        arm_posture: ArmPosture | None = None,
    ) -> WholeBodyReference:
        """The IK reference for the end of the period ``[t, t + dt]``.

        The CoM target is ``output.planned_state`` (a planned gait or standing: the plan's CoM
        one period later, its velocity for the capture-point feedback) or else
        ``com_plan[0]`` (the MPC; velocity from ``com_plan[1]``); without either, the measured
        CoM is held. ``head_target`` (3,) (m, world) overrides the default gaze
        (``gaze_distance`` ahead at gaze height); ``hands`` (same frame) are passed on as the
        hand-position targets of the IK (none by default).
        """
        s = self.settings
        plan_velocity: FloatArray | None = None
        if output.planned_state is not None:
            com_xy = np.array(output.planned_state.com, dtype=float)
            plan_velocity = np.asarray(output.planned_state.com_velocity, dtype=float)
        elif len(output.com_plan):
            com_xy = np.array(output.com_plan[0], dtype=float)
            if len(output.com_plan) >= 2:
                plan_velocity = (output.com_plan[1] - output.com_plan[0]) / dt
        else:  # no plan (generator FAILED): hold the measured CoM
            com_xy = state.com[:2].copy()
        if s.dcm_gain > 0.0 and plan_velocity is not None:
            xi_plan = com_xy + plan_velocity / self.eta
            xi_measured = state.com[:2] + state.com_velocity[:2] / self.eta
            com_xy = com_xy + s.dcm_gain * (xi_plan - xi_measured) / self.eta
        com = np.array([com_xy[0], com_xy[1], s.com_height]) - self.offset
        feet = self._feet(t + dt, output)
        heading = mean_angle([feet[0].yaw, feet[1].yaw])
        if head_target is None:
            gaze_height = float(self._data.site_xpos[self._gaze][2])
            ahead = s.gaze_distance * np.array([math.cos(heading), math.sin(heading), 0.0])
            head_target = np.array([com[0], com[1], gaze_height]) + ahead
        return WholeBodyReference(
            com=com,
            com_velocity=np.zeros(3),
            left_foot=feet[0],
            right_foot=feet[1],
            head_target=head_target,
            torso_yaw=heading,
            hands=hands,
            arm_posture=arm_posture,
        )

    def _feet(self, t: float, output: LocomotionOutput) -> tuple[FootPose, FootPose]:
        """(left, right) sole targets at ``t``: support feet on the floor, swing on its
        trajectory (aimed ``touchdown_depth`` below the floor near touch-down)."""
        poses: dict[int, FootPose] = {int(f.side): foot_pose(f) for f in output.phase.support}
        swing = output.swing
        if swing is not None:
            position, yaw = swing.evaluate(t)
            tau = (t - swing.t_lift) / (swing.t_touch - swing.t_lift)
            depth = self.settings.touchdown_depth * min(1.0, max(0.0, 4.0 * tau - 3.0))
            position = np.array(position, dtype=float)
            position[2] -= depth
            poses[int(swing.touch_down.side)] = FootPose(position, float(yaw))
        if len(poses) != 2:
            raise ParameterError(
                f"the gait phase must place both feet (support + swing), got sides {list(poses)}"
            )
        left = poses[1]
        right = poses[-1]
        return left, right
