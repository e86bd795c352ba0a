"""The IK QP assembled in place (coexistence.control.ik_problem) against mink.build_ik, the
independent reference: the same H, c, limits and couplings on random configurations and
targets, small and large rotation errors, every kind of task."""

from __future__ import annotations

from dataclasses import replace
from functools import cache

import mink
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coexistence.control import KinematicController
from coexistence.control.ik_problem import IkProblem
from coexistence.control.references import HandTarget, HandTargets
from coexistence.errors import ParameterError
from coexistence.gait.swing import FootPose
from coexistence.robots import fullbody_names, get_fullbody

DT = 0.01


@cache
def controller(name: str) -> KinematicController:
    return KinematicController(get_fullbody(name))


def _tasks(ctl: KinematicController, reference, hands: bool) -> list[mink.Task]:
    """Set every task's target from ``reference`` (as a step does) and list them."""
    ctl.left_foot.update(reference.left_foot)
    ctl.right_foot.update(reference.right_foot)
    ctl.com.update(reference, DT)
    ctl.torso.update(reference)
    ctl.gaze.update(reference)
    tasks = [ctl.left_foot.task, ctl.right_foot.task, ctl.com.task, ctl.torso.task,
             ctl.posture.task, ctl.gaze.task]  # fmt: skip
    if hands:
        reaching = (
            ctl.left_hand.update(reference.hands.left),
            ctl.right_hand.update(reference.hands.right),
        )
        tasks += [ctl.left_hand, ctl.right_hand]
    else:
        reaching = (False, False)
    ctl.posture.update(reference, gaze_active=True, reaching=reaching)
    return tasks


@settings(max_examples=40, deadline=None)
@given(
    name=st.sampled_from(fullbody_names()),
    seed=st.integers(0, 2**31 - 1),
    yaw=st.floats(-3.1, 3.1),
    tilt=st.floats(0.0, 0.5),
    hands=st.booleans(),
)
def test_the_assembled_qp_is_minks(name, seed, yaw, tilt, hands) -> None:
    """H, c (to 1e-12 of their size), the bounds and the couplings of mink's problem, for a
    perturbed configuration (joints, base orientation) and targets with a large sole yaw
    error (up to 3.1 rad) and a tilted torso."""
    ctl = controller(name)
    rng = np.random.default_rng(seed)
    m = ctl.model
    q = ctl.rest_q.copy()
    q[7:] += rng.uniform(-0.3, 0.3, m.nq - 7)
    q[7:] = np.clip(q[7:], m.jnt_range[1:, 0], m.jnt_range[1:, 1])  # within limits
    axis = rng.normal(size=3)
    half = 0.5 * tilt
    q[3:7] = [np.cos(half), *(np.sin(half) * axis / np.linalg.norm(axis))]
    ctl.configuration.update(q)
    ref = ctl.standing_reference()
    reference = replace(
        ref,
        com=ref.com + rng.uniform(-0.05, 0.05, 3),
        right_foot=FootPose(ref.right_foot.position + rng.uniform(-0.05, 0.05, 3), yaw),
        left_foot=FootPose(ref.left_foot.position, float(rng.uniform(-0.01, 0.01))),
        head_target=ref.com + np.array([2.0, *rng.uniform(-1.0, 1.0, 2)]),
        torso_yaw=float(rng.uniform(-1.0, 1.0)),
        hands=HandTargets(
            HandTarget(ref.com + rng.uniform(-0.3, 0.3, 3)),
            HandTarget(ref.com + rng.uniform(-0.3, 0.3, 3), cost=20.0),
        ),
    )
    tasks = _tasks(ctl, reference, hands)
    expected = mink.build_ik(ctl.configuration, tasks, DT, damping=ctl.weights.damping,
                             limits=ctl.limits, constraints=ctl.constraints)  # fmt: skip
    problem = IkProblem(m, limit_margin=ctl.weights.limit_margin, couplings=ctl.constraints)
    h, c = problem.objective(ctl.configuration, tasks, ctl.weights.damping)
    np.testing.assert_allclose(h, expected.P, rtol=0, atol=1e-12 * np.abs(expected.P).max())
    np.testing.assert_allclose(c, expected.q, rtol=0, atol=1e-12 * np.abs(expected.q).max())
    lower, upper = problem.bounds(ctl.configuration.data.qpos)
    limit = ctl.limits[0]
    n = len(limit.indices)
    np.testing.assert_allclose(upper[limit.indices], expected.h[:n], rtol=0, atol=1e-15)
    np.testing.assert_allclose(lower[limit.indices], -expected.h[n:], rtol=0, atol=1e-15)
    free = np.setdiff1d(np.arange(m.nv), limit.indices)
    assert np.all(upper[free] == 1e30) and np.all(lower[free] == -1e30)
    a, b = problem.equalities(ctl.configuration)
    if ctl.constraints:
        np.testing.assert_array_equal(a, expected.A)
        np.testing.assert_array_equal(b, expected.b)
    else:
        assert a.shape == (0, m.nv) and expected.A is None


