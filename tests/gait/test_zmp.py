"""Reference ZMP of a plan: inside the support polygon at every sample (sec. 3.2)."""

import numpy as np
import pytest
from hypothesis import given

from coexistence.errors import ParameterError
from coexistence.gait.footsteps import (
    FootstepPlan,
    PhaseKind,
    Side,
    plan_along_poses,
    straight_walk_poses,
)
from coexistence.gait.support import signed_distance, support_polygon
from coexistence.gait.timing import FootGeometry, GaitTiming
from coexistence.gait.zmp import PiecewiseLinearZmp, zmp_from_plan

from .plans import random_plans

FOOT = FootGeometry(length=0.16, width=0.088)


@given(random_plans(max_steps=30))
def test_zmp_inside_support_polygon_at_every_sample(plan: FootstepPlan) -> None:
    zmp = zmp_from_plan(plan, settle_time=0.5)
    t = np.linspace(plan.start_time - 0.5, plan.end_time + 1.0, 1500)
    z = zmp.evaluate(t)
    for ti, zi in zip(t, z, strict=True):
        phase = plan.phase_at(float(ti))
        assert signed_distance(zi, support_polygon(phase, FOOT)) >= -1e-9
        if phase.kind is PhaseKind.SINGLE_SUPPORT:
            np.testing.assert_allclose(zi, phase.support[0].position, atol=1e-12)


@given(random_plans(max_steps=10))
def test_zmp_ends_at_rest_between_the_last_feet(plan: FootstepPlan) -> None:
    zmp = zmp_from_plan(plan)
    last = 0.5 * (plan.foot(plan.n_steps - 1).position + plan.foot(plan.n_steps).position)
    np.testing.assert_allclose(zmp.evaluate(plan.end_time + 10.0), last, atol=1e-12)
    np.testing.assert_allclose(zmp.velocity(plan.end_time + 10.0), 0.0)


def test_velocity_is_the_segment_slope() -> None:
    zmp = PiecewiseLinearZmp(np.array([0.0, 1.0, 3.0]), np.array([[0, 0], [1, 2], [1, 0]]))
    np.testing.assert_allclose(
        zmp.velocity([-1.0, 0.5, 2.0, 5.0]), [[0, 0], [1, 2], [0, -1], [0, 0]]
    )


def test_settle_time_must_be_non_negative() -> None:
    plan = plan_along_poses(
        straight_walk_poses(2, 0.1),
        first_support=Side.LEFT,
        step_width=0.1,
        timing=GaitTiming(0.3, 0.1),
    )
    with pytest.raises(ParameterError, match="settle_time"):
        zmp_from_plan(plan, settle_time=-1.0)
