"""The full body's proprioceptive sensors in MuJoCo, and the estimator fed by them.

:func:`add_sensors` adds to the robot of a scene (MjSpec, at scene build):

- an IMU on the root body (NAO's torso, JVRC-1's pelvis) at the model's site ``imu`` (the
  URDFs' IMU frames: NAO's ImuTorsoAccelerometer_frame, JVRC-1's gsensor; added at the root's
  origin when the model has none), in the site's frame. It reads the *mean* angular velocity
  (rad/s) and specific force (m/s^2) over each control period, as the delta-angle and
  delta-velocity outputs of an IMU integrating at a high rate do: from the change of the
  site's orientation (``framequat``) and velocity (``framelinvel``) over the period. The
  instantaneous ``gyro`` and ``accelerometer`` of one physics step alias the servos' vibration
  (NAO, weight shift: 0.05 rad/s read against 0.02 rad/s mean; the tilt estimate drifted
  0.01 rad in 0.3 s on a noise-free gyro); they give the first reading;
- an encoder on every hinge joint: ``jointpos`` (rad); the joint velocity (rad/s) is the
  difference of the (noisy) encoder readings over the period, as NAO computes it (the
  instantaneous ``jointvel`` vibrates with the servos and gave the kinematic CoM velocity
  0.2 m/s rms of error; independent white noise of 0.05 rad/s on each joint velocity, about
  the differentiated encoders' level but not anti-correlated, made JVRC-1 fall at 39 s of its
  45 s walk);
- a force sensor under each sole: ``touch`` on a box site enclosing the foot's collision box
  (the normal forces of the contacts inside it, N), like NAO's sole FSRs summed.

MuJoCo computes the sensors inside ``mj_step``, before the integration: a reading is one
physics step (1 ms) old. It adds no noise (its ``noise`` attribute is metadata);
:class:`SimulatedSensors` adds white Gaussian noise of :class:`SensorNoise` and a constant
gyro bias drawn once, with its own seeded generator.

:class:`MujocoKinematics` is the :class:`~coexistence.control.estimation.BodyKinematics`
of the estimator: the model's forward kinematics with the root at the origin, on private
data (the simulation's data is never touched). :class:`SensorEstimation` ties sensors and
:class:`~coexistence.control.estimation_odometry.KinematicOdometry` to the full-body loop:
the estimated CoM, CoM velocity and ZMP the controller reads, and the estimated soles for the
footstep drift.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.control.drift import MeasuredSole
from coexistence.control.estimation import BodyEstimate, BodyFrames, Pose, SensorReadings
from coexistence.control.estimation_odometry import KinematicOdometry, OdometryParameters
from coexistence.errors import ParameterError, require_non_negative
from coexistence.gait.footsteps import Side
from coexistence.robots.fullbody import FullBodyConstants

FloatArray = NDArray[np.float64]

IMU_SITE = "imu"
GYRO, ACCELEROMETER = "imu_gyro", "imu_accelerometer"
ORIENTATION, VELOCITY = "imu_orientation", "imu_velocity"
FORCE_SENSORS = ("left_sole_force", "right_sole_force")
TOUCH_MARGIN = 0.005
"""The force sites exceed the foot's collision box by this much (m) on every side."""


def add_sensors(spec: mujoco.MjSpec, robot: FullBodyConstants) -> None:
    """Add the IMU, the encoders and the sole force sensors of ``robot`` to ``spec``
    (module docstring). Sensor names: :data:`GYRO`, :data:`ACCELEROMETER`, :data:`ORIENTATION`,
    :data:`VELOCITY`,
    ``enc_pos_<joint>``, ``enc_vel_<joint>``, :data:`FORCE_SENSORS`."""
    root = spec.body(robot.root_body)
    imu = spec.site(IMU_SITE)
    if imu is None:
        root.add_site(name=IMU_SITE, pos=[0.0, 0.0, 0.0], size=[0.005, 0.005, 0.005])
    elif imu.parent.name != robot.root_body:
        raise ParameterError(
            f"site {IMU_SITE!r} must be on the root body {robot.root_body!r}, "
            f"got {imu.parent.name!r}"
        )
    site = mujoco.mjtObj.mjOBJ_SITE
    spec.add_sensor(name=GYRO, type=mujoco.mjtSensor.mjSENS_GYRO, objtype=site, objname=IMU_SITE)
    spec.add_sensor(
        name=ORIENTATION, type=mujoco.mjtSensor.mjSENS_FRAMEQUAT, objtype=site, objname=IMU_SITE
    )
    spec.add_sensor(
        name=VELOCITY, type=mujoco.mjtSensor.mjSENS_FRAMELINVEL, objtype=site, objname=IMU_SITE
    )
    spec.add_sensor(
        name=ACCELEROMETER, type=mujoco.mjtSensor.mjSENS_ACCELEROMETER, objtype=site,
        objname=IMU_SITE,
    )  # fmt: skip
    for joint in _hinges(spec):
        for kind, prefix in (
            (mujoco.mjtSensor.mjSENS_JOINTPOS, "enc_pos_"),
            (mujoco.mjtSensor.mjSENS_JOINTVEL, "enc_vel_"),
        ):
            spec.add_sensor(
                name=prefix + joint, type=kind, objtype=mujoco.mjtObj.mjOBJ_JOINT, objname=joint
            )
    for foot, name in zip((robot.left_foot, robot.right_foot), FORCE_SENSORS, strict=True):
        geom = spec.geom(foot.geom)
        if geom.type != mujoco.mjtGeom.mjGEOM_BOX:
            raise ParameterError(f"foot geom {foot.geom!r} must be a box, got {geom.type}")
        body = spec.body(foot.ankle_body)
        body.add_site(
            name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=list(geom.pos), quat=list(geom.quat),
            size=[s + TOUCH_MARGIN for s in geom.size], group=5,
        )  # fmt: skip
        spec.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_TOUCH, objtype=site, objname=name)


