"""``[estimation]``: where the full body's controller reads its state from.

``source = "ground_truth"`` (default): the simulator's CoM, CoM velocity, ZMP and sole poses.
``source = "sensors"``: the IMU, the joint encoders and the sole force sensors of
:mod:`coexistence.plants.mujoco.sensors`, with white noise of the given standard deviations,
through stance-foot kinematic odometry (:mod:`coexistence.control.estimation_odometry`). The
recording and the metrics stay ground truth; ``metrics.json`` adds the estimation errors.

Defaults: NAO-class sensors (12-bit magnetic joint encoders, a 1.5 mrad step: 0.44 mrad std; a
MEMS gyro and accelerometer sampled at the control rate).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from coexistence.control.estimation_odometry import OdometryParameters
from coexistence.plants.mujoco.sensors import SensorNoise


@dataclass(frozen=True)
class EstimationSection:
    """``[estimation]`` (module docstring).

    Attributes:
        source: "ground_truth" or "sensors".
        gyro_std: gyro noise (rad/s); gyro_bias_std: std of its constant bias (rad/s).
        accelerometer_std: m/s^2.
        joint_position_std: encoder noise (rad); joint_velocity_std: extra white noise (rad/s)
            on the joint velocities, which are the encoder difference over the period (its
            noise included).
        foot_force_std: sole force noise (N).
        seed: the noise's seed.
        tilt_time_constant: the orientation filter's tilt correction (s).
        load_threshold: fraction of the weight on a foot that makes it a stance foot.
    """

    source: Literal["ground_truth", "sensors"] = "ground_truth"
    gyro_std: float = 0.005
    gyro_bias_std: float = 0.0
    accelerometer_std: float = 0.05
    joint_position_std: float = 0.00044
    joint_velocity_std: float = 0.0
    foot_force_std: float = 0.5
    seed: int = 0
    tilt_time_constant: float = 5.0
    load_threshold: float = 0.2

    def __post_init__(self) -> None:
        self.noise()  # validated where they are defined
        self.parameters()

    def noise(self) -> SensorNoise:
        """The sensors' noise model."""
        return SensorNoise(
            gyro=self.gyro_std,
            gyro_bias=self.gyro_bias_std,
            accelerometer=self.accelerometer_std,
            joint_position=self.joint_position_std,
            joint_velocity=self.joint_velocity_std,
            foot_force=self.foot_force_std,
            seed=self.seed,
        )

    def parameters(self) -> OdometryParameters:
        """The odometry's tuning."""
        return OdometryParameters(
            tilt_time_constant=self.tilt_time_constant, load_threshold=self.load_threshold
        )