@pytest.mark.parametrize("name", fullbody_names())
def test_a_solve_meets_its_bounds_and_couplings(name) -> None:
    """A target far out of reach drives joints onto their limits: the solution stays within
    the bounds, keeps the couplings, and its cost is mink's optimum's (qpsolvers' DAQP)."""
    ctl = controller(name)
    ctl.configuration.update(ctl.rest_q)
    ref = ctl.standing_reference()
    reference = replace(ref, com=ref.com + np.array([0.3, 0.2, -0.25]))
    tasks = _tasks(ctl, reference, hands=False)
    problem = IkProblem(ctl.model, limit_margin=ctl.weights.limit_margin,
                        couplings=ctl.constraints)  # fmt: skip
    x = problem.solve(ctl.configuration, tasks, ctl.weights.damping)
    assert x is not None
    lower, upper = problem.bounds(ctl.configuration.data.qpos)
    assert np.all(x <= upper + 1e-12) and np.all(x >= lower - 1e-12)
    assert np.sum(np.isclose(x, upper, atol=1e-9) | np.isclose(x, lower, atol=1e-9)) >= 1
    a, b = problem.equalities(ctl.configuration)
    np.testing.assert_allclose(a @ x, b, atol=1e-12)
    expected = mink.build_ik(ctl.configuration, tasks, DT, damping=ctl.weights.damping,
                             limits=ctl.limits, constraints=ctl.constraints)  # fmt: skip
    v = mink.solve_ik(ctl.configuration, tasks, DT, "daqp", damping=ctl.weights.damping,
                      limits=ctl.limits, constraints=ctl.constraints)  # fmt: skip

    def cost(y):
        return 0.5 * y @ expected.P @ y + expected.q @ y

    assert cost(x) == pytest.approx(cost(v * DT), rel=1e-10)


def test_an_unsupported_frame_type_is_refused() -> None:
    ctl = controller("nao")
    problem = IkProblem(ctl.model, limit_margin=0.0)
    task = mink.FrameTask(ctl.robot.torso_body, "body", position_cost=1.0, orientation_cost=1.0)
    task.set_target(mink.SE3.identity())
    task.frame_type = "geom"
    with pytest.raises(ParameterError, match="geom"):
        problem.objective(ctl.configuration, [task], 0.0)


class _PostureRows(mink.PostureTask):
    """A posture task the assembly does not know (its own residual: nv rows)."""


@pytest.mark.parametrize("name", fullbody_names())
def test_tasks_of_other_kinds_use_their_own_rows(name) -> None:
    """Tasks the assembly has no kernel for add their own residual rows, however many: two
    nv-row posture tasks on top of the others (more rows than the initial buffer)."""
    ctl = controller(name)
    ctl.configuration.update(ctl.rest_q)
    ref = ctl.standing_reference()
    tasks = _tasks(ctl, replace(ref, com=ref.com + np.array([0.02, 0.0, -0.01])), hands=False)
    extra = []
    for cost in (0.5, 2.0):
        task = _PostureRows(ctl.model, cost=cost)
        task.set_target(ctl.rest_q + 0.01)
        extra.append(task)
    every = tasks + extra
    problem = IkProblem(ctl.model, limit_margin=ctl.weights.limit_margin)
    h, c = problem.objective(ctl.configuration, every, ctl.weights.damping)
    expected = mink.build_ik(ctl.configuration, every, DT, damping=ctl.weights.damping,
                             limits=ctl.limits, constraints=ctl.constraints)  # fmt: skip
    np.testing.assert_allclose(h, expected.P, rtol=0, atol=1e-12 * np.abs(expected.P).max())
    np.testing.assert_allclose(c, expected.q, rtol=0, atol=1e-12 * np.abs(expected.q).max())
