"""The simulation's run-time actuator stiffness (stop action A2, safe-fall compliance)."""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.errors import ParameterError
from coexistence.plants.mujoco.scene import build_scene
from coexistence.plants.mujoco.simulation import FullBodySimulation
from coexistence.robots import get_fullbody


@pytest.fixture(scope="module")
def simulation() -> FullBodySimulation:
    return FullBodySimulation(build_scene(get_fullbody("nao")))


def test_scaling_one_chain_leaves_the_scene_model_and_other_actuators(simulation):
    nominal = simulation.scene.model.actuator_gainprm[:, 0].copy()
    arm = simulation.actuators_of(get_fullbody("nao").arm_joints_left)
    simulation.set_stiffness(arm, 0.1)
    scale = simulation.stiffness()
    np.testing.assert_allclose(scale[arm], 0.1)
    others = np.setdiff1d(np.arange(simulation.model.nu), arm)
    np.testing.assert_allclose(scale[others], 1.0)
    # both gains scale: the servo time constant kv / kp is the nominal one
    m = simulation.model
    ratio = -m.actuator_biasprm[:, 2] / m.actuator_gainprm[:, 0]
    ref = simulation.scene.model
    np.testing.assert_allclose(ratio, -ref.actuator_biasprm[:, 2] / ref.actuator_gainprm[:, 0])
    np.testing.assert_allclose(m.actuator_biasprm[:, 1], -m.actuator_gainprm[:, 0])
    np.testing.assert_array_equal(simulation.scene.model.actuator_gainprm[:, 0], nominal)
    simulation.reset()
    np.testing.assert_allclose(simulation.stiffness(), 1.0)


def test_a_compliant_arm_sags_under_gravity_and_the_stiff_one_does_not(simulation):
    simulation.reset()
    joints = get_fullbody("nao").arm_joints_left
    arm = simulation.actuators_of(joints)
    targets = simulation.data.ctrl.copy()
    simulation.set_stiffness(arm, 0.02)
    qadr = simulation.model.jnt_qposadr[[simulation.model.joint(j).id for j in joints]]
    before = simulation.data.qpos[qadr].copy()
    for _ in range(30):
        simulation.step(targets)
    sagged = np.abs(simulation.data.qpos[qadr] - before).max()
    simulation.reset()
    for _ in range(30):
        simulation.step(targets)
    stiff = np.abs(simulation.data.qpos[qadr] - before).max()
    assert sagged > 5.0 * stiff
    assert sagged > 0.05  # rad


def test_bad_stiffness_inputs_are_refused(simulation):
    with pytest.raises(ParameterError, match="stiffness scale"):
        simulation.set_stiffness(None, 0.0)
    with pytest.raises(ParameterError, match="actuator ids"):
        simulation.set_stiffness([999], 0.5)
    with pytest.raises(ParameterError, match="no actuator"):
        simulation.actuators_of(["root"])
