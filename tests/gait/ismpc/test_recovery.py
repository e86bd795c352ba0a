"""The recovery ladder of infeasible IS-MPC cycles (:mod:`coexistence.gait.ismpc.recovery`),
on the reduced model: the NAO-class set stepping in place, its CoM velocity kicked at mid
single support (a push) by an amount that makes the plain QP infeasible."""

from __future__ import annotations

import itertools
import logging
import math

import numpy as np
import pytest

from coexistence.behaviors.emergency_stop import EmergencyStop
from coexistence.errors import ParameterError
from coexistence.gait.footsteps import PhaseKind
from coexistence.gait.ismpc import IsMpc
from coexistence.gait.ismpc.checks import feasibility_violation
from coexistence.gait.ismpc.recovery import RecoveryParameters, widened_qp
from coexistence.gait.ismpc.stability import stability_rows
from coexistence.gait.lipm import LipState, propagate
from coexistence.gait.locomotion import LocomotionOutput, SolveStatus, VelocityReference
from coexistence.robots.nao import NAO_MPC as NAO
from coexistence.sim.mpc_metrics import recovery_counts

PUSH_TIME = 2.2  # s, mid single support of the stepping in place
TOL = 1e-6


def _kicked(
    dv: tuple[float, float], *, recovery: RecoveryParameters | None, after: int
) -> tuple[IsMpc, list[LocomotionOutput], list[LipState]]:
    """Step in place, kick the CoM velocity by ``dv`` (m/s) at :data:`PUSH_TIME` and run
    ``after`` more cycles (the LIP propagated exactly with the first ZMP velocity)."""
    gen = IsMpc.standing(NAO, recovery=recovery)
    state = LipState.at_rest([0.0, 0.0])
    outs: list[LocomotionOutput] = []
    states: list[LipState] = []
    kick = round(PUSH_TIME / NAO.delta)
    for k in range(kick + after + 1):
        if k == kick:
            state = LipState(state.com, state.com_velocity + np.asarray(dv), state.zmp)
        out = gen.step(k * NAO.delta, state, VelocityReference())
        outs.append(out)
        states.append(state)
        state = propagate(state, NAO.lip, out.zmp_velocity, NAO.delta)
    return gen, outs, states


def _local(p: np.ndarray, foot) -> np.ndarray:
    """Points (n, 2) in ``foot``'s frame."""
    c, s = math.cos(foot.yaw), math.sin(foot.yaw)
    d = p - foot.position
    return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)


def _on_support(out: LocomotionOutput, t: float) -> np.ndarray:
    """The plan's ZMP samples (n, 2) before the touch-down ending the single support at ``t``,
    in the support foot's frame."""
    assert out.phase.kind is PhaseKind.SINGLE_SUPPORT
    times = t + NAO.delta * np.arange(1, len(out.zmp_plan) + 1)
    return _local(out.zmp_plan[times < out.phase.end - 1e-9], out.phase.support[0])


def _stability_residual(gen: IsMpc) -> float:
    """|eq. 3.15| of the last solution, from its own decision vector and state."""
    sol = gen.last_solution
    assert sol is not None
    p = gen.parameters
    row = np.broadcast_to(
        stability_rows(p.eta, p.delta, p.n_samples, p.tail, n_step=p.n_step), (2, p.n_samples)
    )
    z = sol.layout.zmp_velocities(sol.x)
    st = sol.stage_input.state
    rhs = st[:, 0] + st[:, 1] / p.eta - st[:, 2] - sol.stage_input.tail
    return float(np.abs(np.einsum("an,na->a", row, z) - rhs).max())


