"""The robots' actuator tables: the published numbers they come from, and the committed MJCF
models carrying them."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from coexistence.errors import ParameterError
from coexistence.robots import get_fullbody
from coexistence.robots.constants import JointActuator
from coexistence.robots.jvrc1 import JVRC1_ACTUATORS
from coexistence.robots.nao import NAO_ACTUATORS

TABLES = {"nao": NAO_ACTUATORS, "jvrc1": JVRC1_ACTUATORS}


def _rad_s(rpm: float, ratio: float) -> float:
    return rpm * 2.0 * math.pi / 60.0 / ratio


def test_nao_legs_are_the_aldebaran_motor_through_its_gears():
    # RE-max 24: stall 59.5 mN m, nominal 12.3 mN m, no-load 8000 rpm; ratios A 201.3, B 130.85
    knee, roll = NAO_ACTUATORS["LKneePitch"], NAO_ACTUATORS["RHipRoll"]
    assert knee.peak_torque == pytest.approx(7.79, abs=0.01)
    assert knee.rated_torque == pytest.approx(1.61, abs=0.01)
    assert roll.peak_torque == pytest.approx(11.98, abs=0.01)
    assert knee.no_load_speed == pytest.approx(_rad_s(8000, 130.85), rel=1e-3)
    assert roll.no_load_speed == pytest.approx(_rad_s(8000, 201.3), rel=1e-3)
    # RE-max 17 (15.1 mN m, 11 900 rpm) through 173.22 in the shoulder roll
    shoulder = NAO_ACTUATORS["LShoulderRoll"]
    assert shoulder.peak_torque == pytest.approx(0.0151 * 173.22, rel=1e-9)
    assert shoulder.no_load_speed == pytest.approx(_rad_s(11900, 173.22), rel=1e-3)


def test_jvrc1_has_the_reference_description_gains():
    knee, ankle = JVRC1_ACTUATORS["R_KNEE"], JVRC1_ACTUATORS["L_ANKLE_P"]
    assert (knee.kp, knee.kv, knee.armature) == (6000.0, 50.0, 0.1305)
    assert (ankle.kp, ankle.kv, ankle.armature) == (3000.0, 20.0, 0.1337)
    assert {a.peak_torque for a in JVRC1_ACTUATORS.values()} == {100.0}


@pytest.mark.parametrize("robot", sorted(TABLES))
def test_the_committed_model_carries_the_table(robot):
    table = TABLES[robot]
    model = mujoco.MjModel.from_xml_path(str(get_fullbody(robot).model_path))
    hinges = {model.joint(i).name for i in range(model.njnt) if model.jnt_type[i] == 3}
    assert hinges == set(table)
    rated = model.numeric("actuator_rated_torque").data
    speed = model.numeric("actuator_no_load_speed").data
    for i in range(model.nu):
        name = model.actuator(i).name
        a = table[name]
        joint = model.actuator_trnid[i, 0]
        np.testing.assert_allclose(model.actuator_forcerange[i], [-a.peak_torque, a.peak_torque],
                                   rtol=1e-5)  # fmt: skip
        assert model.actuator_gainprm[i, 0] == pytest.approx(a.kp)
        assert -model.actuator_biasprm[i, 2] == pytest.approx(a.kv)
        assert model.dof_armature[model.jnt_dofadr[joint]] == pytest.approx(a.armature)
        assert model.dof_damping[model.jnt_dofadr[joint]] == pytest.approx(a.damping)
        assert rated[i] == pytest.approx(a.rated_torque, rel=1e-5)
        assert speed[i] == pytest.approx(a.no_load_speed, rel=1e-5)


def test_joint_actuator_refuses_impossible_values():
    good = dict(peak_torque=2.0, rated_torque=1.0, no_load_speed=5.0, kp=100.0, kv=1.0,
                armature=0.0, damping=0.0, source="test")  # fmt: skip
    JointActuator(**good)
    with pytest.raises(ParameterError, match="rated_torque"):
        JointActuator(**{**good, "rated_torque": 3.0})
    with pytest.raises(ParameterError, match="no_load_speed"):
        JointActuator(**{**good, "no_load_speed": 0.0})
    with pytest.raises(ParameterError, match="armature"):
        JointActuator(**{**good, "armature": -1.0})
