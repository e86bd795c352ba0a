"""Kinematic controller alone (no physics): each task converges, limits and coupling hold."""

from __future__ import annotations

from dataclasses import replace

import mink
import mujoco
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.control import ArmPosture, KinematicController, WholeBodyReference
from coexistence.errors import ParameterError
from coexistence.gait.swing import FootPose
from coexistence.robots import fullbody_names, get_fullbody

DT = 0.01

_CONTROLLERS: dict[str, KinematicController] = {}


def controller(name: str) -> KinematicController:
    if name not in _CONTROLLERS:
        _CONTROLLERS[name] = KinematicController(get_fullbody(name))
    return _CONTROLLERS[name]


def run(ctl: KinematicController, reference: WholeBodyReference, steps: int = 100):
    q = ctl.rest_q.copy()
    for _ in range(steps):
        q = ctl.step(q, reference, DT).q
    data = mujoco.MjData(ctl.model)
    data.qpos[:] = q
    mujoco.mj_forward(ctl.model, data)
    return q, data


@pytest.mark.parametrize("name", fullbody_names())
def test_standing_reference_is_a_fixed_point(name):
    ctl = controller(name)
    q, _ = run(ctl, ctl.standing_reference(), steps=10)
    np.testing.assert_allclose(q[7:], ctl.rest_q[7:], atol=1e-4)


@pytest.mark.parametrize("name", fullbody_names())
def test_com_shift_foot_lift_and_gaze_converge(name):
    ctl = controller(name)
    robot = ctl.robot
    ref = ctl.standing_reference()
    left = ref.left_foot.position
    # CoM over the left sole, right foot lifted by 5% of the CoM height and turned 0.1 rad
    lift = 0.05 * robot.standing_com_height
    target = replace(
        ref,
        com=np.array([left[0], left[1], ref.com[2] - 0.02 * robot.standing_com_height]),
        right_foot=FootPose(ref.right_foot.position + np.array([0.0, 0.0, lift]), 0.1),
        head_target=ref.com + np.array([2.0, 1.0, 0.5]),
    )
    _, data = run(ctl, target, steps=150)
    root = ctl.model.body(robot.root_body).id
    np.testing.assert_allclose(data.subtree_com[root], target.com, atol=1e-4)
    right = data.site(robot.right_foot.sole_site)
    np.testing.assert_allclose(right.xpos, target.right_foot.position, atol=1e-4)
    assert np.arctan2(right.xmat[3], right.xmat[0]) == pytest.approx(0.1, abs=1e-3)
    assert right.xmat[8] == pytest.approx(1.0, abs=1e-6)  # still flat
    gaze = data.site(robot.gaze_site)
    direction = target.head_target - gaze.xpos
    direction /= np.linalg.norm(direction)
    assert np.degrees(np.arccos(gaze.xmat.reshape(3, 3)[:, 0] @ direction)) < 0.5


def test_nao_hip_yaw_pitch_coupling_is_exact():
    ctl = controller("nao")
    ref = ctl.standing_reference()
    target = replace(ref, left_foot=FootPose(ref.left_foot.position, 0.3))
    q, data = run(ctl, target, steps=100)
    left, right = (ctl.model.jnt_qposadr[ctl.model.joint(n).id] for n in
                   ("LHipYawPitch", "RHipYawPitch"))  # fmt: skip
    assert abs(q[left]) > 0.05  # the yaw really uses the coupled joint
    assert q[left] == pytest.approx(q[right], abs=1e-9)
    yaw = np.arctan2(data.site("left_sole").xmat[3], data.site("left_sole").xmat[0])
    assert yaw == pytest.approx(0.3, abs=0.01)


@pytest.mark.parametrize("name", fullbody_names())
def test_joint_limits_hold_for_an_unreachable_com(name):
    ctl = controller(name)
    ref = ctl.standing_reference()
    q, _ = run(ctl, replace(ref, com=ref.com + np.array([0.0, 0.0, -0.6 * ref.com[2]])), steps=100)
    m = ctl.model
    for j in range(1, m.njnt):
        lo, hi = m.jnt_range[j]
        assert lo - 1e-6 <= q[m.jnt_qposadr[j]] <= hi + 1e-6, m.joint(j).name


