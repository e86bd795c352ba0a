"""Tests of the footsteps sampled along the evasion unicycle (Fig. 5.4)."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.behaviors.evasion.footsteps import (
    KinematicLimits,
    first_support_side,
    plan_evasion_footsteps,
    sample_times,
)
from coexistence.behaviors.evasion.parameters import EvasionParameters
from coexistence.behaviors.evasion.unicycle import EvasionUnicycle
from coexistence.errors import ParameterError, PlanningError
from coexistence.gait.closed_form import BoundedComTrajectory
from coexistence.gait.footsteps import Side
from coexistence.gait.support import signed_distance, support_polygon
from coexistence.gait.zmp import zmp_from_plan
from coexistence.robots.nao import NAO
from coexistence.world.frames import wrap_angles

PARAMS = EvasionParameters.thesis(NAO)
headings = st.floats(-math.pi, math.pi)


def _plan(theta_eva: float, origin=(0.0, 0.0, 0.0), params: EvasionParameters = PARAMS):  # type: ignore[no-untyped-def]
    uni = EvasionUnicycle(params.v_bar, params.k, theta_eva)
    return uni, *plan_evasion_footsteps(
        uni,
        origin=origin,
        step_size=params.step_size,
        path_length=params.path_length(theta_eva),
        step_width=params.step_width,
        timing=params.timing,
        limits=params.limits,
    )


def test_samples_are_delta_over_v_apart() -> None:
    uni = EvasionUnicycle(-0.04, 0.2, 1.0)
    t = sample_times(uni, 0.08, 0.5)
    np.testing.assert_allclose(np.diff(t), 2.0)  # Delta t = 0.08 / 0.04
    assert t.size == 8  # ceil(0.5 / 0.08) = 7 steps


@given(theta=headings)
def test_footsteps_alternate_and_respect_the_limits(theta: float) -> None:
    _, poses, plan = _plan(theta)
    feet = plan.as_array()
    sides = feet[:, 4]
    assert np.all(sides[1:] == -sides[:-1])
    chord = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    assert np.all(chord <= PARAMS.step_size + 1e-12)
    assert np.all(np.abs(wrap_angles(np.diff(feet[:, 3]))) <= PARAMS.turn_per_step + 1e-12)
    assert PARAMS.turn_per_step <= PARAMS.limits.max_turn_per_step
    # each foot lands on its own side of the previous one, not crossing
    prev, nxt = feet[:-1], feet[1:]
    d = nxt[:, 1:3] - prev[:, 1:3]
    lateral = (-np.sin(prev[:, 3]) * d[:, 0] + np.cos(prev[:, 3]) * d[:, 1]) * nxt[:, 4]
    assert np.all(lateral >= PARAMS.limits.min_lateral_separation)
    # the last two footsteps stand side by side on the final pose
    np.testing.assert_allclose(poses[-1], poses[-2])


@given(theta=headings, x=st.floats(-2, 2), y=st.floats(-2, 2), yaw=headings)
def test_zmp_stays_in_the_support_polygon(theta: float, x: float, y: float, yaw: float) -> None:
    """The ZMP-in-support-polygon invariant over dense samples of the whole plan, for any
    theta_eva and any robot pose; the CoM is bounded (eq. 3.9) and ends over the final stance."""
    _, poses, plan = _plan(theta, origin=(x, y, yaw))
    zmp = zmp_from_plan(plan)
    com = BoundedComTrajectory(zmp, PARAMS.lip.eta)
    t = np.linspace(plan.start_time, plan.end_time + 1.0, 600)
    samples = com.sample(t)
    margins = [
        signed_distance(z, support_polygon(plan.phase_at(float(tt)), PARAMS.foot))
        for tt, z in zip(t, samples.zmp, strict=True)
    ]
    assert min(margins) >= -1e-9
    assert np.all(np.isfinite(samples.com))
    np.testing.assert_allclose(samples.com[-1], poses[-1, :2], atol=2e-3)
    assert (
        np.max(np.abs(samples.com - samples.zmp)) <= com.abs_deviation_bound() * math.sqrt(2) + 1e-9
    )


@pytest.mark.parametrize(
    ("theta", "first_swing"), [(1.0, Side.RIGHT), (-1.0, Side.LEFT), (0.0, Side.RIGHT)]
)
def test_first_swing_foot_is_on_the_side_the_path_bends_to(theta: float, first_swing: Side) -> None:
    uni, poses, plan = _plan(theta)
    assert plan.initial_swing.side is first_swing
    assert first_support_side(uni) is first_swing.other
    if theta != 0.0:
        assert math.copysign(1.0, poses[3, 1]) == float(first_swing)


def test_kinematic_violations_raise_planning_errors() -> None:
    uni = EvasionUnicycle(-0.04, 0.2, math.pi / 2)
    common = {"origin": (0, 0, 0), "path_length": 0.5, "step_width": 0.1, "timing": PARAMS.timing}
    with pytest.raises(PlanningError, match="max_step_length"):
        plan_evasion_footsteps(uni, step_size=0.1, limits=KinematicLimits(0.08, 0.6), **common)
    with pytest.raises(PlanningError, match="max_turn_per_step"):
        plan_evasion_footsteps(uni, step_size=0.08, limits=KinematicLimits(0.08, 0.3), **common)
    with pytest.raises(PlanningError, match="feet would cross"):
        plan_evasion_footsteps(
            uni, step_size=0.08, limits=KinematicLimits(0.08, 0.6, 0.2), **common
        )


def test_parameters_refuse_infeasible_step_sizes_and_turns() -> None:
    with pytest.raises(ParameterError, match="max_step_length"):
        dataclasses.replace(PARAMS, step_size=0.1)
    with pytest.raises(ParameterError, match="max_turn_per_step"):
        dataclasses.replace(PARAMS, k=0.3)  # 0.3 * 2 s = 0.6 rad > 0.524 rad
