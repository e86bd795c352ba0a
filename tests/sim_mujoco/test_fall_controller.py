"""The safe-fall controller (plants/mujoco/fall_controller.py): the posture per kind from the
robots' joint conventions, the lifecycle, compliance at impact; and the balance sample of the
simulated robot (plants/mujoco/balance.py)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from coexistence.behaviors.safe_fall import FallPlan, PostureKind
from coexistence.errors import LifecycleError
from coexistence.gait.footsteps import Footstep, Side
from coexistence.plants.mujoco import FullBodySimulation, build_scene
from coexistence.plants.mujoco.balance import balance_sample, plan_footstep_to_world
from coexistence.plants.mujoco.fall_controller import (
    FallController,
    FallControllerSettings,
    FallPhase,
)
from coexistence.robots import fullbody_names, get_fullbody, get_robot


def plan(kind: PostureKind, relative: float) -> FallPlan:
    return FallPlan(relative, relative, 0.0, 0.0, relative, kind, np.zeros(2), math.inf,
                    math.inf)  # fmt: skip


def posture(sim: FullBodySimulation, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """CoM and torso z axis in the left sole's frame (soles flat) for actuator set points."""
    m, scene = sim.model, sim.scene
    d = mujoco.MjData(m)
    d.qpos[:] = scene.stand_qpos
    d.qpos[m.jnt_qposadr[m.actuator_trnid[:, 0]]] = targets
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    site = m.site(scene.robot.left_foot.sole_site).id
    rot = d.site_xmat[site].reshape(3, 3)
    com = rot.T @ (d.subtree_com[scene.root_body] - d.site_xpos[site])
    return com, rot.T @ d.xmat[scene.torso_body].reshape(3, 3)[:, 2]


@pytest.fixture(scope="module", params=fullbody_names())
def sim(request) -> FullBodySimulation:
    return FullBodySimulation(build_scene(get_fullbody(request.param)))


def test_postures_lower_the_com_and_shift_it_towards_the_fall(sim) -> None:
    robot = sim.scene.robot
    controller = FallController(sim, robot)
    stand = sim.data.ctrl.copy()
    com0, _ = posture(sim, stand)
    forward, tz_f = posture(sim, controller.posture_targets(plan(PostureKind.FORWARD, 0.0), stand))
    back, _ = posture(sim, controller.posture_targets(plan(PostureKind.BACKWARD, math.pi), stand))
    for com in (forward, back):
        assert com[2] < 0.95 * com0[2]  # crouched
    assert forward[0] > com0[0] + 0.05 * robot.standing_com_height
    assert back[0] < com0[0] - 0.05 * robot.standing_com_height
    assert tz_f[0] > 0.25  # trunk bowed forwards
    left = controller.posture_targets(plan(PostureKind.SIDEWAYS, math.pi / 2), stand)
    rolls = sim.actuators_of(controller.posture.hip_rolls)
    np.testing.assert_allclose(left[rolls], controller.posture.lateral_lean)


def test_joint_conventions_the_postures_rely_on(sim) -> None:
    """A positive sum of the leg pitches tilts the trunk backwards, a positive roll of both
    hips to the left (FallPosture's conventions), from the standing posture."""
    controller = FallController(sim, sim.scene.robot)
    p = controller.posture
    stand = sim.data.ctrl.copy()
    pitched = stand.copy()
    pitched[sim.actuators_of(p.hip_pitches)] += 0.3
    rolled = stand.copy()
    rolled[sim.actuators_of(p.hip_rolls)] += 0.3
    assert posture(sim, pitched)[1][0] < -0.2
    assert posture(sim, rolled)[1][1] > 0.2


def test_knee_on_the_fall_side_bends_deeper(sim) -> None:
    controller = FallController(sim, sim.scene.robot)
    goal = controller.posture_targets(plan(PostureKind.SIDEWAYS, -math.pi / 2), sim.data.ctrl)
    knees = sim.actuators_of(controller.posture.knees)
    assert goal[knees[1]] > goal[knees[0]]  # falling to the right: the right knee deeper