# ------------------------------------------------------------------------------ parameters
def test_widened_set_is_the_sole_and_the_reach() -> None:
    w = RecoveryParameters().widened(NAO)
    foot, ell, yf = NAO.foot, NAO.lateral_distance, NAO.feasibility_y
    assert w.zmp_box_x == pytest.approx(foot.length - 0.03)
    assert w.zmp_box_y == pytest.approx(foot.width - 0.03)
    assert w.feasibility_x == pytest.approx(1.5 * NAO.feasibility_x)
    inner, outer = min(ell - yf, foot.width + 0.02), ell + 3.0 * yf
    assert w.lateral_distance - w.feasibility_y == pytest.approx(inner)
    assert w.lateral_distance + w.feasibility_y == pytest.approx(outer)
    given = RecoveryParameters(sagittal_reach=0.09, lateral_reach=0.21).widened(NAO)
    assert given.feasibility_x == 0.09
    assert given.lateral_distance + given.feasibility_y == pytest.approx(0.21)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"fall_after": 0},
        {"fall_after": True},
        {"fall_after": 2.0},
        {"slack_weight": 0.0},
        {"sole_margin": -0.001},
        {"fall_slack": math.nan},
        {"fall_slack": -0.01},
    ],
)
def test_recovery_parameters_are_validated(kwargs: dict[str, object]) -> None:
    with pytest.raises(ParameterError):
        RecoveryParameters(**kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "kwargs", [{"sole_margin": 0.05}, {"lateral_reach": 0.13}, {"sagittal_reach": 0.01}]
)
def test_a_widened_set_that_does_not_widen_is_refused(kwargs: dict[str, float]) -> None:
    with pytest.raises(ParameterError):
        RecoveryParameters(**kwargs).widened(NAO)  # type: ignore[arg-type]


# ------------------------------------------------------------------------------ rungs
def test_a_push_the_plain_qp_cannot_take_is_solved_widened() -> None:
    """0.3 m/s from behind: the plain QP is infeasible at the push, the widened one is not;
    its ZMP stays in the sole (outside the nominal box) and eq. 3.15 holds."""
    kick = round(PUSH_TIME / NAO.delta)
    _, plain_outs, _ = _kicked((0.3, 0.0), recovery=None, after=0)
    assert plain_outs[kick].status is SolveStatus.FALLBACK
    gen, outs, _ = _kicked((0.3, 0.0), recovery=RecoveryParameters(), after=0)
    assert outs[kick].status is SolveStatus.OK
    ladder = gen.recovery
    assert ladder is not None and ladder.counts.widened_cycles == 1 and ladder.in_episode
    assert ladder.counts.unrecovered_cycles == 0 and not gen.fall_requested
    w = ladder.widened
    zmp = np.abs(_on_support(outs[kick], PUSH_TIME))
    assert zmp[:, 0].max() <= 0.5 * w.zmp_box_x + TOL
    assert zmp[:, 1].max() <= 0.5 * w.zmp_box_y + TOL
    assert zmp[:, 0].max() > 0.5 * NAO.zmp_box_x + 1e-3  # the widening was used
    assert _stability_residual(gen) < 1e-5
    steps = [gen.fixed_footsteps[j] for j in sorted(gen.fixed_footsteps)]
    nxt = outs[kick].next_footsteps[0]
    assert feasibility_violation(w, steps[-1], nxt) <= TOL


def test_a_larger_push_is_softened_and_its_slack_is_the_zmp_excess() -> None:
    """0.8 m/s: the widened QP is infeasible too; the softened plan's ZMP leaves the widened
    box by exactly its slack and no more."""
    kick = round(PUSH_TIME / NAO.delta)
    gen, outs, _ = _kicked((0.8, 0.0), recovery=RecoveryParameters(fall_slack=1.0), after=0)
    ladder = gen.recovery
    assert ladder is not None
    c = ladder.counts
    assert c.softened_cycles == 1 and c.widened_cycles == 0
    assert outs[kick].status is SolveStatus.FALLBACK and outs[kick].zmp_plan.shape == (60, 2)
    slack = c.max_slack_m
    assert slack > 1e-3
    sol = gen.last_solution
    assert sol is not None
    qp = widened_qp(NAO, ladder.widened, gen.prediction, sol.stage_input, gen._row)
    n = NAO.n_samples
    rows = qp.matrix[: 2 * n] @ sol.x
    excess = np.maximum(rows - qp.upper[: 2 * n], qp.lower[: 2 * n] - rows)
    assert max(excess[:n].max(), excess[n:].max()) == pytest.approx(slack, abs=TOL)
    zmp = np.abs(_on_support(outs[kick], PUSH_TIME))
    assert zmp[:, 0].max() <= 0.5 * ladder.widened.zmp_box_x + slack + TOL
    assert _stability_residual(gen) < 1e-5
    assert not gen.fall_requested  # fall_slack = 1 m