def _hinges(spec: mujoco.MjSpec) -> list[str]:
    return [j.name for j in spec.joints if j.type == mujoco.mjtJoint.mjJNT_HINGE]


def hinge_joints(model: mujoco.MjModel) -> list[int]:
    """Ids of the model's hinge joints (the encoders' order)."""
    return [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of the white noise added to each reading, and the seed.

    Attributes:
        gyro: rad/s per axis; gyro_bias: rad/s, std of the constant bias drawn per axis.
        accelerometer: m/s^2 per axis.
        joint_position: rad (NAO's 12-bit magnetic encoders: a 1.5 mrad step, 0.44 mrad std).
        joint_velocity: rad/s, white noise added to the encoder difference (which carries the
            encoders' noise already: sqrt(2) joint_position / dt, anti-correlated).
        foot_force: N per foot.
        seed: the noise generator's seed.
    """

    gyro: float = 0.0
    gyro_bias: float = 0.0
    accelerometer: float = 0.0
    joint_position: float = 0.0
    joint_velocity: float = 0.0
    foot_force: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if f.name != "seed":
                require_non_negative(f"{f.name} noise std", getattr(self, f.name))


class SimulatedSensors:
    """Readings of the sensors of :func:`add_sensors` from MuJoCo data, with noise. Mutable
    (the noise generator).

    Args:
        model, data: the simulation's (read only).
        noise: the noise model.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, noise: SensorNoise) -> None:
        self._data = data
        self.noise = noise
        self._rng = np.random.default_rng(noise.seed)
        self._bias = self._rng.normal(0.0, noise.gyro_bias, 3) if noise.gyro_bias else np.zeros(3)

        def address(name: str) -> int:
            try:
                return int(model.sensor_adr[model.sensor(name).id])
            except KeyError as error:
                raise ParameterError(
                    f"the model has no sensor {name!r}: build the scene with sensors "
                    "(SceneSpec(sensors=True))"
                ) from error

        self._gyro = address(GYRO)
        self._accelerometer = address(ACCELEROMETER)
        self._orientation = address(ORIENTATION)
        self._velocity = address(VELOCITY)
        self._gravity = model.opt.gravity.copy()
        self._last: tuple[float, FloatArray, FloatArray] | None = None
        self._last_joints: tuple[float, FloatArray] | None = None
        names = [model.joint(j).name for j in hinge_joints(model)]
        self._positions = np.array([address("enc_pos_" + n) for n in names])
        self._velocities = np.array([address("enc_vel_" + n) for n in names])
        self._forces = [address(n) for n in FORCE_SENSORS]

    def _imu(self, time: float) -> tuple[FloatArray, FloatArray]:
        """Mean angular velocity (rad/s) and specific force (m/s^2) over the time since the
        last reading, IMU frame (the instantaneous ones at the first reading)."""
        d = self._data.sensordata
        quat = d[self._orientation : self._orientation + 4].copy()
        velocity = d[self._velocity : self._velocity + 3].copy()
        last, self._last = self._last, (time, quat, velocity)
        if last is None or time <= last[0]:
            return (d[self._gyro : self._gyro + 3].copy(),
                    d[self._accelerometer : self._accelerometer + 3].copy())  # fmt: skip
        dt = time - last[0]
        inverse, relative, omega = np.zeros(4), np.zeros(4), np.zeros(3)
        mujoco.mju_negQuat(inverse, last[1])
        mujoco.mju_mulQuat(relative, inverse, quat)  # the rotation over dt, IMU frame
        mujoco.mju_quat2Vel(omega, relative, dt)
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, quat)
        force = (velocity - last[2]) / dt - self._gravity  # world
        return omega, rotation.reshape(3, 3).T @ force

    def _joint_velocities(self, time: float, q: FloatArray) -> FloatArray:
        """Joint velocities (rad/s): the difference of the encoder readings ``q`` (noise
        included) since the last reading, as NAO computes them (the instantaneous
        ``jointvel`` at the first reading)."""
        last, self._last_joints = self._last_joints, (time, q.copy())
        if last is None or time <= last[0]:
            return self._data.sensordata[self._velocities].copy()
        return (q - last[1]) / (time - last[0])

    def read(self) -> SensorReadings:
        """The readings now (simulated time; the values of the last physics step), at most
        one per control period (the IMU's means are over the time since the last reading)."""
        d, rng, n = self._data.sensordata, self._rng, self.noise
        k = len(self._positions)
        time = float(self._data.time)
        omega, force = self._imu(time)
        q = d[self._positions] + rng.normal(0.0, n.joint_position, k)
        return SensorReadings(
            time=time,
            gyro=omega + self._bias + rng.normal(0.0, n.gyro, 3),
            accelerometer=force + rng.normal(0.0, n.accelerometer, 3),
            joint_positions=q,
            joint_velocities=self._joint_velocities(time, q) + rng.normal(0.0, n.joint_velocity, k),
            foot_forces=(
                float(d[self._forces[0]] + rng.normal(0.0, n.foot_force)),
                float(d[self._forces[1]] + rng.normal(0.0, n.foot_force)),
            ),
        )


class MujocoKinematics:
    """Forward kinematics of the robot of ``model`` in the frame of its IMU site (on the root
    body): the sole sites and the CoM for hinge angles in :func:`hinge_joints` order, on
    private data.

    Args:
        model: a model of the robot (root body with a free joint at its origin).
        robot: its constants (the sole sites).
    """

    def __init__(self, model: mujoco.MjModel, robot: FullBodyConstants) -> None:
        self._model = model
        self._data = mujoco.MjData(model)
        root = model.body(robot.root_body).id
        free = int(model.body_jntadr[root])
        if free < 0 or model.jnt_type[free] != mujoco.mjtJoint.mjJNT_FREE:
            raise ParameterError(f"root body {robot.root_body!r} must have a free joint")
        self._root = root
        self._imu = model.site(IMU_SITE).id
        self._free = int(model.jnt_qposadr[free])
        self._hinges = np.array([model.jnt_qposadr[j] for j in hinge_joints(model)])
        self._soles = (model.site(robot.left_foot.sole_site).id,
                       model.site(robot.right_foot.sole_site).id)  # fmt: skip

    @property
    def n_joints(self) -> int:
        return len(self._hinges)

    def frames(self, joint_positions: FloatArray) -> BodyFrames:
        m, d = self._model, self._data
        d.qpos[self._free : self._free + 7] = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
        d.qpos[self._hinges] = joint_positions
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        r = d.site_xmat[self._imu].reshape(3, 3)
        origin = d.site_xpos[self._imu]
        left, right = (
            Pose(r.T @ d.site_xmat[s].reshape(3, 3), r.T @ (d.site_xpos[s] - origin))
            for s in self._soles
        )
        return BodyFrames(left, right, r.T @ (d.subtree_com[self._root] - origin))


class SensorEstimation:
    """The sensors of a simulation and the odometry they feed (module docstring). Mutable.

    Args:
        model, data: the simulation's (built with sensors).
        robot: the robot's constants.
        noise: the sensor noise.
        parameters: the odometry's tuning.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        robot: FullBodyConstants,
        *,
        noise: SensorNoise,
        parameters: OdometryParameters | None = None,
    ) -> None:
        self.sensors = SimulatedSensors(model, data, noise)
        root = model.body(robot.root_body).id
        weight = float(model.body_subtreemass[root] * -model.opt.gravity[2])
        # the odometry frame is the world at the start (the initial pose is known)
        imu = model.site(IMU_SITE).id
        initial = Pose(data.site_xmat[imu].reshape(3, 3).copy(), data.site_xpos[imu].copy())
        self.odometry = KinematicOdometry(
            MujocoKinematics(model, robot), weight=weight, initial_base=initial,
            parameters=parameters,
        )  # fmt: skip
        self.estimate: BodyEstimate = self.odometry.update(self.sensors.read())

    def update(self) -> BodyEstimate:
        """Read the sensors and fold them in (once per control period)."""
        self.estimate = self.odometry.update(self.sensors.read())
        return self.estimate

    def soles(self) -> dict[Side, MeasuredSole]:
        """The estimated soles (world = odometry frame) with their force-sensed contact."""
        return dict(self.estimate.soles)
