"""The estimator from proprioception against analytic cases: a static IMU gives the gravity
direction, a constant yaw rate integrates exactly, and the stance-foot odometry of a scripted
walk (an analytic 'kinematics' whose joints are the sole offsets) reproduces the base, CoM,
CoM velocity and footsteps it was generated from."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coexistence.control.estimation import BodyFrames, Pose, SensorReadings
from coexistence.control.estimation_imu import ComplementaryFilter, exp_rotation, yaw_rotation
from coexistence.control.estimation_odometry import KinematicOdometry, OdometryParameters
from coexistence.errors import ParameterError, SensorInputError
from coexistence.gait.footsteps import Side
from coexistence.gait.lipm import GRAVITY

WEIGHT = 50.0  # N
HALF_WIDTH = 0.05  # m, sole centre from the base's sagittal plane
COM_OFFSET = np.array([0.01, 0.0, 0.03])  # m, CoM in the base frame (constant)


class SoleOffsets:
    """Analytic kinematics: joints (6,) = left sole (x, y, z), right sole (x, y, z) in the
    base frame (m), soles parallel to the base, CoM fixed in the base."""

    n_joints = 6

    def frames(self, joint_positions: np.ndarray) -> BodyFrames:
        q = np.asarray(joint_positions, dtype=float)
        return BodyFrames(Pose(np.eye(3), q[:3].copy()), Pose(np.eye(3), q[3:].copy()),
                          COM_OFFSET.copy())  # fmt: skip


def readings(t, rotation, omega_body, soles_world, base, base_velocity, acceleration, forces):
    """Exact readings of a base at ``base`` (3,) with ``rotation`` and the soles at
    ``soles_world`` (left, right) (world), moving with ``base_velocity`` and ``acceleration``
    (world), the soles fixed when loaded (their joint velocities from the base motion)."""
    q, qd = [], []
    for sole in soles_world:
        rel = sole - base
        q.append(rotation.T @ rel)
        # d/dt R^T (s - b) = -[w_b]x R^T (s - b) - R^T b'   (s fixed)
        qd.append(-np.cross(omega_body, rotation.T @ rel) - rotation.T @ base_velocity)
    return SensorReadings(
        time=t,
        gyro=np.asarray(omega_body, dtype=float),
        accelerometer=rotation.T @ (acceleration + np.array([0.0, 0.0, GRAVITY])),
        joint_positions=np.concatenate(q),
        joint_velocities=np.concatenate(qd),
        foot_forces=forces,
    )


def tilt(axis_angle: float, angle: float) -> np.ndarray:
    return exp_rotation(angle * np.array([math.cos(axis_angle), math.sin(axis_angle), 0.0]))


@settings(max_examples=15)
@given(st.floats(0.0, 2.0 * math.pi), st.floats(0.05, 1.0), st.floats(-math.pi, math.pi))
def test_a_static_imu_converges_to_the_gravity_direction(axis, angle, yaw):
    truth = yaw_rotation(yaw) @ tilt(axis, angle)
    accel = truth.T @ np.array([0.0, 0.0, GRAVITY])  # specific force at rest: up
    f = ComplementaryFilter(yaw_rotation(yaw), tilt_time_constant=0.2)
    for _ in range(300):  # 3 s = 15 time constants
        f.update(np.zeros(3), accel, 0.01)
    up = f.rotation[2, :]  # the world vertical in the IMU frame
    assert np.allclose(up, accel / GRAVITY, atol=1e-4)
    assert np.allclose(f.rotation.T @ f.rotation, np.eye(3), atol=1e-9)


def test_the_tilt_error_decays_with_the_time_constant():
    truth = tilt(0.3, 0.1)
    accel = truth.T @ np.array([0.0, 0.0, GRAVITY])
    f = ComplementaryFilter(np.eye(3), tilt_time_constant=1.0)
    for _ in range(100):  # 1 s
        f.update(np.zeros(3), accel, 0.01)
    error = math.acos(min(1.0, float(f.rotation[2, :] @ (accel / GRAVITY))))
    # small angle: e' = -e / tau, e(1 s) = 0.1 exp(-1)
    assert error == pytest.approx(0.1 * math.exp(-1.0), rel=0.02)


@settings(max_examples=10)
@given(st.floats(-1.0, 1.0))
def test_a_constant_yaw_rate_integrates_exactly(rate):
    f = ComplementaryFilter(np.eye(3))
    level = np.array([0.0, 0.0, GRAVITY])
    for _ in range(200):
        f.update(np.array([0.0, 0.0, rate]), level, 0.01)
    assert np.allclose(f.rotation, yaw_rotation(2.0 * rate), atol=1e-9)


def test_an_impact_does_not_tilt_the_estimate():
    f = ComplementaryFilter(np.eye(3))
    f.update(np.zeros(3), np.array([5.0, 0.0, 20.0]), 0.01)  # |a| = 2 g
    assert np.allclose(f.rotation, np.eye(3))


def scripted_walk(v: float, omega: float, step: float = 0.1, period: float = 0.4,
                  n_steps: int = 6, dt: float = 0.01):  # fmt: skip
    """A base at height 0.25 m moving at ``v`` (m/s, along its heading) and turning at
    ``omega`` (rad/s), alternating single supports (period s) with touch-downs ``step`` m
    ahead of the base, through a short double support at each exchange. Yields (readings,
    true base, true soles (left, right), forces)."""
    t, base, yaw = 0.0, np.array([0.0, 0.0, 0.25]), 0.0
    left = np.array([0.0, HALF_WIDTH, 0.0])
    right = np.array([0.0, -HALF_WIDTH, 0.0])
    stance = Side.LEFT
    switch = period
    double = 0.05
    for _ in range(round(n_steps * period / dt)):
        r = yaw_rotation(yaw)
        heading = r @ np.array([1.0, 0.0, 0.0])
        velocity = v * heading
        since = t % period
        if since < double and t > 0.0:  # both loaded, weight moving to the new stance
            share = since / double
            fl, fr = (share, 1 - share) if stance is Side.LEFT else (1 - share, share)
        else:
            fl, fr = (1.0, 0.0) if stance is Side.LEFT else (0.0, 1.0)
        forces = (WEIGHT * fl, WEIGHT * fr)
        soles = [left, right]  # the swing foot waits where it lifted off, then lands
        acceleration = v * omega * (r @ np.array([0.0, 1.0, 0.0]))  # the heading turns
        sample = readings(t, r, np.array([0.0, 0.0, omega]), soles, base, velocity,
                          acceleration, forces)  # fmt: skip
        yield sample, base.copy(), (left.copy(), right.copy())
        t += dt
        base = base + dt * velocity
        yaw += dt * omega
        if t >= switch - 1e-9:  # touch-down of the swing foot ahead; it becomes the stance
            switch += period
            side = 1.0 if stance is Side.RIGHT else -1.0
            r = yaw_rotation(yaw)
            landing = base + r @ np.array([step, side * HALF_WIDTH, -0.25])
            if stance is Side.LEFT:
                right = landing
            else:
                left = landing
            stance = Side.RIGHT if stance is Side.LEFT else Side.LEFT


@settings(max_examples=10)
@given(st.floats(0.0, 0.3), st.floats(-0.5, 0.5))
def test_odometry_of_a_scripted_walk_reproduces_the_truth(v, omega):
    walk = scripted_walk(v, omega)
    first, base0, _ = next(walk)
    # gyro only: the turn's centripetal acceleration would tilt the complementary filter
    gyro_only = OdometryParameters(tilt_time_constant=1e9)
    odometry = KinematicOdometry(
        SoleOffsets(), weight=WEIGHT, initial_base=Pose(np.eye(3), base0), parameters=gyro_only
    )
    odometry.update(first)
    worst = 0.0
    for sample, base, soles in walk:
        e = odometry.update(sample)
        r = yaw_rotation(e.yaw)
        worst = max(worst, float(np.linalg.norm(e.base.position - base)))
        assert e.yaw == pytest.approx(math.remainder(omega * sample.time, 2 * math.pi),
                                      abs=1e-9)  # fmt: skip
        assert np.allclose(e.com, base + r @ COM_OFFSET, atol=1e-6)
        forces = zip((Side.LEFT, Side.RIGHT), sample.foot_forces, strict=True)
        loaded = [s for s, f in forces if f > 0.2 * WEIGHT]
        for side in loaded:
            true = soles[0] if side is Side.LEFT else soles[1]
            assert np.allclose(e.soles[side].position, true[:2], atol=1e-6)
            assert e.soles[side].in_contact
        # the CoM moves with the base: v along the heading, plus the offset turning (the
        # accelerometer's prediction over a period is first order: 1 mm/s)
        expected = v * r[:, 0] + np.cross([0.0, 0.0, omega], r @ COM_OFFSET)
        assert np.allclose(e.com_velocity, expected, atol=1e-3)
    assert worst < 1e-6


def test_without_a_loaded_foot_the_base_moves_with_the_accelerometer():
    odometry = KinematicOdometry(SoleOffsets(), weight=WEIGHT,
                                 initial_base=Pose(np.eye(3), np.zeros(3)))  # fmt: skip
    feet = np.array([0.0, HALF_WIDTH, -0.25, 0.0, -HALF_WIDTH, -0.25])
    still = np.zeros(6)
    level = np.array([0.0, 0.0, GRAVITY])
    odometry.update(SensorReadings(0.0, np.zeros(3), level, feet, still, (25.0, 25.0)))
    # the base moves at 0.2 m/s over its fixed feet: the feet move back in the base frame
    moving = np.array([-0.2, 0.0, 0.0, -0.2, 0.0, 0.0])
    e = odometry.update(SensorReadings(0.01, np.zeros(3), level, feet - 0.002 * np.array(
        [1, 0, 0, 1, 0, 0]), moving, (25.0, 25.0)))  # fmt: skip
    assert np.allclose(e.com_velocity, [0.2, 0.0, 0.0])
    flying = odometry.update(SensorReadings(0.02, np.zeros(3), level, feet, still, (0.0, 0.0)))
    assert flying.stance == ()
    assert flying.base.position[0] == pytest.approx(0.002 + 0.2 * 0.01)
    assert not flying.soles[Side.LEFT].in_contact
    assert np.allclose(flying.com_velocity, [0.2, 0.0, 0.0])
    pushed = np.array([1.0, 0.0, GRAVITY])  # 1 m/s^2 forward, in the air
    e = odometry.update(SensorReadings(0.03, np.zeros(3), pushed, feet, still, (0.0, 0.0)))
    assert np.allclose(e.com_velocity, [0.21, 0.0, 0.0], atol=1e-4)  # the filter tilts a little


def test_the_velocity_filter_keeps_the_encoder_velocity_noise_out():
    """Standing still on both feet, white noise on the joint velocities: the kinematic base
    velocity carries it whole, the estimate about sqrt(dt / (2 tau)) of it (first order)."""
    rng = np.random.default_rng(3)
    tau, dt, sigma = 0.1, 0.01, 0.1
    parameters = OdometryParameters(velocity_time_constant=tau)
    odometry = KinematicOdometry(
        SoleOffsets(), weight=WEIGHT, initial_base=Pose(np.eye(3), np.zeros(3)),
        parameters=parameters,
    )  # fmt: skip
    feet = np.array([0.0, HALF_WIDTH, -0.25, 0.0, -HALF_WIDTH, -0.25])
    level = np.array([0.0, 0.0, GRAVITY])
    speeds = []
    for k in range(2000):
        noisy = np.tile(rng.normal(0.0, sigma, 3), 2)  # both feet read the same base motion
        e = odometry.update(SensorReadings(k * dt, np.zeros(3), level, feet, noisy, (25.0, 25.0)))
        speeds.append(e.com_velocity[0])
    rms = float(np.sqrt(np.mean(np.square(speeds[100:]))))
    assert rms == pytest.approx(sigma * math.sqrt(dt / (2.0 * tau)), rel=0.25)


def test_bad_readings_are_refused():
    level = np.array([0.0, 0.0, GRAVITY])
    with pytest.raises(SensorInputError, match="gyro"):
        SensorReadings(0.0, np.array([np.nan, 0.0, 0.0]), level, np.zeros(6), np.zeros(6),
                       (1.0, 1.0))  # fmt: skip
    with pytest.raises(SensorInputError, match="joint_velocities"):
        SensorReadings(0.0, np.zeros(3), level, np.zeros(6), np.zeros(5), (1.0, 1.0))
    odometry = KinematicOdometry(SoleOffsets(), weight=WEIGHT,
                                 initial_base=Pose(np.eye(3), np.zeros(3)))  # fmt: skip
    ok = SensorReadings(0.0, np.zeros(3), level, np.zeros(6), np.zeros(6), (25.0, 25.0))
    odometry.update(ok)
    with pytest.raises(SensorInputError, match="time order"):
        odometry.update(ok)
    with pytest.raises(SensorInputError, match="6 joint positions"):
        odometry.update(SensorReadings(1.0, np.zeros(3), level, np.zeros(4), np.zeros(4),
                                       (25.0, 25.0)))  # fmt: skip
    with pytest.raises(ParameterError, match="thresholds"):
        OdometryParameters(contact_threshold=0.3, load_threshold=0.2)


@pytest.mark.parametrize("floor", [0.0, None])
def test_the_floor_prior_keeps_the_height_from_drifting_at_every_touch_down(floor):
    """Each foot lands heel first (its sole reads 1 mm above where it settles, at the
    touch-down sample) on a flat floor at z = 0 under a base at 0.25 m: anchored where the
    estimate puts it, the height gains 1 mm per step; on the floor, none."""
    parameters = OdometryParameters(floor_height=floor)
    odometry = KinematicOdometry(
        SoleOffsets(), weight=WEIGHT, initial_base=Pose(np.eye(3), np.array([0.0, 0.0, 0.25])),
        parameters=parameters,
    )  # fmt: skip
    level = np.array([0.0, 0.0, GRAVITY])
    flat = np.array([0.0, HALF_WIDTH, -0.25, 0.0, -HALF_WIDTH, -0.25])
    t, steps = 0.0, 10
    for step in range(steps):
        landing = flat.copy()
        landing[2 if step % 2 else 5] += 0.001  # the new stance sole, at its touch-down
        forces = (0.0, WEIGHT) if step % 2 == 0 else (WEIGHT, 0.0)
        for q in (landing, flat, flat):
            odometry.update(SensorReadings(t, np.zeros(3), level, q, np.zeros(6), forces))
            t += 0.01
    assert odometry.estimate is not None
    height = odometry.estimate.base.position[2]
    expected = 0.25 if floor is not None else 0.25 + 0.001 * steps
    assert height == pytest.approx(expected, abs=1e-9)