@pytest.mark.parametrize("k", [1, 3])
def test_the_fall_condition_is_raised_after_k_cycles_beyond_the_slack(k: int) -> None:
    """1.1 m/s: every cycle from the push on is softened (slack > 0 = fall_slack); the
    condition is raised at the K-th one, not before, and stays raised."""
    kick = round(PUSH_TIME / NAO.delta)
    rp = RecoveryParameters(fall_slack=0.0, fall_after=k)
    gen = IsMpc.standing(NAO, recovery=rp)
    state = LipState.at_rest([0.0, 0.0])
    raised = []
    for i in range(kick + 5):
        if i == kick:
            state = LipState(state.com, state.com_velocity + np.array([1.1, 0.0]), state.zmp)
        out = gen.step(i * NAO.delta, state, VelocityReference())
        raised.append(gen.fall_requested)
        state = propagate(state, NAO.lip, out.zmp_velocity, NAO.delta)
    ladder = gen.recovery
    assert ladder is not None and ladder.counts.softened_cycles == 5
    assert raised == [False] * (kick + k - 1) + [True] * (6 - k)
    assert ladder.counts.fall_requested_at_s == pytest.approx((kick + k - 1) * NAO.delta)
    assert EmergencyStop(gen).fall_requested


def test_a_slack_the_body_absorbs_does_not_raise_the_fall_condition() -> None:
    gen, _, _ = _kicked((1.1, 0.0), recovery=RecoveryParameters(fall_slack=1.0), after=10)
    ladder = gen.recovery
    assert ladder is not None and ladder.counts.softened_cycles >= 10
    assert not gen.fall_requested


def test_each_rung_is_logged_once_per_episode_and_capture_steps_are_counted(
    caplog: pytest.LogCaptureFixture,
) -> None:
    caplog.set_level(logging.INFO, logger="coexistence.gait.ismpc.recovery")
    gen, outs, _ = _kicked((0.57, 0.0), recovery=RecoveryParameters(), after=150)
    ladder = gen.recovery
    assert ladder is not None
    c = ladder.counts
    assert c.episodes == 1 and c.widened_cycles > 0 and c.softened_cycles > 0
    assert not ladder.in_episode and outs[-1].status is SolveStatus.OK  # back to nominal
    messages = [r.getMessage() for r in caplog.records]
    assert sum("re-solved with the ZMP box widened" in m for m in messages) == 1
    assert sum("even widened" in m for m in messages) == 1
    assert sum("back on the nominal QP" in m for m in messages) == 1
    # capture steps: the touched-down footsteps outside the nominal box, counted independently
    feet = [gen.fixed_footsteps[j] for j in sorted(gen.fixed_footsteps)]
    outside = sum(feasibility_violation(NAO, a, b) > TOL for a, b in itertools.pairwise(feet[1:]))
    assert c.capture_steps == outside >= 1
    assert sum("capture step" in m for m in messages) == outside
    statuses = [o.status for o in outs]
    assert statuses.count(SolveStatus.FALLBACK) == c.softened_cycles  # every one counted
    total = recovery_counts([EmergencyStop(gen), EmergencyStop(gen)])
    assert total is not None and total.softened_cycles == 2 * c.softened_cycles
    assert total.max_slack_m == c.max_slack_m


def test_a_feasible_walk_is_unchanged_by_the_ladder() -> None:
    """The fast path is untouched: the same walk with and without the ladder is identical."""

    def walk(recovery: RecoveryParameters | None) -> tuple[IsMpc, np.ndarray]:
        gen = IsMpc.standing(NAO, recovery=recovery)
        state = LipState.at_rest([0.0, 0.0])
        com = []
        for k in range(300):
            out = gen.step(k * NAO.delta, state, VelocityReference(0.1, 0.0, 0.1))
            state = propagate(state, NAO.lip, out.zmp_velocity, NAO.delta)
            com.append(state.com)
        return gen, np.array(com)

    with_ladder, a = walk(RecoveryParameters())
    _, b = walk(None)
    np.testing.assert_array_equal(a, b)
    ladder = with_ladder.recovery
    assert ladder is not None and ladder.counts.episodes == 0
    assert recovery_counts([EmergencyStop(with_ladder)]) == ladder.counts
    assert with_ladder.cycle_stats.share("recovery") == 0.0
