"""Full-body walking with a gait generator in the loop (issue 7, "Walking that works").

Default suite: the IS-MPC (thesis sets: NAO 0.2/0.1 s, delta 10 ms, T_h 0.6 s; HRP-4 set on
JVRC-1, replanned every 50 ms) walking a few seconds per robot, the measured ZMP in the
measured support polygon, IK tracking, stop on command, a push; the planned gait on NAO.
Slow suite (``-m slow``): 30 s straight, turning, velocity steps, push recovery per robot.

Tolerances.
- ZMP: the measured ZMP is the centre of pressure of MuJoCo's soft contacts; at a touch-down the
  landing foot's first contact points are at its edge while the planned phase is still single
  support, so the polygon is the one of the feet *measured* in contact (force above 0.1% of the
  weight). Inside it the CoP is exact; ZMP_TOLERANCE (5 mm, 3% of NAO's sole length) covers the
  sub-millimetre penetration of the contact points and the one period (10 ms) the contact flags
  lag a landing.
- Tracking: the CoM follows the plan within 2% of the CoM height (as tests/sim_mujoco/
  test_tracking.py, servo sag) plus the CoM-offset estimate and the footstep drift
  (``FullBodyTick.com_target``); the support feet stay within 1 cm.

Regression: ``test_ismpc_maneuvers[straight-jvrc1]`` pins the JVRC-1 30 s walk that fell at
24.8 s (IS-MPC fallbacks from 23 s) before the footstep-drift compensation of the loop
(real soles 3 cm behind the planned footsteps after 25 s; docs/fullbody.md).
"""

from __future__ import annotations

import mujoco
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
from coexistence.sim.mujoco.gaits import fullbody_generator, planned_walk, standing_feet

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
    """Signed distance (m) of the measured ZMP to the polygon of the feet in contact, at
    their measured sole poses (the configuration at the end of the tick)."""
    robot = get_robot(sim.scene.robot.name)
    state = tick.robot
    data = mujoco.MjData(sim.model)
    data.qpos[:] = state.qpos
    mujoco.mj_kinematics(sim.model, data)
    fb = sim.scene.robot
    feet = []
    for frames, down in ((fb.left_foot, state.feet.left), (fb.right_foot, state.feet.right)):
        if down:
            site = data.site(frames.sole_site)
            rot = site.xmat.reshape(3, 3)
            yaw = float(np.arctan2(rot[1, 0], rot[0, 0]))
            feet.append(Footstep(site.xpos[0], site.xpos[1], yaw, Side.LEFT))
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
    com_error = max(np.linalg.norm(t.robot.com - t.com_target)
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


def ismpc_run(name, reference, duration, push=None):
    """Settle, then run the robot's IS-MPC for ``duration`` (s); ``reference(t)`` and the
    ``push`` (time (s), force x (N), 0.1 s long) in time since the start."""
    sim, controller = rig(name)
    t0 = sim.time
    pushes = () if push is None else (Push(time=t0 + push[0], force=(push[1], 0.0), duration=0.1),)
    ticks = run_fullbody_closed_loop(
        fullbody_generator(sim), simulation=sim, controller=controller,
        reference=lambda t, s: reference(t - t0), duration=duration, pushes=pushes,
    )  # fmt: skip
    return sim, ticks


def assert_walked(sim, ticks, duration):
    assert not any(t.fell for t in ticks), ticks[-1].robot.fall_reason
    assert ticks[-1].t - ticks[0].t == pytest.approx(duration - 0.01, abs=0.011)
    margins = [measured_margin(sim, t) for t in ticks if t.robot.zmp is not None]
    assert min(margins) > -ZMP_TOLERANCE


def walked_speed(ticks, after):
    """Mean forward CoM speed (m/s) from ``after`` (s since start) to the end."""
    t0 = ticks[0].t
    sel = [t for t in ticks if t.t - t0 >= after]
    return (sel[-1].robot.com[0] - sel[0].robot.com[0]) / (sel[-1].t - sel[0].t)


ISMPC_SHORT = {"nao": 4.0, "jvrc1": 4.0}


@pytest.fixture(scope="module", params=["nao", "jvrc1"])
def ismpc_walk(request):
    name = request.param
    duration = ISMPC_SHORT[name]
    sim, ticks = ismpc_run(name, lambda t: VelocityReference(vx=0.1), duration)
    return name, sim, ticks, duration


def test_ismpc_walks_without_falling_zmp_in_support_polygon(ismpc_walk):
    _, sim, ticks, duration = ismpc_walk
    assert_walked(sim, ticks, duration)
    assert all(t.output.status.value == "ok" for t in ticks)


def test_ismpc_advances_at_about_the_reference_speed(ismpc_walk):
    _, _, ticks, _ = ismpc_walk
    assert walked_speed(ticks, after=1.5) == pytest.approx(0.1, abs=0.04)


def test_ismpc_ik_tracking_error_bounded(ismpc_walk):
    name, sim, ticks, _ = ismpc_walk
    bound = COM_FRACTION * sim.scene.robot.standing_com_height
    com_error = max(np.linalg.norm(t.robot.com - t.com_target)
                    for t in ticks)  # fmt: skip
    assert com_error < 2.5 * bound, name


@pytest.mark.parametrize("name", ["nao", "jvrc1"])
def test_ismpc_stops_on_command(name):
    sim, ticks = ismpc_run(name, lambda t: VelocityReference(vx=0.1 if t < 2.0 else 0.0), 4.5)
    assert_walked(sim, ticks, 4.5)
    assert abs(walked_speed(ticks, after=3.5)) < 0.02


@pytest.mark.parametrize(("name", "force"), [("nao", 8.0), ("jvrc1", 100.0)])
def test_ismpc_recovers_from_a_push(name, force):
    sim, ticks = ismpc_run(name, lambda t: VelocityReference(vx=0.1), 4.0, push=(2.0, force))
    assert_walked(sim, ticks, 4.0)


MANEUVERS = {
    "straight": (lambda t: VelocityReference(vx=0.1), 30.0),
    "turn": (lambda t: VelocityReference(vx=0.05, omega=0.2), 15.0),
    "velocity_steps": (
        lambda t: VelocityReference(vx=(0.05, 0.1, 0.15, 0.0, 0.1)[min(4, int(t // 4.0))]),
        20.0,
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("maneuver", sorted(MANEUVERS))
@pytest.mark.parametrize("name", ["nao", "jvrc1"])
def test_ismpc_maneuvers(name, maneuver):
    reference, duration = MANEUVERS[maneuver]
    sim, ticks = ismpc_run(name, reference, duration)
    assert_walked(sim, ticks, duration)
    if maneuver == "straight":
        assert walked_speed(ticks, after=2.0) == pytest.approx(0.1, abs=0.03)
    if maneuver == "turn":
        yaw = ticks[-1].body_reference.torso_yaw
        assert abs(yaw) > 1.0  # about 0.2 rad/s x 15 s, wrapped


PUSHES = {"nao": 20.0, "jvrc1": 150.0}


@pytest.mark.slow
@pytest.mark.parametrize("name", ["nao", "jvrc1"])
def test_ismpc_push_recovery(name):
    force = PUSHES[name]
    sim, ticks = ismpc_run(name, lambda t: VelocityReference(vx=0.1), 8.0, push=(3.0, force))
    assert_walked(sim, ticks, 8.0)
