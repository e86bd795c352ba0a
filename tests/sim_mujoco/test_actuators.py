"""The motors' torque-speed envelope, the actuator load and the interpolated set points."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from coexistence.plants.mujoco.actuators import ActuatorLimits, ActuatorLoad, MotorEnvelope
from coexistence.plants.mujoco.scene import build_scene
from coexistence.plants.mujoco.simulation import FullBodySimulation
from coexistence.robots import get_fullbody

PEAK = 2.0  # N m
SPEED = 3.0  # rad/s
RATED = 0.5  # N m
MASS, LENGTH = 0.5, 0.2  # kg, m: a point mass on a massless rod

PENDULUM = f"""
<mujoco>
  <option timestep="0.001" integrator="implicitfast" gravity="0 0 -9.81"/>
  <custom>
    <numeric name="actuator_no_load_speed" size="1" data="{SPEED}"/>
    <numeric name="actuator_rated_torque" size="1" data="{RATED}"/>
  </custom>
  <worldbody>
    <body>
      <joint name="hinge" axis="0 1 0"/>
      <inertial pos="{LENGTH} 0 0" mass="{MASS}" diaginertia="1e-6 1e-6 1e-6"/>
    </body>
  </worldbody>
  <actuator>
    <position name="hinge" joint="hinge" kp="200" kv="1" forcerange="-{PEAK} {PEAK}"/>
  </actuator>