def test_arm_posture_is_tracked():
    ctl = controller("jvrc1")
    robot = ctl.robot
    left = np.array([-0.5, 0.4, 0.0, -1.0, 0.0, 0.0, 0.0])
    right = np.array([-0.5, -0.4, 0.0, -1.0, 0.0, 0.0, 0.0])
    q, _ = run(ctl, replace(ctl.standing_reference(), arm_posture=ArmPosture(left, right)))
    qadr = [ctl.model.jnt_qposadr[ctl.model.joint(n).id] for n in robot.arm_joints]
    np.testing.assert_allclose(q[qadr], np.r_[left, right], atol=1e-3)


def test_wrong_arm_posture_shape_is_refused():
    ctl = controller("nao")
    ref = replace(ctl.standing_reference(), arm_posture=ArmPosture(np.zeros(2), np.zeros(5)))
    with pytest.raises(ParameterError, match="arm posture"):
        ctl.step(ctl.rest_q, ref, DT)


def test_reference_validation():
    foot = FootPose(np.zeros(3), 0.0)
    with pytest.raises(ParameterError, match="com"):
        WholeBodyReference(np.zeros(2), np.zeros(3), foot, foot)
    with pytest.raises(ParameterError, match="finite"):
        WholeBodyReference(np.array([0, 0, np.nan]), np.zeros(3), foot, foot)
    with pytest.raises(ParameterError, match="head_target"):
        WholeBodyReference(np.zeros(3), np.zeros(3), foot, foot, head_target=np.zeros(2))


@given(
    dx=st.floats(-0.02, 0.02), dy=st.floats(-0.03, 0.03), dz=st.floats(-0.03, 0.0),
    yaw=st.floats(-0.2, 0.2),
)  # fmt: skip
def test_nao_one_step_stays_within_limits_and_coupled(dx, dy, dz, yaw):
    ctl = controller("nao")
    ref = ctl.standing_reference()
    foot = FootPose(ref.left_foot.position, yaw)
    target = replace(ref, com=ref.com + np.array([dx, dy, dz]), left_foot=foot)
    cmd = ctl.step(ctl.rest_q, target, DT)
    m = ctl.model
    for j in range(1, m.njnt):
        lo, hi = m.jnt_range[j]
        assert lo - 1e-6 <= cmd.q[m.jnt_qposadr[j]] <= hi + 1e-6
    left, right = (m.jnt_qposadr[m.joint(n).id] for n in ("LHipYawPitch", "RHipYawPitch"))
    assert cmd.q[left] == pytest.approx(cmd.q[right], abs=1e-9)
    assert cmd.actuator_targets.shape == (m.nu,)
    assert np.all(np.isfinite(cmd.qvel))


@pytest.mark.parametrize("name", fullbody_names())
def test_direct_daqp_solve_is_minks_qpsolvers_solve(name):
    """The step's QP (assembled in place, the limits as DAQP bounds) has mink.solve_ik's
    optimum through qpsolvers' DAQP backend, on a reference that moves every task, gaze
    included: the same cost (to 1e-12) and velocity (to 1e-5 of its size; JVRC-1's QP has a
    condition number of about 1e10)."""
    ctl = controller(name)
    ref = ctl.standing_reference()
    target = replace(
        ref,
        com=ref.com + np.array([0.01, -0.005, -0.004]),
        right_foot=FootPose(ref.right_foot.position + np.array([0.01, 0.0, 0.01]), 0.05),
        head_target=ref.com + np.array([2.0, -1.0, 0.3]),
    )
    q = ctl.rest_q.copy()
    for _ in range(3):
        command = ctl.step(q, target, DT)
        tasks = [ctl.left_foot.task, ctl.right_foot.task, ctl.com.task, ctl.torso.task,
                 ctl.posture.task, ctl.gaze.task]  # fmt: skip
        v = mink.solve_ik(ctl.configuration, tasks, DT, "daqp", damping=ctl.weights.damping,
                          limits=ctl.limits, constraints=ctl.constraints)  # fmt: skip
        assert np.linalg.norm(v) > 1e-3  # the tasks really move the robot
        problem = mink.build_ik(ctl.configuration, tasks, DT, damping=ctl.weights.damping,
                                limits=ctl.limits, constraints=ctl.constraints)  # fmt: skip

        def cost(x, p=problem):
            return 0.5 * x @ p.P @ x + p.q @ x

        ours, theirs = cost(command.qvel * DT), cost(v * DT)
        assert ours == pytest.approx(theirs, rel=1e-12, abs=1e-12)
        assert np.all(problem.G @ (command.qvel * DT) <= problem.h + 1e-12)
        np.testing.assert_allclose(command.qvel, v, atol=1e-5 * np.linalg.norm(v))
        q = command.q
