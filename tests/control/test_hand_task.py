"""Hand position tasks of the kinematic controller (control/tasks/hand_task.py), no physics:
reaching keeps the feet and the CoM (the balance tasks keep priority), the arm returns to its
posture when the target is removed, an unreachable target stays harmless."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from coexistence.control import (
    ArmPosture,
    ControllerWeights,
    HandTarget,
    HandTargets,
    KinematicController,
    WholeBodyReference,
)
from coexistence.errors import ParameterError
from coexistence.manipulation.hand_motion import HandMotion, HandMotionParameters
from coexistence.robots import get_fullbody

DT = 0.01
_CONTROLLERS: dict[str, KinematicController] = {}


def controller(name: str) -> KinematicController:
    if name not in _CONTROLLERS:
        _CONTROLLERS[name] = KinematicController(get_fullbody(name))
    return _CONTROLLERS[name]


class Probe:
    """Forward kinematics of a configuration in the controller's model."""

    def __init__(self, ctl: KinematicController) -> None:
        self.ctl = ctl
        self.data = mujoco.MjData(ctl.model)

    def __call__(self, q: np.ndarray) -> mujoco.MjData:
        self.data.qpos[:] = q
        mujoco.mj_kinematics(self.ctl.model, self.data)
        mujoco.mj_comPos(self.ctl.model, self.data)
        return self.data

    def errors(self, q: np.ndarray, ref: WholeBodyReference) -> tuple[float, float]:
        """(CoM error, worst sole position error) (m)."""
        d = self(q)
        robot = self.ctl.robot
        com = d.subtree_com[self.ctl.model.body(robot.root_body).id]
        feet = max(
            float(np.linalg.norm(d.site(f.sole_site).xpos - pose.position))
            for f, pose in ((robot.left_foot, ref.left_foot), (robot.right_foot, ref.right_foot))
        )
        return float(np.linalg.norm(com - ref.com)), feet


def reach(ctl: KinematicController, ref: WholeBodyReference, steps: int, q=None) -> np.ndarray:
    q = ctl.rest_q.copy() if q is None else q
    for _ in range(steps):
        q = ctl.step(q, ref, DT).q
    return q


# (robot, hand, target (m)): NAO over the table of tests/manipulation, JVRC-1 ahead at chest
# height
REACHABLE = [
    ("nao", "left", (0.15, 0.10, 0.33)),
    ("nao", "left", (0.13, 0.05, 0.315)),
    ("nao", "right", (0.15, -0.06, 0.32)),
    ("jvrc1", "left", (0.30, 0.25, 1.00)),
    ("jvrc1", "right", (0.30, -0.15, 1.00)),
]


@pytest.mark.parametrize(("name", "side", "target"), REACHABLE)
def test_reaching_keeps_the_com_and_the_feet(name, side, target):
    ctl = controller(name)
    probe = Probe(ctl)
    ref = ctl.standing_reference()
    goal = HandTarget(np.array(target))
    ref = replace(ref, hands=HandTargets(**{side: goal}))
    q = reach(ctl, ref, 200)
    site = ctl.robot.left_hand_site if side == "left" else ctl.robot.right_hand_site
    hand = probe(q).site(site).xpos
    assert np.linalg.norm(hand - goal.position) < 1e-3
    com, feet = probe.errors(q, ref)
    assert com < 1e-4 and feet < 1e-4


def test_an_unreachable_target_stretches_its_arm_only():
    ctl = controller("nao")
    ref = replace(
        ctl.standing_reference(), hands=HandTargets(left=HandTarget(np.array([0.5, 0.3, 0.3])))
    )
    q = reach(ctl, ref, 200)
    robot = ctl.robot
    left = [ctl.model.jnt_qposadr[ctl.model.joint(n).id] for n in robot.arm_joints_left]
    others = [ctl.model.jnt_qposadr[ctl.model.joint(n).id]
              for n in robot.arm_joints_right + robot.head_joints]  # fmt: skip
    assert np.abs(q[left] - ctl.rest_q[left]).max() > 0.5
    # the CoM task keeps the CoM under the raised arm's weight with the legs, and borrows a
    # little of the other arm (its posture is a regularisation, 0.06 rad)
    np.testing.assert_allclose(q[others], ctl.rest_q[others], atol=0.1)