</mujoco>
"""


@pytest.fixture()
def pendulum():
    model = mujoco.MjModel.from_xml_string(PENDULUM)
    limits = ActuatorLimits.of(model)
    assert limits is not None
    return model, mujoco.MjData(model), limits


def test_limits_are_read_from_the_model(pendulum):
    _, _, limits = pendulum
    assert limits.names == ("hinge",)
    np.testing.assert_allclose([limits.peak[0], limits.rated[0]], [PEAK, RATED])
    np.testing.assert_allclose(limits.no_load_speed, [SPEED])


def test_a_model_without_speeds_has_no_limits():
    model = mujoco.MjModel.from_xml_string(PENDULUM.replace("actuator_no_load_speed", "other"))
    assert ActuatorLimits.of(model) is None


def test_envelope_is_the_dc_motor_line(pendulum):
    model, data, limits = pendulum
    envelope = MotorEnvelope(model, limits)
    for w, (low, high) in (
        (0.0, (-PEAK, PEAK)),
        (SPEED / 2, (-PEAK, PEAK / 2)),  # -peak (1 + 1/2) clipped to -peak
        (-SPEED / 2, (-PEAK / 2, PEAK)),
        (SPEED, (-PEAK, 0.0)),
        (2 * SPEED, (-PEAK, -PEAK)),  # beyond w0 the motor can only brake
    ):
        data.qvel[0] = w
        envelope.apply(data)
        np.testing.assert_allclose(model.actuator_forcerange[0], [low, high], atol=1e-12)


def test_the_envelope_caps_the_speed_at_the_no_load_speed(pendulum):
    model, data, limits = pendulum
    model.opt.gravity[:] = 0.0
    envelope = MotorEnvelope(model, limits)
    data.ctrl[0] = 10.0  # a set point far away: the servo asks for its peak torque
    top = 0.0
    for _ in range(3000):
        envelope.apply(data)
        mujoco.mj_step(model, data)
        top = max(top, abs(float(data.qvel[0])))
    # without the envelope: 2 N m on 0.02 kg m^2 reaches 3 rad/s after 30 ms and keeps going
    assert SPEED * 0.9 < top <= SPEED * 1.01


def test_the_load_of_a_held_horizontal_pendulum_is_its_gravity_torque(pendulum):
    model, data, limits = pendulum
    load = ActuatorLoad(limits)
    # set point above the horizontal by the static sag tau / kp, so it settles horizontal
    torque = MASS * 9.81 * LENGTH  # 0.98 N m, below the 2 N m peak
    data.ctrl[0] = -torque / 200.0
    for _ in range(2000):
        mujoco.mj_step(model, data)
    for _ in range(500):
        mujoco.mj_step(model, data)
        load.add(model, data)
    s = load.summary()["hinge"]
    assert s["peak_torque_nm"] == pytest.approx(torque, rel=0.01)
    assert s["rms_torque_nm"] == pytest.approx(torque, rel=0.01)
    assert s["rms_ratio"] == pytest.approx(torque / RATED, rel=0.01)
    assert s["saturated_share"] == 0.0
    assert load.steps == 500
    load.reset()
    assert load.steps == 0 and load.summary()["hinge"]["peak_torque_nm"] == 0.0


@pytest.fixture(scope="module")
def nao_scene():
    return build_scene(get_fullbody("nao"))


def test_nao_model_carries_the_motor_data(nao_scene):
    sim = FullBodySimulation(nao_scene)
    assert sim.limits is not None
    knee = sim.limits.names.index("LKneePitch")
    # Aldebaran: motor type 1 stall 59.5 mN m through the 130.85 gear; 8000 rpm no-load
    assert sim.limits.peak[knee] == pytest.approx(59.5e-3 * 130.85, rel=1e-4)
    assert sim.limits.no_load_speed[knee] == pytest.approx(8000 * 2 * math.pi / 60 / 130.85,
                                                           rel=1e-3)  # fmt: skip


def test_interpolated_set_points_do_not_kick_the_servos(nao_scene):
    peaks = []
    for interpolate in (True, False):
        sim = FullBodySimulation(nao_scene, interpolate=interpolate, actuator_limits=False)
        targets = sim.data.ctrl.copy()
        knee = sim.actuators_of(["LKneePitch"])[0]
        targets[knee] += 0.02  # rad: a knee speed of 2 rad/s over one 10 ms period
        assert sim.load is not None
        sim.load.reset()
        sim.step(targets)
        np.testing.assert_allclose(sim.data.ctrl, targets)
        peaks.append(sim.load.summary()["LKneePitch"]["peak_torque_nm"])
    # held: kp x 0.02 rad = 12 N m at the first step; ramped: a tenth of it per step
    assert peaks[1] > 10.0
    assert peaks[0] < 0.5 * peaks[1]


def test_limits_off_switches_the_force_range_off(nao_scene):
    sim = FullBodySimulation(nao_scene, actuator_limits=False)
    assert not np.any(sim.model.actuator_forcelimited)
    assert np.all(nao_scene.model.actuator_forcelimited)


def test_envelope_and_load_match_their_formulas_at_random_speeds(nao_scene):
    """The in-place envelope and load against the formulas written out with np.clip."""
    sim = FullBodySimulation(nao_scene)
    lim = sim.limits
    assert lim is not None
    envelope = MotorEnvelope(sim.model, lim)
    load = ActuatorLoad(lim)
    rng = np.random.default_rng(3)
    peak, square, speed, saturated = (np.zeros(sim.model.nu) for _ in range(4))
    for _ in range(20):
        sim.data.qvel[:] = rng.uniform(-1.5, 1.5, sim.model.nv) * lim.no_load_speed.max()
        envelope.apply(sim.data)
        w = sim.data.qvel[lim.dof] * (1.0 / lim.no_load_speed)  # w / w0
        np.testing.assert_array_equal(
            sim.model.actuator_forcerange[:, 1], np.clip(lim.peak * (1 - w), -lim.peak, lim.peak)
        )
        np.testing.assert_array_equal(
            sim.model.actuator_forcerange[:, 0], np.clip(-lim.peak * (1 + w), -lim.peak, lim.peak)
        )
        tau = rng.uniform(-1.2, 1.2, sim.model.nu) * lim.peak
        tau[::5] = sim.model.actuator_forcerange[::5, 1]  # some at the envelope
        sim.data.actuator_force[:] = tau
        load.add(sim.model, sim.data)
        peak = np.maximum(peak, np.abs(tau))
        square += tau * tau
        speed = np.maximum(speed, np.abs(sim.data.qvel[lim.dof]))
        fr = sim.model.actuator_forcerange
        saturated += (tau >= fr[:, 1] - 1e-9) | (tau <= fr[:, 0] + 1e-9)
    s = load.summary()
    for i, name in enumerate(lim.names):
        assert s[name]["peak_torque_nm"] == peak[i]
        assert s[name]["rms_torque_nm"] == np.sqrt(square[i] / 20)
        assert s[name]["peak_speed_rad_s"] == speed[i]
        assert s[name]["saturated_share"] == saturated[i] / 20
    assert max(v["saturated_share"] for v in s.values()) >= 0.2


def test_the_simulation_folds_every_physics_step_of_a_period(nao_scene):
    """FullBodySimulation.step (envelope before, load after each physics step) against the
    same physics stepped here, the envelope and the load written out with numpy."""
    sim = FullBodySimulation(nao_scene, interpolate=False)
    twin = FullBodySimulation(nao_scene, interpolate=False)
    lim = sim.limits
    assert lim is not None and sim.load is not None
    m, d = twin.model, twin.data
    targets = sim.data.ctrl.copy()
    targets[sim.actuators_of(["LKneePitch", "RHipPitch"])] += (0.3, -0.2)  # saturates
    peak, square, speed, saturated = (np.zeros(m.nu) for _ in range(4))
    sim.load.reset()
    steps = 0
    for _ in range(3):
        sim.step(targets)
        for _ in range(nao_scene.control_substeps):
            d.ctrl[:] = targets
            w = d.qvel[lim.dof] * (1.0 / lim.no_load_speed)  # w / w0
            m.actuator_forcerange[:, 0] = np.clip(-lim.peak * (1 + w), -lim.peak, lim.peak)
            m.actuator_forcerange[:, 1] = np.clip(lim.peak * (1 - w), -lim.peak, lim.peak)
            mujoco.mj_step(m, d)
            tau = d.actuator_force
            peak = np.maximum(peak, np.abs(tau))
            square += tau * tau
            speed = np.maximum(speed, np.abs(d.qvel[lim.dof]))
            fr = m.actuator_forcerange
            saturated += (tau >= fr[:, 1] - 1e-9) | (tau <= fr[:, 0] + 1e-9)
            steps += 1
    np.testing.assert_array_equal(sim.data.qpos, d.qpos)
    assert sim.load.steps == steps == 3 * nao_scene.control_substeps
    s = sim.load.summary()
    for i, name in enumerate(lim.names):
        assert s[name]["peak_torque_nm"] == peak[i]
        assert s[name]["rms_torque_nm"] == np.sqrt(square[i] / steps)
        assert s[name]["peak_speed_rad_s"] == speed[i]
        assert s[name]["saturated_share"] == saturated[i] / steps
    assert max(v["saturated_share"] for v in s.values()) > 0.0
