"""The planned gait played back as a locomotion generator, in the reduced-model closed loop."""

import numpy as np

from coexistence.gait.footsteps import PhaseKind, Side, plan_along_poses, straight_walk_poses
from coexistence.gait.lipm import LipModel, LipState
from coexistence.gait.locomotion import VelocityReference
from coexistence.gait.planned_gait import PlannedGait, PlannedGaitGenerator
from coexistence.gait.timing import FootGeometry, GaitTiming
from coexistence.sim.reduced_model import run_closed_loop, touched_down_footsteps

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
    gait = make_gait()
    ticks = run_closed_loop(
        PlannedGaitGenerator(gait),
        model=MODEL,
        mass=5.3,
        initial_state=LipState.at_rest(gait.sample([0.0]).com[0]),
        reference=lambda t, s: VelocityReference(),
        duration=4.0,
        control_period=0.01,
    )
    steps = touched_down_footsteps(ticks)
    expected = gait.plan.as_array()
    np.testing.assert_allclose(steps[:, 1:], expected[:, 1:], atol=1e-12)
    # Touch-down times are seen at the first tick at or after the planned time.
    assert np.all(steps[2:, 0] >= expected[2:, 0] - 1e-9)
    assert np.all(steps[2:, 0] < expected[2:, 0] + 0.01 + 1e-9)