def test_lifecycle_and_compliance(sim) -> None:
    sim.reset()
    settings = FallControllerSettings(posture_time=0.2, posture_stiffness=0.5,
                                      impact_stiffness=0.1)  # fmt: skip
    controller = FallController(sim, sim.scene.robot, settings)
    with pytest.raises(LifecycleError):
        controller.step()
    controller.start(plan(PostureKind.FORWARD, 0.0), sim.data.ctrl.copy())
    with pytest.raises(LifecycleError):
        controller.start(plan(PostureKind.FORWARD, 0.0), sim.data.ctrl.copy())
    np.testing.assert_allclose(sim.stiffness(), 0.5)
    first = controller.step()
    assert not np.allclose(first, controller.goal)  # on its way
    targets = first
    for _ in range(int(1.5 / sim.scene.robot.control_period)):
        sim.step(targets)
        targets = controller.step()
    np.testing.assert_allclose(targets, controller.goal)
    # a crouched, forward-leaning robot ends on the floor: compliant from the first impact
    assert controller.phase is FallPhase.IMPACT and controller.impact_time is not None
    np.testing.assert_allclose(sim.stiffness(), 0.1)
    sim.reset()


def test_balance_sample_of_the_standing_robot(sim) -> None:
    sim.reset()
    name = sim.scene.robot.name
    foot = get_robot(name).foot
    s = balance_sample(sim.state(), sim.scene, foot)
    half = 0.5 * get_fullbody(name).foot_separation + 0.5 * foot.width
    hull = s.support_area()
    np.testing.assert_allclose(hull[:, 0].min(), -0.5 * foot.length, atol=2e-3)
    np.testing.assert_allclose(hull[:, 1].max(), half, atol=2e-3)
    assert s.heading == pytest.approx(0.0, abs=1e-3)
    assert abs(s.torso_tilt_rate) < 0.05 and s.next_foothold is None
    step = Footstep(0.1, 0.05, 0.0, Side.LEFT)
    walking = balance_sample(sim.state(), sim.scene, foot, next_touchdown=step)
    assert walking.viable_region()[:, 0].max() == pytest.approx(0.1 + 0.5 * foot.length)


def test_plan_footsteps_go_to_the_world_by_the_drift() -> None:
    step = Footstep(1.0, 0.0, 0.0, Side.RIGHT)
    world = plan_footstep_to_world(step, np.array([0.1, 0.2, math.pi / 2]))
    assert (world.x, world.y, world.yaw) == pytest.approx((0.1, 1.2, math.pi / 2))
    assert world.side is Side.RIGHT


def test_next_touchdown_is_the_swing_target_or_a_planned_foot_in_the_air() -> None:
    from coexistence.gait.footsteps import GaitPhase, PhaseKind
    from coexistence.gait.locomotion import LocomotionOutput, SolveStatus
    from coexistence.plants.mujoco.balance import next_touchdown
    from coexistence.plants.mujoco.state import FootContact

    left, right = Footstep(0.0, 0.05, 0.0, Side.LEFT), Footstep(0.0, -0.05, 0.0, Side.RIGHT)
    phase = GaitPhase(PhaseKind.DOUBLE_SUPPORT, 1, (left, right), None, None, 0.0, 1.0)
    output = LocomotionOutput(np.zeros(2), phase, None, (), np.zeros((0, 2)), np.zeros((0, 2)),
                              SolveStatus.OK, 0.0)  # fmt: skip
    drift = np.array([1.0, 0.0, 0.0])
    both = FootContact(10.0, 10.0, True, True)
    assert next_touchdown(output, both, drift) is None
    bounced = next_touchdown(output, FootContact(10.0, 0.0, True, False), drift)
    assert bounced is not None and bounced.side is Side.RIGHT
    assert (bounced.x, bounced.y) == pytest.approx((1.0, -0.05))
