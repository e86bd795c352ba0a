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
  (the recording's ``com_planned``); the support feet stay within 1 cm.

Every run goes through the one loop (:func:`coexistence.sim.runner.run_scenario`) with the
supervisor off: the walks are scenarios written here, as a user would write them.

Regression: ``test_ismpc_maneuvers[straight-jvrc1]`` pins the JVRC-1 30 s walk that fell at
24.8 s (IS-MPC fallbacks from 23 s) before the footstep-drift compensation of the loop
(real soles 3 cm behind the planned footsteps after 25 s; docs/fullbody.md).
"""

from __future__ import annotations

import math
import tomllib

import mujoco
import numpy as np
import pytest

from coexistence.gait.footsteps import Side
from coexistence.plants.mujoco import FullBodySimulation, SceneSpec, build_scene
from coexistence.plants.mujoco.gaits import standing_feet
from coexistence.robots import get_fullbody, get_robot
from coexistence.robots.jvrc1 import JVRC1_ZMP_TRACKING_ERROR
from coexistence.sim.runner import RunResult, run_scenario
from coexistence.sim.scenario import parse_scenario

ZMP_TOLERANCE = 0.005
COM_FRACTION = 0.02
FOOT_TOLERANCE = 0.01


def walk(name: str, duration: float, body: str) -> RunResult:
    """Run a full-body scenario of robot ``name`` for ``duration`` (s) with the TOML
    ``body`` (its tables besides [scenario])."""
    text = f"""
[scenario]
name = "test_walk"
robot = "{name}"
model = "fullbody"
duration = {duration}
{body}
"""
    return run_scenario(parse_scenario(tomllib.loads(text), source="test_walk.toml"))


def contact_margins(result: RunResult) -> np.ndarray:
    """The measured ZMP's margins (m) over the periods with a foot measured in contact."""
    rec = result.recording
    down = rec.extra["feet_contact"].any(axis=1)
    return rec.zmp_margin[down]


def fell(result: RunResult) -> bool:
    return bool(result.metrics_json()["fell"])


def walked_speed(result: RunResult, after: float) -> float:
    """Mean forward CoM speed (m/s) from ``after`` (s) to the end."""
    rec = result.recording
    sel = rec.t >= after
    t, x = rec.t[sel], rec.com[sel, 0]
    return float((x[-1] - x[0]) / (t[-1] - t[0]))


def com_error(result: RunResult) -> float:
    rec = result.recording
    return float(np.max(np.linalg.norm(rec.com - rec.extra["com_planned"], axis=1)))


NAO_PLAN = """
[gait]
generator = "zmp_plan"

[zmp_plan]
steps = 8
step_length = 0.02
single_support = 0.4
double_support = 0.2
swing_height = 0.04
start_time = 0.5
"""


@pytest.fixture(scope="module")
def nao_walk():
    # 8 steps of 0.6 s after 0.5 s, then 0.8 s standing
    return walk("nao", 0.5 + 8 * 0.6 + 0.2 + 0.8, NAO_PLAN)


def test_nao_planned_walk_does_not_fall_and_advances(nao_walk):
    assert not fell(nao_walk)
    com = nao_walk.recording.com
    assert com[-1, 0] - com[0, 0] == pytest.approx(7 * 0.02, abs=0.02)


def test_nao_measured_zmp_stays_in_the_measured_support_polygon(nao_walk):
    assert contact_margins(nao_walk).min() > -ZMP_TOLERANCE


def test_nao_ik_tracking_of_com_and_support_feet(nao_walk):
    assert com_error(nao_walk) < COM_FRACTION * get_fullbody("nao").standing_com_height
    # support feet: where the walk ends, the measured soles are where the plan put them
    rec = nao_walk.recording
    q = rec.extra["q"][-1]
    steps = rec.footsteps
    final = {int(side): (x, y) for _, x, y, _, side in steps[-2:]}
    soles = _soles("nao", q)
    worst = max(math.dist(soles[side], final[int(side)]) for side in (Side.LEFT, Side.RIGHT))
    assert worst < FOOT_TOLERANCE


def _soles(name: str, q: np.ndarray) -> dict[Side, tuple[float, float]]:
    """The measured sole positions (m, world) of configuration ``q``."""
    sim = FullBodySimulation(build_scene(get_fullbody(name), SceneSpec()))
    sim.data.qpos[:] = q
    mujoco.mj_kinematics(sim.model, sim.data)
    left, right = standing_feet(sim)
    return {Side.LEFT: tuple(left.position), Side.RIGHT: tuple(right.position)}


def test_nao_stops_standing_still_at_the_end_of_the_plan(nao_walk):
    rec = nao_walk.recording
    assert np.linalg.norm(rec.com_vel[-1, :2]) < 0.01
    assert rec.extra["feet_contact"][-1].all()


def test_fall_is_recorded_and_stops_the_run():
    plan = NAO_PLAN.replace("steps = 8", "steps = 4").replace(
        "step_length = 0.02", "step_length = 0.0"
    )
    result = walk(
        "nao",
        5.0,
        plan.replace(
            "[gait]", "[[pushes]]\ntime = 0.2\nforce = [60.0, 0.0]\nduration = 0.2\n\n[gait]"
        ),
    )
    m = result.metrics_json()
    assert m["fell"] and m["fall_reason"] is not None
    fall = float(m["fall_time_s"])
    # the run goes on [safe_fall] after_fall (1.5 s) after the fall, then ends
    assert result.recording.t[-1] == pytest.approx(fall + 1.5 + 0.01, abs=0.02)
    assert result.recording.t[-1] < 5.0 - 0.02


def ismpc(name: str, duration: float, commands: str = "", pushes: str = "") -> RunResult:
    return walk(name, duration, commands or VX_01 + pushes)


VX_01 = """
[[commands]]
time = 0.0
vx = 0.1
"""


def assert_walked(result: RunResult, duration: float) -> None:
    m = result.metrics_json()
    assert not m["fell"], m["fall_reason"]
    assert result.recording.t[-1] == pytest.approx(duration, abs=0.011)
    assert contact_margins(result).min() > -ZMP_TOLERANCE


ISMPC_SHORT = {"nao": 4.0, "jvrc1": 4.0}


@pytest.fixture(scope="module", params=["nao", "jvrc1"])
def ismpc_walk(request):
    name = request.param
    return name, ismpc(name, ISMPC_SHORT[name]), ISMPC_SHORT[name]


def test_ismpc_walks_without_falling_zmp_in_support_polygon(ismpc_walk):
    _, result, duration = ismpc_walk
    assert_walked(result, duration)
    assert np.all(result.recording.extra["mpc_status"] == 0)


def test_ismpc_advances_at_about_the_reference_speed(ismpc_walk):
    _, result, _ = ismpc_walk
    assert walked_speed(result, after=1.5) == pytest.approx(0.1, abs=0.04)


def test_ismpc_ik_tracking_error_bounded(ismpc_walk):
    name, result, _ = ismpc_walk
    assert com_error(result) < 2.5 * COM_FRACTION * get_fullbody(name).standing_com_height, name


@pytest.mark.parametrize("name", ["nao", "jvrc1"])
def test_ismpc_stops_on_command(name):
    stop = VX_01 + "\n[[commands]]\ntime = 2.0\nvx = 0.0\n"
    result = ismpc(name, 4.5, commands=stop)
    assert_walked(result, 4.5)
    assert abs(walked_speed(result, after=3.5)) < 0.02


def test_jvrc1_reference_reaches_the_ismpc_through_the_rate_limit():
    # issue 14: a_max = eta^2 (d_x^z / 2 - e_zmp), JVRC-1 at 0.8 m: 0.16 m/s^2
    lip = get_robot("jvrc1").lip
    a_max = lip.gravity / lip.com_height * (0.1 / 2 - JVRC1_ZMP_TRACKING_ERROR)
    result = ismpc("jvrc1", 0.6, commands="\n[[commands]]\ntime = 0.0\nvx = 0.15\n")
    rec = result.recording
    vx = rec.extra["reference"][:, 0]
    assert np.max(np.diff(vx)) <= a_max * 0.01 + 1e-12
    assert vx[-1] == pytest.approx(a_max * rec.t[-1], abs=2 * a_max * 0.01)


def _push(time: float, force: float) -> str:
    return f"\n[[pushes]]\ntime = {time}\nforce = [{force}, 0.0]\nduration = 0.1\n"


@pytest.mark.parametrize(("name", "force"), [("nao", 8.0), ("jvrc1", 100.0)])
def test_ismpc_recovers_from_a_push(name, force):
    assert_walked(ismpc(name, 4.0, pushes=_push(2.0, force)), 4.0)


MANEUVERS = {
    "straight": (VX_01, 30.0),
    "turn": ("\n[[commands]]\ntime = 0.0\nvx = 0.05\nomega = 0.2\n", 15.0),
    "velocity_steps": (
        "".join(
            f"\n[[commands]]\ntime = {4.0 * i}\nvx = {v}\n"
            for i, v in enumerate((0.05, 0.1, 0.15, 0.0, 0.1))
        ),
        20.0,
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("maneuver", sorted(MANEUVERS))
@pytest.mark.parametrize("name", ["nao", "jvrc1"])
def test_ismpc_maneuvers(name, maneuver):
    commands, duration = MANEUVERS[maneuver]
    result = ismpc(name, duration, commands=commands)
    assert_walked(result, duration)
    if maneuver == "straight":
        assert walked_speed(result, after=2.0) == pytest.approx(0.1, abs=0.03)
    if maneuver == "turn":
        yaw = result.recording.footsteps[-1, 3]
        assert abs(yaw) > 1.0  # about 0.2 rad/s x 15 s, wrapped


PUSHES = {"nao": 20.0, "jvrc1": 150.0}


@pytest.mark.slow
@pytest.mark.parametrize("name", ["nao", "jvrc1"])
def test_ismpc_push_recovery(name):
    assert_walked(ismpc(name, 8.0, pushes=_push(3.0, PUSHES[name])), 8.0)
