"""Closed-loop reduced-model walks of the IS-MPC generator (thesis sec. 3.3, Fig. 7.11)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coexistence.gait.ismpc import IsMpc, MpcParameters, SolverChoice, TailKind
from coexistence.gait.lipm import LipState, propagate
from coexistence.gait.locomotion import SolveStatus, VelocityReference
from coexistence.robots.jvrc1 import HRP4_MPC
from coexistence.robots.nao import NAO_MPC
from tests.gait.ismpc.walking import constant, walk

NAO = NAO_MPC


def test_straight_walk_tracks_the_velocity():
    rec = walk(NAO, constant(vx=0.1), 8.0)
    com = np.array(rec.com)
    mean_vx = (com[-1, 0] - com[300, 0]) / (rec.times[-1] - rec.times[300])
    assert mean_vx == pytest.approx(0.1, abs=0.01)
    assert np.max(np.abs(com[:, 1])) < 0.1


def test_turning_heading_rate_matches_omega():
    rec = walk(NAO, constant(vx=0.1, omega=0.2), 8.0)
    feet = rec.footsteps
    gen = rec.generator
    ts = NAO.step_duration
    yaws = np.unwrap([f.yaw for f in feet[2:]])
    rate = (yaws[-1] - yaws[0]) / (ts * (len(yaws) - 1))
    assert rate == pytest.approx(0.2, rel=1e-6)
    assert gen.last_solution is not None


def test_velocity_steps_sideways_and_backwards():
    schedule = [
        (0.0, VelocityReference(0.1, 0.0, 0.0)),
        (2.0, VelocityReference(0.0, 0.05, 0.0)),
        (4.0, VelocityReference(-0.08, 0.0, 0.0)),
        (6.0, VelocityReference(0.05, -0.05, -0.2)),
        (8.0, VelocityReference(0.0, 0.0, 0.0)),
    ]

    def reference(t: float) -> VelocityReference:
        return [r for start, r in schedule if t >= start][-1]

    rec = walk(NAO, reference, 10.0)  # checks every sample (see walking.py)
    com = np.array(rec.com)
    k = {t: round(t / NAO.delta) for t in (2.0, 4.0, 6.0)}
    # backwards is tracked; sideways keeps every invariant but is tracked weakly with the
    # thesis weights (the lateral sway term of eq. 3.12 dominates, docs/ismpc.md)
    assert com[k[6.0], 0] - com[k[4.0], 0] == pytest.approx(-0.16, abs=0.04)
    final = rec.final_state
    assert final is not None and np.linalg.norm(final.com_velocity) < 0.1


def _mean_velocity(rec, t0: float = 2.0) -> np.ndarray:
    """Mean CoM velocity (m/s, world) from ``t0`` to the end of the walk."""
    com, times = np.array(rec.com), np.array(rec.times)
    k = int(np.searchsorted(times, t0))
    return (com[-1] - com[k]) / (times[-1] - times[k])


@pytest.mark.parametrize(
    ("vx", "vy"), [(0.0, 0.05), (0.0, -0.05), (0.05, 0.05), (0.05, -0.05), (-0.08, 0.0)]
)
def test_bug_sideways_reference_stepped_in_place_at_minimum_width(vx: float, vy: float):
    """Regression: with v_y = 0.05 m/s the robot stepped in place, every footstep at the
    minimum width ell - y_f^max (eq. 3.12 alone prefers it, docs/ismpc.md "Sideways
    walking"); the footstep-displacement term (``footstep_weight``) makes it track. The walk
    checks the ZMP in the support polygon and the footstep feasibility at every sample."""
    rec = walk(NAO, constant(vx=vx, vy=vy), 8.0)
    v = _mean_velocity(rec)
    assert v[0] == pytest.approx(vx, abs=0.2 * max(abs(vx), abs(vy)))
    assert v[1] == pytest.approx(vy, abs=0.2 * max(abs(vx), abs(vy)))
    if vy > 0:  # the first left step goes outwards, not inwards to the minimum width
        assert rec.footsteps[2].y - rec.footsteps[1].y > NAO.lateral_distance


def test_turning_on_the_spot_stays_on_the_spot():
    rec = walk(NAO, constant(omega=0.3), 8.0)
    yaws = np.unwrap([f.yaw for f in rec.footsteps[2:]])
    rate = (yaws[-1] - yaws[0]) / (NAO.step_duration * (len(yaws) - 1))
    assert rate == pytest.approx(0.3, rel=1e-6)
    assert np.linalg.norm(_mean_velocity(rec)) < 0.01


def test_thesis_cost_alone_prefers_stepping_in_place_to_slow_sideways_walking():
    """The finding behind the bug (docs/ismpc.md): with k_y = 10 and no footstep term, eq.
    3.12 steps in place at minimum width for v_y = 0.05 m/s, and over the closed loop its
    realised cost is lower than that of the drifting walk the footstep term produces."""
    thesis = NAO.replace(footstep_weight=0.0)
    ref = VelocityReference(0.0, 0.05, 0.0)

    def realised_cost(params: MpcParameters) -> tuple[float, float]:
        gen = IsMpc.standing(params)
        state, cost = LipState.at_rest([0.0, 0.0]), 0.0
        for k in range(800):
            out = gen.step(k * params.delta, state, ref)
            state = propagate(state, params.lip, out.zmp_velocity, params.delta)
            if k >= 200:  # eq. 3.12 stage cost over 2-8 s
                zd, e = out.zmp_velocity, state.com_velocity - (ref.vx, ref.vy)
                cost += float(zd @ zd + params.k_x * e[0] ** 2 + params.k_y * e[1] ** 2)
        return cost, float(state.com[1])

    in_place, y_in_place = realised_cost(thesis)
    drifting, y_drifting = realised_cost(NAO)
    assert abs(y_in_place) < 0.02 and y_drifting > 0.3
    assert in_place < 0.8 * drifting


@pytest.mark.parametrize("tail", list(TailKind))
def test_every_tail_walks(tail: TailKind):
    walk(NAO.replace(tail=tail), constant(vx=0.1, omega=0.1), 4.0)


def test_hrp4_set_walks():
    walk(HRP4_MPC, constant(vx=0.2), 5.0)


def test_push_is_recovered_by_replanning_footsteps():
    calm = walk(NAO, constant(vx=0.0), 5.0)
    pushed = walk(NAO, constant(vx=0.0), 5.0, push=(2.05, (0.1, 0.0)))
    calm_x = [f.x for f in calm.footsteps]
    pushed_x = [f.x for f in pushed.footsteps]
    assert max(pushed_x) > max(calm_x) + 0.03  # the MPC stepped forward (Fig. 7.11)
    final = pushed.final_state  # sagittal motion stopped again (lateral sway is in-place stepping)
    assert final is not None and abs(final.com_velocity[0]) < 0.02


def test_fast_and_reference_solvers_walk_identically():
    fast = walk(NAO, constant(vx=0.1, omega=0.2), 1.5)
    ref = walk(NAO, constant(vx=0.1, omega=0.2), 1.5, solver=SolverChoice.REFERENCE)
    np.testing.assert_allclose(np.array(fast.com), np.array(ref.com), atol=1e-6)


def test_infeasible_push_falls_back_without_raising_without_the_ladder():
    gen = IsMpc.standing(NAO, recovery=None)
    state = LipState.at_rest([0.0, 0.0])
    out = gen.step(0.0, state, VelocityReference())
    assert out.status is SolveStatus.OK
    kicked = LipState(state.com, np.array([3.0, 0.0]), state.zmp)
    out = gen.step(NAO.delta, kicked, VelocityReference())
    assert out.status is SolveStatus.FALLBACK
    assert out.com_plan.shape == (NAO.n_samples, 2)
    fresh = IsMpc.standing(NAO, recovery=None)
    out = fresh.step(0.0, kicked, VelocityReference())
    assert out.status is SolveStatus.FAILED and np.all(out.zmp_velocity == 0.0)


def test_outputs_have_documented_shapes():
    gen = IsMpc.standing(NAO, yaw=math.pi / 4, x=1.0, y=-2.0)
    center = np.mean([[f.x, f.y] for f in gen.fixed_footsteps.values()], axis=0)
    state = LipState.at_rest(center)
    out = gen.step(0.0, state, VelocityReference(0.1))
    assert out.zmp_velocity.shape == (2,)
    assert out.com_plan.shape == (NAO.n_samples, 2) and out.zmp_plan.shape == (NAO.n_samples, 2)
    assert len(out.next_footsteps) >= 1
    for k in range(1, 40):
        out = gen.step(k * NAO.delta, state, VelocityReference(0.1))
    assert out.swing is not None and out.swing.touch_down == out.next_footsteps[0]


def test_periodic_tail_with_a_one_step_horizon_walks_from_rest():
    """Regression: with T_h = T_s the periodic tail repeated the horizon's lateral ZMP motion
    to the same side every step and the QP was infeasible from the first cycle (NAO set,
    T_h = 0.3 s); the tail now mirrors it (stability.mirrors_lateral_tail). walk() checks
    every sample (status OK, ZMP in the support polygon, feasibility, eq. 3.15)."""
    params = NAO.replace(horizon=0.3, initial_double_support=0.1)
    assert params.horizon == pytest.approx(params.step_duration)
    walk(params, constant(vx=0.1), 4.0)


@pytest.mark.parametrize("horizon", [0.5, 0.6])
def test_anticipative_tail_at_0_3_m_s_stays_feasible(horizon):
    """Regression: the anticipative tail conjectured 0.09 m steps (v_x T_s) beyond the 0.05 m
    footstep box, and at 0.3 m/s with T_h <= 0.6 s the QP became infeasible after the
    opening; with the conjectured steps clipped to the box every cycle solves."""
    params = NAO.replace(horizon=horizon, tail=TailKind.ANTICIPATIVE)
    rec = walk(params, constant(vx=0.3), 4.0)
    com = np.array(rec.com)
    assert com[-1, 0] > 0.4  # walks at the largest step the box allows (0.05 m / 0.3 s)
