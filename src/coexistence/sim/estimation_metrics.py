"""How far the full body's state estimate was from the ground truth (``metrics.json``).

Recorded after every tick, at the end of the period: the CoM (horizontal, m) and CoM velocity
(horizontal, m/s) the controller read (:attr:`FullBodyExecutor.measured`) against the
simulator's, and the estimated base (IMU) yaw against the IMU site's (rad), both in the world
(the odometry frame starts on it). With ``[estimation] source = "ground_truth"`` the errors are
zero: the controller reads the truth. The footstep-drift yaw each source produced is
``drift.2`` of :class:`~coexistence.sim.walk_recorder.FullBodyMetrics`.

``com_tracking_*`` of :class:`~coexistence.sim.walk_recorder.FullBodyMetrics` compare the
*true* CoM with the CoM target mapped to the world by the plan frame, which with sensors is
the odometry's: they add the estimation error (the odometry's drift) to the tracking. The
controller's own tracking, the estimated CoM against the same target, is
``estimation_com_tracking_*`` (equal to ``com_tracking_*`` on ground truth). How far that plan
frame is from the one the true soles give (a :class:`~coexistence.control.drift.FootDrift`
with the loop's time constant, fed the simulator's soles alongside) is
``estimation_plan_frame_error_max_m`` / ``_yaw_max_rad``: every world-frame comparison with
the plan (CoM tracking, CoP against the planned ZMP) carries it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from coexistence.control.drift import FootDrift
from coexistence.plants.mujoco.framework_robot import FullBodyRobot
from coexistence.plants.mujoco.fullbody_loop import measured_soles
from coexistence.plants.mujoco.sensors import IMU_SITE
from coexistence.world.frames import wrap_angle


@dataclass(frozen=True)
class EstimationMetrics:
    """Estimation errors over the run (module docstring; SI units).

    Attributes:
        estimation_source: "ground_truth" or "sensors".
        estimation_com_rms_m, estimation_com_max_m: |estimated - true CoM| (horizontal).
        estimation_com_velocity_rms_m_s, estimation_com_velocity_max_m_s: the same for the
            CoM velocity.
        estimation_yaw_rms_rad, estimation_final_yaw_error_rad: base yaw error (the final:
            signed, estimated - true).
        estimation_com_tracking_rms_m, estimation_com_tracking_max_m: |estimated CoM - CoM
            target| (3D, world of the estimate; module docstring).
        estimation_plan_frame_error_max_m, estimation_plan_frame_yaw_error_max_rad: the plan
            frame against the true soles' (module docstring); zero on ground truth.
    """

    estimation_source: str
    estimation_com_rms_m: float
    estimation_com_max_m: float
    estimation_com_velocity_rms_m_s: float
    estimation_com_velocity_max_m_s: float
    estimation_yaw_rms_rad: float
    estimation_final_yaw_error_rad: float
    estimation_com_tracking_rms_m: float
    estimation_com_tracking_max_m: float
    estimation_plan_frame_error_max_m: float
    estimation_plan_frame_yaw_error_max_rad: float

    def to_json(self) -> dict[str, object]:
        return asdict(self)


class EstimationRecorder:
    """Records the estimation errors of a full-body run (module docstring). Mutable."""

    def __init__(self, robot: FullBodyRobot) -> None:
        self.robot = robot
        sensing = robot.executor.estimation is not None
        self._imu = robot.simulation.model.site(IMU_SITE).id if sensing else -1
        self._com: list[float] = []
        self._velocity: list[float] = []
        self._yaw: list[float] = []
        self._tracking: list[float] = []
        self._frame: list[tuple[float, float]] = []
        tau = robot.executor.settings.drift_time_constant
        self._true_drift = FootDrift(time_constant=tau) if sensing and tau is not None else None

    def record(self) -> None:
        """Fold in the period just applied."""
        robot = self.robot
        executor = robot.executor
        truth, measured = executor.state, executor.measured
        reference = robot.last_reference
        if reference is not None:  # the target the recorder's com_tracking uses, in the world
            plan = reference.com + executor.mapper.offset
            target = np.array([*robot.plan_frame.to_world(plan[:2]), plan[2]])
            self._tracking.append(float(np.linalg.norm(measured.com - target)))
        self._com.append(float(np.linalg.norm(measured.com[:2] - truth.com[:2])))
        self._velocity.append(
            float(np.linalg.norm(measured.com_velocity[:2] - truth.com_velocity[:2]))
        )
        estimation = executor.estimation
        if estimation is None:
            self._yaw.append(0.0)
            return
        if self._true_drift is not None and robot.last_output is not None:
            soles = measured_soles(robot.simulation, truth)
            true = self._true_drift.update(soles, robot.last_output, robot.dt)
            error = executor.drift - true
            self._frame.append((float(np.hypot(error[0], error[1])), abs(wrap_angle(error[2]))))
        r = self.robot.simulation.data.site_xmat[self._imu].reshape(3, 3)
        true_yaw = math.atan2(float(r[1, 0]), float(r[0, 0]))
        self._yaw.append(wrap_angle(estimation.estimate.yaw - true_yaw))

    def metrics(self) -> EstimationMetrics:
        """:class:`EstimationMetrics` of the periods recorded (at least one)."""
        com, velocity, yaw = (np.array(x) for x in (self._com, self._velocity, self._yaw))
        if not len(com):
            com = velocity = yaw = np.zeros(1)
        tracking = np.array(self._tracking) if self._tracking else np.zeros(1)
        frame = np.array(self._frame) if self._frame else np.zeros((1, 2))
        sensing = self.robot.executor.estimation is not None
        return EstimationMetrics(
            estimation_source="sensors" if sensing else "ground_truth",
            estimation_com_rms_m=float(np.sqrt(np.mean(com**2))),
            estimation_com_max_m=float(np.max(com)),
            estimation_com_velocity_rms_m_s=float(np.sqrt(np.mean(velocity**2))),
            estimation_com_velocity_max_m_s=float(np.max(velocity)),
            estimation_yaw_rms_rad=float(np.sqrt(np.mean(yaw**2))),
            estimation_final_yaw_error_rad=float(yaw[-1]),
            estimation_com_tracking_rms_m=float(np.sqrt(np.mean(tracking**2))),
            estimation_com_tracking_max_m=float(np.max(tracking)),
            estimation_plan_frame_error_max_m=float(np.max(frame[:, 0])),
            estimation_plan_frame_yaw_error_max_rad=float(np.max(frame[:, 1])),
        )
