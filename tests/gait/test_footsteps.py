"""Footstep plans: indexing, timing, phases and validation."""

import math

import numpy as np
import pytest

from coexistence.errors import ParameterError, PlanningError
from coexistence.gait.footsteps import (
    Footstep,
    FootstepPlan,
    PhaseKind,
    Side,
    plan_along_poses,
    straight_walk_poses,
)
from coexistence.gait.timing import GaitTiming


def make_plan(n: int = 4) -> FootstepPlan:
    return plan_along_poses(
        straight_walk_poses(n, 0.1),
        first_support=Side.RIGHT,
        step_width=0.1,
        timing=GaitTiming(0.4, 0.1),
        start_time=1.0,
        initial_double_support=0.2,
    )


def test_sides_alternate_and_feet_are_offset_by_half_the_width() -> None:
    plan = make_plan()
    sides = [plan.foot(j).side for j in range(-1, plan.n_steps + 1)]
    assert sides == [Side.LEFT, Side.RIGHT, Side.LEFT, Side.RIGHT, Side.LEFT, Side.RIGHT]
    assert plan.foot(-1).y == pytest.approx(0.05)
    assert plan.foot(0).y == pytest.approx(-0.05)
    # The last step brings the feet side by side.
    assert plan.foot(plan.n_steps).x == pytest.approx(plan.foot(plan.n_steps - 1).x)


def test_timing_of_steps_and_phases() -> None:
    plan = make_plan()
    assert plan.step_start(1) == pytest.approx(1.2)
    assert plan.touchdown_time(1) == pytest.approx(1.6)
    assert plan.step_start(3) == pytest.approx(1.2 + 2 * 0.5)
    assert plan.end_time == pytest.approx(1.2 + 4 * 0.5)
    phase = plan.phase_at(1.3)
    assert phase.kind is PhaseKind.SINGLE_SUPPORT and phase.step_index == 1
    assert phase.support == (plan.foot(0),)
    assert phase.swing_from == plan.foot(-1) and phase.swing_to == plan.foot(1)
    assert phase.progress(1.4) == pytest.approx(0.5)
    ds = plan.phase_at(1.65)
    assert ds.kind is PhaseKind.DOUBLE_SUPPORT and ds.support == (plan.foot(0), plan.foot(1))
    after = plan.phase_at(100.0)
    assert after.step_index == plan.n_steps + 1 and math.isinf(after.end)
    before = plan.phase_at(0.0)
    assert before.step_index == 0 and before.kind is PhaseKind.DOUBLE_SUPPORT


def test_as_array_rows() -> None:
    plan = make_plan()
    rows = plan.as_array()
    assert rows.shape == (plan.n_steps + 2, 5)
    np.testing.assert_allclose(
        rows[2], [plan.touchdown_time(1), plan.foot(1).x, plan.foot(1).y, 0.0, 1.0]
    )


def test_turning_poses_rotate_the_lateral_offset() -> None:
    poses = straight_walk_poses(3, 0.1, turn_per_step=math.pi / 2)
    plan = plan_along_poses(
        poses, first_support=Side.LEFT, step_width=0.2, timing=GaitTiming(0.3, 0.1)
    )
    f1 = plan.foot(1)  # pose (0, 0.1, pi/2), right foot: offset +x
    assert (f1.x, f1.y, f1.yaw) == pytest.approx((0.1, 0.1, math.pi / 2))


def test_bad_inputs_are_rejected() -> None:
    with pytest.raises(ParameterError, match="single_support"):
        GaitTiming(single_support=-0.1, double_support=0.1)
    with pytest.raises(ParameterError, match="finite"):
        Footstep(x=float("nan"), y=0.0, yaw=0.0, side=Side.LEFT)
    left = Footstep(0.0, 0.05, 0.0, Side.LEFT)
    with pytest.raises(ParameterError, match="alternate"):
        FootstepPlan(initial_swing=left, footsteps=(left,), timing=GaitTiming(0.3, 0.1))
    with pytest.raises(PlanningError):
        FootstepPlan(initial_swing=left, footsteps=(), timing=GaitTiming(0.3, 0.1))
    with pytest.raises(ParameterError, match="shape"):
        plan_along_poses(
            np.zeros((3, 2)), first_support=Side.LEFT, step_width=0.1, timing=GaitTiming(0.3, 0.1)
        )
    with pytest.raises(ParameterError, match="initial_double_support"):
        FootstepPlan(
            initial_swing=left,
            footsteps=(Footstep(0, -0.05, 0, Side.RIGHT),),
            timing=GaitTiming(0.3, 0.1),
            initial_double_support=-1.5,
        )