def test_regression_hand_raised_beside_the_body_does_not_whip_the_arms():
    """NAO's hand lifted straight up beside the hip (closer to the shoulder than its folded arm
    allows): without the hand task's LM damping the arm swung at up to 380 rad/s and moved the
    CoM by 11 mm (with a full-body hand Jacobian: the other arm, 200 rad/s)."""
    ctl = controller("nao")
    probe = Probe(ctl)
    ref = ctl.standing_reference()
    q = ctl.rest_q.copy()
    start = probe(q).site(ctl.robot.left_hand_site).xpos.copy()
    up = start + np.array([0.0, 0.0, 0.15])
    motion = HandMotion([up], HandMotionParameters(0.2, 1.0), start=start)
    right = [ctl.model.jnt_dofadr[ctl.model.joint(n).id] for n in ctl.robot.arm_joints_right]
    peak = peak_right = 0.0
    for k in range(150):
        target = motion.step(k * DT, DT, 1.0).target
        command = ctl.step(q, replace(ref, hands=HandTargets(left=HandTarget(target))), DT)
        q = command.q
        peak = max(peak, float(np.abs(command.qvel).max()))
        peak_right = max(peak_right, float(np.abs(command.qvel[right]).max()))
    assert peak_right < 0.5
    assert peak < 20.0  # the reaching arm's wrist spins up to 13 rad/s at its singularity
    com, feet = probe.errors(q, ref)
    assert com < 1e-3 and feet < 1e-3


def test_arm_returns_to_its_posture_when_the_target_is_removed():
    ctl = controller("nao")
    ref = ctl.standing_reference()
    reaching = replace(ref, hands=HandTargets(left=HandTarget(np.array([0.15, 0.1, 0.33]))))
    q = reach(ctl, reaching, 100)
    arm = [ctl.model.jnt_qposadr[ctl.model.joint(n).id] for n in ctl.robot.arm_joints_left]
    assert np.abs(q[arm] - ctl.rest_q[arm]).max() > 0.3
    q = reach(ctl, replace(ref, hands=HandTargets()), 300, q)
    np.testing.assert_allclose(q[arm], ctl.rest_q[arm], atol=2e-3)


def test_arm_posture_holds_the_other_arm_while_one_hand_reaches():
    ctl = controller("nao")
    robot = ctl.robot
    folded_right = np.array([1.45, -0.05, 1.5, 1.5, 0.0])  # the stop action A1's folded arm
    rest_left = ctl.rest_q[[ctl.model.jnt_qposadr[ctl.model.joint(n).id]
                            for n in robot.arm_joints_left]]  # fmt: skip
    ref = replace(
        ctl.standing_reference(),
        arm_posture=ArmPosture(rest_left, folded_right),
        hands=HandTargets(left=HandTarget(np.array([0.15, 0.1, 0.33]))),
    )
    q = reach(ctl, ref, 300)
    right = [ctl.model.jnt_qposadr[ctl.model.joint(n).id] for n in robot.arm_joints_right]
    # a regularisation: the CoM task borrows a little of the other arm (0.02 rad)
    np.testing.assert_allclose(q[right], folded_right, atol=0.03)
    hand = Probe(ctl)(q).site(robot.left_hand_site).xpos
    assert np.linalg.norm(hand - [0.15, 0.1, 0.33]) < 1e-3


def test_target_cost_overrides_the_default():
    ctl = KinematicController(get_fullbody("nao"), weights=ControllerWeights(hand=100.0))
    ref = ctl.standing_reference()
    target = np.array([0.15, 0.1, 0.33])
    weak = replace(ref, hands=HandTargets(left=HandTarget(target, cost=0.01)))
    q = ctl.step(ctl.rest_q, weak, DT).q
    hand = Probe(ctl)(q).site(ctl.robot.left_hand_site).xpos
    start = Probe(ctl)(ctl.rest_q).site(ctl.robot.left_hand_site).xpos
    assert np.linalg.norm(hand - start) < 0.1 * np.linalg.norm(target - start)


def test_hand_target_validation():
    with pytest.raises(ParameterError, match="position"):
        HandTarget(np.zeros(2))
    with pytest.raises(ParameterError, match="cost"):
        HandTarget(np.zeros(3), cost=0.0)
    with pytest.raises(ParameterError, match=r"HandTargets\.left"):
        HandTargets(left=np.zeros(3))  # type: ignore[arg-type]
    ref = controller("nao").standing_reference()
    with pytest.raises(ParameterError, match="hands"):
        replace(ref, hands=HandTarget(np.zeros(3)))  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="hand"):
        ControllerWeights(hand=0.0)


@pytest.mark.parametrize(("name", "target"), [("nao", (0.5, 0.3, 0.3)), ("jvrc1", (1.0, 0.3, 1.0))])
def test_regression_unreachable_target_leaning_the_robot_onto_a_joint_limit(name, target):
    """JVRC-1 reaching 0.8 m ahead with a full-body hand Jacobian leaned until a leg joint met
    its limit, leaving the CoM 18 mm and a sole 2 mm off their targets."""
    ctl = controller(name)
    probe = Probe(ctl)
    ref = replace(ctl.standing_reference(), hands=HandTargets(left=HandTarget(np.array(target))))
    q = reach(ctl, ref, 400)
    com, feet = probe.errors(q, ref)
    assert com < 1e-4 and feet < 1e-4
