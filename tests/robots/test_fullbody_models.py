"""The committed MJCF models and their full-body constants."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from coexistence.errors import ParameterError, UnknownChoiceError
from coexistence.robots import fullbody_names, get_fullbody, get_robot

MASS_RANGE = {"nao": (5.0, 5.6), "jvrc1": (60.0, 64.0)}


@pytest.fixture(params=fullbody_names())
def robot(request):
    return get_fullbody(request.param)


def _stand(model):
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    mujoco.mj_forward(model, data)
    return data


def test_model_loads_with_expected_mass(robot):
    model = mujoco.MjModel.from_xml_path(str(robot.model_path))
    lo, hi = MASS_RANGE[robot.name]
    assert lo <= model.body_subtreemass[model.body(robot.root_body).id] <= hi


def test_every_named_frame_exists(robot):
    model = mujoco.MjModel.from_xml_path(str(robot.model_path))
    for joint in robot.joints:
        model.joint(joint)
    for site in (robot.left_foot.sole_site, robot.right_foot.sole_site, robot.gaze_site,
                 robot.left_hand_site, robot.right_hand_site):  # fmt: skip
        model.site(site)
    for foot in (robot.left_foot, robot.right_foot):
        model.geom(foot.geom)
        site = model.site(foot.sole_site)
        assert model.body(int(site.bodyid[0])).name == foot.ankle_body
        np.testing.assert_allclose(site.pos, foot.sole_offset, atol=1e-9)
    model.camera(robot.head_camera)
    assert model.njnt - 1 == len(robot.joints)  # every hinge is listed, plus the free joint


def test_foot_boxes_match_the_gait_foot_rectangle(robot):
    model = mujoco.MjModel.from_xml_path(str(robot.model_path))
    foot = get_robot(robot.name).foot
    for frames in (robot.left_foot, robot.right_foot):
        geom = model.geom(frames.geom)
        np.testing.assert_allclose(geom.size[:2], [foot.length / 2, foot.width / 2])
        # the box is centred under the sole site, its bottom face on the sole
        site = model.site(frames.sole_site)
        np.testing.assert_allclose(geom.pos[:2], site.pos[:2], atol=1e-9)
        assert geom.pos[2] - geom.size[2] == pytest.approx(site.pos[2], abs=1e-9)


def test_standing_keyframe_matches_the_constants(robot):
    model = mujoco.MjModel.from_xml_path(str(robot.model_path))
    data = _stand(model)
    com = data.subtree_com[model.body(robot.root_body).id]
    assert com[2] == pytest.approx(robot.standing_com_height, abs=2e-3)
    left, right = data.site(robot.left_foot.sole_site), data.site(robot.right_foot.sole_site)
    assert left.xpos[2] == pytest.approx(0.0, abs=1e-4)
    assert right.xpos[2] == pytest.approx(0.0, abs=1e-4)
    assert left.xpos[1] - right.xpos[1] == pytest.approx(robot.foot_separation, abs=1e-4)
    np.testing.assert_allclose(com[:2], (left.xpos[:2] + right.xpos[:2]) / 2, atol=1e-3)
    for site in (left, right):  # soles flat
        assert site.xmat[8] == pytest.approx(1.0, abs=1e-6)
    assert data.xpos[model.body(robot.root_body).id][2] > robot.fall.min_root_height


def test_nao_hip_yaw_pitch_is_one_motor():
    robot = get_fullbody("nao")
    model = mujoco.MjModel.from_xml_path(str(robot.model_path))
    ((follower, leader),) = robot.coupled_joints
    assert model.neq == 1
    assert model.eq_type[0] == mujoco.mjtEq.mjEQ_JOINT
    assert {model.joint(int(model.eq_obj1id[0])).name,
            model.joint(int(model.eq_obj2id[0])).name} == {follower, leader}  # fmt: skip
    actuated = {model.joint(int(j)).name for j in model.actuator_trnid[:, 0]}
    assert leader in actuated and follower not in actuated
    assert model.nu == len(robot.joints) - 1


def test_no_hand_joints_remain():
    for name in fullbody_names():
        model = mujoco.MjModel.from_xml_path(str(get_fullbody(name).model_path))
        joint_names = [model.joint(i).name for i in range(model.njnt)]
        assert not [j for j in joint_names if "Finger" in j or "THUMB" in j or j.endswith("Hand")]


def test_unknown_robot_lists_choices():
    with pytest.raises(UnknownChoiceError, match="nao"):
        get_fullbody("asimo")


def test_the_gaze_yaw_limit_is_validated() -> None:
    nao = get_fullbody("nao")
    for bad in (0.0, -1.0, 4.0):
        with pytest.raises(ParameterError, match="gaze_yaw_max"):
            dataclasses.replace(nao, gaze_yaw_max=bad)
    assert dataclasses.replace(nao, gaze_yaw_max=1.0).gaze_yaw_max == 1.0
