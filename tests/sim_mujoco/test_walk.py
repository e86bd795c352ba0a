"""Full-body walking with a gait generator in the loop (issue 7, "Walking that works").

What is tested here is what walks today (see docs/fullbody.md, "Walking"): the NAO-class robot
with the planned gait (sec. 3.2) at 0.4 s / 0.2 s single/double support, 0.02 m steps, with the
gravity-sag feed-forward; the stop at the end of the plan. JVRC-1 walking and the IS-MPC in the
full-body loop do not work yet: those tests are marked ``xfail`` (slow suite) so they show up.

Tolerances.
- ZMP: the measured ZMP is the centre of pressure of MuJoCo's soft contacts; at a touch-down the
  landing foot's first contact points are at its edge while the planned phase is still single
  support, so the polygon is the one of the feet *measured* in contact (force above 0.1% of the
  weight). Inside it the CoP is exact; ZMP_TOLERANCE (5 mm, 3% of NAO's sole length) covers the
  sub-millimetre penetration of the contact points and the one period (10 ms) the contact flags
  lag a landing.
- Tracking: the CoM follows the plan within 2% of the CoM height (as tests/sim_mujoco/
  test_tracking.py, servo sag) plus the CoM-offset estimate; the support feet stay within 1 cm.
"""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.control import KinematicController
from coexistence.gait.footsteps import Footstep, Side
from coexistence.gait.locomotion import VelocityReference
from coexistence.gait.support import convex_hull, foot_rectangle, signed_distance
from coexistence.gait.timing import GaitTiming
from coexistence.robots import get_robot
from coexistence.robots.fullbody import get_fullbody
from coexistence.sim.disturbances import Push
from coexistence.sim.mujoco import FullBodySimulation, SceneSpec, build_scene
from coexistence.sim.mujoco.fullbody_loop import FullBodyTick, run_fullbody_closed_loop, settle
from coexistence.sim.mujoco.gaits import fullbody_ismpc, planned_walk, standing_feet

ZMP_TOLERANCE = 0.005
COM_FRACTION = 0.02
FOOT_TOLERANCE = 0.01
NAO_TIMING = GaitTiming(single_support=0.4, double_support=0.2)


def rig(name: str) -> tuple[FullBodySimulation, KinematicController]:
    robot = get_fullbody(name)
    scene = build_scene(robot, SceneSpec())
    sim = FullBodySimulation(scene)
    controller = KinematicController(robot, scene.model)
    settle(sim, controller, duration=0.5)
    return sim, controller


def measured_margin(sim: FullBodySimulation, tick: FullBodyTick) -> float:
    """Signed distance (m) of the measured ZMP to the polygon of the feet in contact."""
    robot = get_robot(sim.scene.robot.name)
    state = tick.robot
    feet = []
    for pose, down in ((tick.body_reference.left_foot, state.feet.left),
                       (tick.body_reference.right_foot, state.feet.right)):  # fmt: skip
        if down:
            feet.append(Footstep(pose.position[0], pose.position[1], pose.yaw, Side.LEFT))
    assert state.zmp is not None and feet
    corners = np.vstack([foot_rectangle(f, robot.foot) for f in feet])
    return signed_distance(state.zmp, convex_hull(corners))


@pytest.fixture(scope="module")
def nao_walk():
    sim, controller = rig("nao")
    start = sim.state().com.copy()
    gait = planned_walk(sim, steps=8, step_length=0.02, timing=NAO_TIMING, swing_height=0.04)
    duration = gait.gait.plan.end_time - sim.time + 0.8
    ticks = run_fullbody_closed_loop(
        gait, simulation=sim, controller=controller,
        reference=lambda t, s: VelocityReference(), duration=duration,
    )  # fmt: skip
    return sim, start, ticks


def test_nao_planned_walk_does_not_fall_and_advances(nao_walk):
    _sim, start, ticks = nao_walk
    assert not any(t.fell for t in ticks)
    assert ticks[-1].robot.com[0] - start[0] == pytest.approx(7 * 0.02, abs=0.02)


def test_nao_measured_zmp_stays_in_the_measured_support_polygon(nao_walk):
    sim, _, ticks = nao_walk
    margins = [measured_margin(sim, t) for t in ticks if t.robot.zmp is not None]
    assert min(margins) > -ZMP_TOLERANCE


def test_nao_ik_tracking_of_com_and_support_feet(nao_walk):
    sim, _, ticks = nao_walk
    robot = sim.scene.robot
    bound = COM_FRACTION * robot.standing_com_height
    com_error = max(np.linalg.norm(t.robot.com - (t.body_reference.com + t.com_offset))
                    for t in ticks)  # fmt: skip
    assert com_error < bound
    # support feet: where the walk ends, the measured soles are where the plan put them
    worst = 0.0
    left, right = standing_feet(sim)
    final = ticks[-1].output.phase.support
    for planned in final:
        measured = left if planned.side is Side.LEFT else right
        worst = max(worst, float(np.linalg.norm(measured.position - planned.position)))
    assert worst < FOOT_TOLERANCE


def test_nao_stops_standing_still_at_the_end_of_the_plan(nao_walk):
    _, _, ticks = nao_walk
    last = ticks[-1].robot
    assert np.linalg.norm(last.com_velocity[:2]) < 0.01
    assert last.feet.double_support


def test_fall_is_recorded_and_stops_the_run():
    sim, controller = rig("nao")
    gait = planned_walk(sim, steps=4, step_length=0.0, timing=NAO_TIMING, swing_height=0.04)
    t0 = sim.time
    ticks = run_fullbody_closed_loop(
        gait, simulation=sim, controller=controller,
        reference=lambda t, s: VelocityReference(), duration=3.0,
        pushes=(Push(time=t0 + 0.2, force=(60.0, 0.0), duration=0.2),),
    )  # fmt: skip
    assert ticks[-1].fell and ticks[-1].robot.fall_reason is not None
    assert ticks[-1].t < t0 + 3.0 - 0.02
    assert not any(t.fell for t in ticks[:-1])


@pytest.mark.slow
@pytest.mark.xfail(reason="JVRC-1 full-body walking does not work yet (docs/fullbody.md)")
def test_jvrc1_planned_walk_in_place():
    sim, controller = rig("jvrc1")
    gait = planned_walk(sim, steps=4, step_length=0.0, swing_height=0.08)
    duration = gait.gait.plan.end_time - sim.time + 0.5
    ticks = run_fullbody_closed_loop(
        gait, simulation=sim, controller=controller,
        reference=lambda t, s: VelocityReference(), duration=duration,
    )  # fmt: skip
    assert not any(t.fell for t in ticks)


@pytest.mark.slow
@pytest.mark.xfail(reason="the IS-MPC in the full-body loop falls within 3 s (docs/fullbody.md)")
@pytest.mark.parametrize("name", ["nao", "jvrc1"])
def test_ismpc_walks_straight_in_the_full_body_loop(name):
    sim, controller = rig(name)
    generator = fullbody_ismpc(sim)
    ticks = run_fullbody_closed_loop(
        generator, simulation=sim, controller=controller,
        reference=lambda t, s: VelocityReference(vx=0.1), duration=5.0,
    )  # fmt: skip
    assert not any(t.fell for t in ticks)
