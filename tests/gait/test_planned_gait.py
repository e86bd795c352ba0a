"""The planned gait played back as a locomotion generator, in the reduced-model closed loop."""

import numpy as np

from coexistence.gait.footsteps import (
    Footstep,
    PhaseKind,
    Side,
    plan_along_poses,
    straight_walk_poses,
)
from coexistence.gait.lipm import LipModel, LipState
from coexistence.gait.locomotion import VelocityReference
from coexistence.gait.planned_gait import PlannedGait, PlannedGaitGenerator
from coexistence.gait.timing import FootGeometry, GaitTiming
from coexistence.robots import get_robot
from coexistence.sim.build import build_planned_gait
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import ZmpPlanSection, parse_scenario

MODEL = LipModel(com_height=0.26)


def make_gait() -> PlannedGait:
    plan = plan_along_poses(
        straight_walk_poses(6, 0.06),
        first_support=Side.LEFT,
        step_width=0.1,
        timing=GaitTiming(0.3, 0.1),
        start_time=1.0,
    )
    return PlannedGait.from_plan(
        plan, eta=MODEL.eta, foot=FootGeometry(0.16, 0.088), swing_height=0.02, settle_time=1.0
    )


def test_generator_outputs_follow_the_plan() -> None:
    gait = make_gait()
    gen = PlannedGaitGenerator(gait, preview_step=0.01, preview_samples=5)
    state = gait.sample([0.0]).com[0]
    out = gen.step(1.2, LipState.at_rest(state), VelocityReference())
    assert out.phase.kind is PhaseKind.SINGLE_SUPPORT and out.swing is not None
    assert out.com_plan.shape == (5, 2)
    np.testing.assert_allclose(out.com_plan[0], gait.sample([1.21]).com[0])
    assert all(gait.plan.touchdown_time(1) <= 1.5 or f is not None for f in out.next_footsteps)


def test_closed_loop_records_each_footstep_once_in_touch_down_order() -> None:
    """A [zmp_plan] scenario through the one loop on the reduced model: each planned footstep
    recorded once, in order, seen at the first tick at or after its touch-down."""
    plan = {"steps": 6, "step_length": 0.06, "first_support": "left", "start_time": 1.0,
            "single_support": 0.3, "double_support": 0.1}  # fmt: skip
    table = {
        "scenario": {"name": "plan", "robot": "nao", "duration": 4.0},
        "gait": {"generator": "zmp_plan"},
        "zmp_plan": plan,
    }
    result = run_scenario(parse_scenario(table, source="<test>"))
    steps = result.recording.footsteps
    robot = get_robot("nao")
    half = 0.5 * robot.step.step_width
    feet = (Footstep(0.0, half, 0.0, Side.LEFT), Footstep(0.0, -half, 0.0, Side.RIGHT))
    expected = build_planned_gait(ZmpPlanSection(**plan), robot, feet).plan.as_array()  # type: ignore[arg-type]
    np.testing.assert_allclose(steps[:, 1:], expected[:, 1:], atol=1e-12)
    # Touch-down times are seen at the first tick at or after the planned time.
    assert np.all(steps[2:, 0] >= expected[2:, 0] - 1e-9)
    assert np.all(steps[2:, 0] < expected[2:, 0] + 0.01 + 1e-9)
