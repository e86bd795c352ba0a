"""The full body's MuJoCo sensors and the estimator they feed: the readings of a robot standing
(gravity on the accelerometer, the weight on the soles), the forward kinematics in the IMU frame
against the simulator's world kinematics, the ``[estimation]`` table's validation, and one
short walk whose controller reads the sensors instead of the ground truth."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coexistence.control import KinematicController
from coexistence.errors import ScenarioError
from coexistence.gait.footsteps import Side
from coexistence.plants.mujoco import FullBodySimulation, build_scene
from coexistence.plants.mujoco.fullbody_loop import settle
from coexistence.plants.mujoco.scene import SceneSpec
from coexistence.plants.mujoco.sensors import (
    IMU_SITE,
    MujocoKinematics,
    SensorEstimation,
    SensorNoise,
    hinge_joints,
)
from coexistence.robots import get_fullbody
from coexistence.sim.estimation_metrics import EstimationMetrics
from coexistence.sim.estimation_section import EstimationSection
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import SCENARIO_DIR, load_scenario


@pytest.fixture(scope="module")
def standing():
    body = get_fullbody("nao")
    scene = build_scene(body, SceneSpec(sensors=True))
    simulation = FullBodySimulation(scene)
    settle(simulation, KinematicController(body, scene.model), duration=0.5)
    return body, simulation


def test_without_the_option_the_scene_has_no_sensors():
    assert build_scene(get_fullbody("nao")).model.nsensor == 0


def test_standing_readings_give_gravity_and_the_weight(standing):
    body, sim = standing
    estimation = SensorEstimation(sim.model, sim.data, body, noise=SensorNoise())
    r = estimation.sensors.read()
    imu = sim.data.site_xmat[sim.model.site(IMU_SITE).id].reshape(3, 3)
    up = imu.T @ np.array([0.0, 0.0, -sim.model.opt.gravity[2]])
    assert np.allclose(r.accelerometer, up, atol=0.2)  # m/s^2, the settled robot still sways
    assert np.linalg.norm(r.gyro) < 0.05
    assert sum(r.foot_forces) == pytest.approx(sim.weight, rel=0.02)
    # the encoders read the hinge angles
    q = sim.data.qpos[[sim.model.jnt_qposadr[j] for j in hinge_joints(sim.model)]]
    assert np.allclose(r.joint_positions, q, atol=1e-3)  # one physics step old
    e = estimation.estimate
    state = sim.state()
    assert np.allclose(e.com, state.com, atol=1e-6)  # initialised on the true IMU pose
    for side, site in (
        (Side.LEFT, body.left_foot.sole_site),
        (Side.RIGHT, body.right_foot.sole_site),
    ):
        assert np.allclose(e.soles[side].position, sim.data.site(site).xpos[:2], atol=1e-6)
        assert e.soles[side].in_contact


@settings(max_examples=10)
@given(st.integers(0, 2**32 - 1))
def test_the_kinematics_in_the_imu_frame_matches_the_world_kinematics(seed):
    body = get_fullbody("nao")
    model = build_scene(body, SceneSpec(sensors=True)).model
    data = mujoco.MjData(model)
    rng = np.random.default_rng(seed)
    hinges = hinge_joints(model)
    q = np.array([rng.uniform(*model.jnt_range[j]) for j in hinges])
    data.qpos[:3] = rng.uniform(-1.0, 1.0, 3)
    quat = rng.normal(size=4)
    data.qpos[3:7] = quat / np.linalg.norm(quat)
    data.qpos[[model.jnt_qposadr[j] for j in hinges]] = q
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    frames = MujocoKinematics(model, body).frames(q)
    imu = model.site(IMU_SITE).id
    r, p = data.site_xmat[imu].reshape(3, 3), data.site_xpos[imu]
    for pose, site in ((frames.left_sole, body.left_foot.sole_site),
                       (frames.right_sole, body.right_foot.sole_site)):  # fmt: skip
        assert np.allclose(r @ pose.position + p, data.site(site).xpos, atol=1e-9)
        assert np.allclose(r @ pose.rotation, data.site(site).xmat.reshape(3, 3), atol=1e-9)
    root = model.body(body.root_body).id
    assert np.allclose(r @ frames.com + p, data.subtree_com[root], atol=1e-9)


def test_an_unknown_source_names_the_file_and_the_key(tmp_path):
    text = (SCENARIO_DIR / "fullbody_walk_nao.toml").read_text()
    path = tmp_path / "oracle.toml"
    path.write_text(text + '\n[estimation]\nsource = "oracle"\n')
    with pytest.raises(ScenarioError, match=r"oracle\.toml.*estimation\.source.*sensors"):
        load_scenario(path)
    path.write_text(text + '\n[estimation]\nsource = "sensors"\ngyro_std = -1.0\n')
    with pytest.raises(ScenarioError, match="gyro"):
        load_scenario(path)


def test_estimation_needs_the_full_body(tmp_path):
    path = tmp_path / "lipm.toml"
    path.write_text((SCENARIO_DIR / "fullbody_walk_nao.toml").read_text()
                    .replace('model = "fullbody"', 'model = "lipm"')
                    + '\n[estimation]\nsource = "sensors"\n')  # fmt: skip
    with pytest.raises(ScenarioError, match="estimation"):
        load_scenario(path)


def test_a_short_walk_on_the_sensors():
    scenario = load_scenario(SCENARIO_DIR / "fullbody_walk_nao.toml")
    scenario = dataclasses.replace(
        scenario,
        scenario=dataclasses.replace(scenario.scenario, duration=1.5),
        estimation=EstimationSection(source="sensors"),
        expect=(),
    )
    result = run_scenario(scenario)
    errors = next(s for s in result.sections if isinstance(s, EstimationMetrics))
    body = result.sections[0]
    assert not body.fell  # type: ignore[attr-defined]
    assert errors.estimation_source == "sensors"
    # the controller read an estimate, not the truth, and a good one
    assert 1e-5 < errors.estimation_com_rms_m < 0.01
    assert errors.estimation_com_velocity_rms_m_s < 0.05
    assert errors.estimation_yaw_rms_rad < 0.01
    metrics = result.metrics_json()
    assert metrics["estimation_source"] == "sensors"
