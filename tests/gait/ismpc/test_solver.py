"""The fast solver path against the dense qpsolvers reference on random states/references."""

from __future__ import annotations

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from coexistence.gait.footsteps import Footstep, Side
from coexistence.gait.ismpc import Formulation, IsMpc, SolverChoice, TailKind
from coexistence.gait.ismpc.assembly import assemble_qp
from coexistence.gait.ismpc.reference_solver import solve_dense
from coexistence.gait.ismpc.solver import SolvePath
from coexistence.gait.lipm import LipState, propagate
from coexistence.gait.locomotion import VelocityReference
from coexistence.robots.jvrc1 import HRP4_MPC
from coexistence.robots.nao import NAO_MPC
from tests.gait.ismpc.walking import constant, walk

# one walked generator per formulation, reused across examples so the caches are exercised
_GENERATORS: dict[tuple[Formulation, TailKind], IsMpc] = {}


def _generator(formulation: Formulation, tail: TailKind) -> IsMpc:
    key = (formulation, tail)
    if key not in _GENERATORS:
        params = NAO_MPC.replace(formulation=formulation, tail=tail)
        _GENERATORS[key] = walk(params, constant(vx=0.1, omega=0.1), 3.0, check=False).generator
    return _GENERATORS[key]


@settings(max_examples=30, deadline=None)
@example(  # the reference 6.6e-7 infeasible (DAQP's tolerance), 6.6e-5 from the optimum
    formulation=Formulation.STANDARD,
    tail=TailKind.TRUNCATED,
    offset=50,
    dcom=(0.0, 0.009765625),
    dvel=(0.03125, 0.0390625),
    vx=0.0,
    vy=0.0,
    omega=0.1875,
)
@given(
    formulation=st.sampled_from(list(Formulation)),
    tail=st.sampled_from(list(TailKind)),
    offset=st.integers(0, 59),
    dcom=st.tuples(st.floats(-0.01, 0.01), st.floats(-0.01, 0.01)),
    dvel=st.tuples(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05)),
    vx=st.floats(-0.1, 0.15),
    vy=st.floats(-0.05, 0.05),
    omega=st.floats(-0.3, 0.3),
)
def test_fast_path_matches_dense_reference(formulation, tail, offset, dcom, dvel, vx, vy, omega):
    gen = _generator(formulation, tail)
    n = gen.sample_at(3.0) - 61 + offset  # footsteps are frozen up to the walk's end
    sol = gen.last_solution
    assert sol is not None
    k = min(max(n - sol.sample, 0), gen.parameters.n_samples - 1)
    com = sol.com_plan[k] + np.array(dcom)
    zmp = sol.zmp_plan[k]
    vel = np.array([0.1, 0.0]) + np.array(dvel)
    state = LipState(com, vel, zmp)
    ref = VelocityReference(vx, vy, omega)
    inp, _, key = gen.stage_input(n, state, ref)
    result, layout = gen._fast.solve(key, inp)
    qp = assemble_qp(gen.parameters, gen.prediction, inp, gen._row)
    x_ref = solve_dense(qp)
    assert (result.x is None) == (x_ref is None)
    if x_ref is not None:
        assert result.x is not None and layout == qp.layout
        assert _violation(qp, result.x) <= 1e-9  # the fast path is feasible
        if _violation(qp, x_ref) <= 1e-9:  # an exact reference: the same (unique) optimum
            np.testing.assert_allclose(result.x, x_ref, atol=1e-6)
        else:  # DAQP's own tolerance (~1e-6) left the reference slightly infeasible, so its
            # point is not the optimum (found: 6.6e-7 infeasible, 6.6e-5 away); the fast
            # solution must then cost no more than that relaxed point, up to round-off
            assert _cost(qp, result.x) <= _cost(qp, x_ref) + 1e-7 * (1.0 + abs(_cost(qp, x_ref)))


def _cost(qp, x) -> float:
    return float(0.5 * x @ qp.hessian @ x + qp.linear @ x)


def _violation(qp, x) -> float:
    """Largest bound violation of ``x`` (0 when feasible)."""
    a = qp.matrix @ x
    return float(max(np.max(qp.lower - a, initial=0.0), np.max(a - qp.upper, initial=0.0)))


def test_reference_generator_solves_a_first_cycle():
    gen = IsMpc.standing(NAO_MPC, solver=SolverChoice.REFERENCE)
    out = gen.step(0.0, LipState.at_rest([0.0, 0.0]), VelocityReference(0.1))
    assert out.status.name == "OK"


def test_affine_active_set_path_serves_the_steady_walk_exactly():
    """After the first gait periods most cycles are one matrix-vector product on the cached
    active set (solver._AffineSolution); each such solution is the dense optimum."""
    params = NAO_MPC.replace(tail=TailKind.ANTICIPATIVE)
    ref = VelocityReference(0.1, 0.03, 0.1)
    gen = IsMpc.standing(params)
    state = LipState.at_rest([0.0, 0.0])
    affine = 0
    for k in range(360):
        hits = gen._fast.cached_solves
        out = gen.step(k * params.delta, state, ref)
        state = propagate(state, params.lip, out.zmp_velocity, params.delta)
        sol = gen.last_solution
        if k >= 300:  # the last 0.6 s: every cycle against the dense reference
            affine += gen._fast.cached_solves - hits
            assert sol is not None and sol.sample == k
            qp = assemble_qp(params, gen.prediction, sol.stage_input, gen._row)
            x_ref = solve_dense(qp)
            assert x_ref is not None
            np.testing.assert_allclose(sol.x, x_ref, atol=1e-6)
    assert affine >= 30


def test_analytic_data_map_matches_the_bound_and_cost_code():
    """FastSolver.data_map (written out from eq. 3.12-3.15) against _data on the same
    StageInput rebuilt from random theta (the generator's construction, _probe)."""
    gen = _generator(Formulation.TWO_STAGE, TailKind.ANTICIPATIVE)
    fast = gen._fast
    rng = np.random.default_rng(3)
    n0 = gen.sample_at(3.0) - 61
    for offset in range(0, 60, 7):
        n = n0 + offset
        sol = gen.last_solution
        state = LipState(sol.com_plan[0], np.array([0.1, 0.02]), sol.zmp_plan[0])
        inp, _, key = gen.stage_input(n, state, VelocityReference(0.08, 0.02, 0.15))
        space = fast._workspace(2 * key + (1 if inp.free_sides[0] > 0 else 0), inp)
        qm, q0, bl, l0, bu, u0 = fast.data_map(space, inp)
        for _ in range(3):
            theta = rng.normal(size=qm.shape[1])
            q, lo, up = (v.copy() for v in fast._data(space, fast._probe(inp, theta)))
            np.testing.assert_allclose(qm @ theta + q0, q, atol=1e-9)
            np.testing.assert_allclose(bl @ theta + l0, lo, atol=1e-12)
            np.testing.assert_allclose(bu @ theta + u0, up, atol=1e-12)


def _noisy_walk_against_dense(params, reference, duration, seed):
    """Closed loop on the LIP with measurement noise (0.2 mm CoM, 2 mm/s, 0.1 mm ZMP); every
    cycle's fast solution against the dense reference QP solved independently."""
    rng = np.random.default_rng(seed)
    gen = IsMpc.standing(params)
    state = LipState.at_rest([0.0, 0.0])
    paths = set()
    for k in range(round(duration / params.delta)):
        t = k * params.delta
        measured = LipState(
            state.com + rng.normal(0.0, 2e-4, 2),
            state.com_velocity + rng.normal(0.0, 2e-3, 2),
            state.zmp + rng.normal(0.0, 1e-4, 2),
        )
        out = gen.step(t, measured, reference(t))
        paths.add(gen._fast.last_path)
        sol = gen.last_solution
        assert sol is not None and sol.sample == k, (t, gen.last_error)
        qp = assemble_qp(params, gen.prediction, sol.stage_input, gen._row)
        x_ref = solve_dense(qp)
        assert x_ref is not None
        np.testing.assert_allclose(sol.x, x_ref, atol=1e-6)
        state = propagate(state, params.lip, out.zmp_velocity, params.delta)
    return paths


def test_every_path_is_exact_with_noise_and_a_varying_turning_rate():
    """NAO set: noise and a sinusoidal turning rate (the yaws change every cycle, so
    workspaces are rebuilt and the shifted/repaired and DAQP paths run)."""

    def reference(t: float) -> VelocityReference:
        return VelocityReference(0.1, 0.0, 0.3 * np.sin(2.0 * t))

    paths = _noisy_walk_against_dense(NAO_MPC, reference, 2.5, seed=5)
    assert SolvePath.SHIFTED in paths


def test_hrp4_set_is_exact_with_noise_and_velocity_steps():
    """HRP-4 set (N = 100): noise, a velocity step and a turning rate beyond theta_max."""

    def reference(t: float) -> VelocityReference:
        return VelocityReference(0.2, 0.0, 0.0) if t < 0.8 else VelocityReference(0.3, 0.0, 0.6)

    paths = _noisy_walk_against_dense(HRP4_MPC, reference, 1.4, seed=6)
    assert SolvePath.SHIFTED in paths


@settings(max_examples=40, deadline=None)
@given(
    formulation=st.sampled_from([Formulation.TWO_STAGE, Formulation.STANDARD]),
    tail=st.sampled_from(list(TailKind)),
    offset=st.integers(0, 59),
    dcom=st.tuples(st.floats(-0.02, 0.02), st.floats(-0.02, 0.02)),
    vel=st.tuples(st.floats(-0.2, 0.2), st.floats(-0.1, 0.1)),
    vx=st.floats(-0.1, 0.15),
    vy=st.floats(-0.05, 0.05),
    omega=st.floats(-0.4, 0.4),
    planes=st.integers(0, 2),
    ahead=st.floats(0.0, 0.05),
)
def test_compiled_cycle_data_matches_the_bound_and_cost_code(
    formulation, tail, offset, dcom, vel, vx, vy, omega, planes, ahead
):
    """The compiled f and bounds (cycle_data_kernel) against FastSolver._data and T^T q, on
    stage inputs of every phase offset with extra half-planes (eq. 5.14) and from rest (the
    initial stance's widened box), side by side and with one foot ``ahead`` (m; lengthened)."""
    from coexistence.gait.ismpc.problem import half_plane

    gen = _generator(formulation, tail)
    fast = gen._fast
    n = gen.sample_at(3.0) - 61 + offset
    sol = gen.last_solution
    assert sol is not None
    k = min(max(n - sol.sample, 0), gen.parameters.n_samples - 1)
    state = LipState(sol.com_plan[k] + np.array(dcom), np.array(vel), sol.zmp_plan[k])
    hps = [
        half_plane(j, (np.cos(j + omega), np.sin(j + omega)), (0.3 * j, -0.2))
        for j in range(planes)
    ]
    cases = [gen.stage_input(n, state, VelocityReference(vx, vy, omega), half_planes=hps)]
    standing = IsMpc.standing(gen.parameters)
    cases.append(
        standing.stage_input(0, LipState.at_rest([0.01, -0.02]), VelocityReference(vx, vy, omega))
    )
    half = 0.5 * NAO_MPC.lateral_distance
    offset_stance = IsMpc(
        gen.parameters,
        initial_swing=Footstep(ahead, half, 0.1, Side.LEFT),
        initial_support=Footstep(0.0, -half, 0.1, Side.RIGHT),
    )
    rest = LipState.at_rest([0.5 * ahead + 0.01, 0.0])
    cases.append(offset_stance.stage_input(0, rest, VelocityReference(vx, vy, omega)))
    solvers = (fast, standing._fast, offset_stance._fast)
    for solver, (inp, _, key) in zip(solvers, cases, strict=True):
        space = solver._workspace(2 * key + (1 if inp.free_sides[0] > 0 else 0), inp)
        q, lo, up = (v.copy() for v in solver._data(space, inp))
        f, lo_c, up_c = solver._compiled_data(space, inp)
        np.testing.assert_allclose(f, space.transform.linear(q), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(lo_c, lo, rtol=0.0, atol=1e-14)
        np.testing.assert_allclose(up_c, up, rtol=0.0, atol=1e-14)


@settings(max_examples=30, deadline=None)
@given(
    formulation=st.sampled_from([Formulation.TWO_STAGE, Formulation.STANDARD]),
    offset=st.integers(0, 59),
    omega=st.floats(-0.4, 0.4),
    planes=st.integers(0, 3),
)
def test_compiled_other_rows_match_the_dense_constraint_rows(formulation, offset, omega, planes):
    """The compiled rows of M other than the ZMP rows (kinematic, stability, half-planes)
    against constraints.py's dense rows times T (the dense QP's matrix in LDP form)."""
    from coexistence.gait.ismpc.constraints import (
        half_plane_rows,
        kinematic_matrix,
        stability_matrix,
    )
    from coexistence.gait.ismpc.problem import half_plane

    gen = _generator(formulation, TailKind.TRUNCATED)
    fast = gen._fast
    n = gen.sample_at(3.0) - 61 + offset
    sol = gen.last_solution
    assert sol is not None
    state = LipState(sol.com_plan[0], np.array([0.1, 0.0]), sol.zmp_plan[0])
    m_free = gen.stage_input(n, state, VelocityReference(0.1, 0.0, omega))[0].structure.n_free
    hps = [
        half_plane(j % m_free, (np.cos(3 * j + omega), np.sin(3 * j + omega)), (0.1, 0.0))
        for j in range(planes)
    ]
    inp, _, key = gen.stage_input(n, state, VelocityReference(0.1, 0.0, omega), half_planes=hps)
    space = fast._workspace(2 * key + (1 if inp.free_sides[0] > 0 else 0), inp)
    _, other = fast._kernel_rows(space, inp)
    layout = space.layout
    dense = [kinematic_matrix(layout, inp)]
    if formulation is not Formulation.STANDARD:
        dense.append(stability_matrix(layout, gen._row))
    dense.append(half_plane_rows(layout, inp.half_planes)[0])
    expected = space.transform.right(np.vstack(dense))
    np.testing.assert_allclose(other, expected, rtol=0.0, atol=1e-12)


@settings(max_examples=20, deadline=None)
@given(offset=st.integers(0, 59), seed=st.integers(0, 2**16))
def test_compiled_change_of_variables_matches_the_block_products(offset, seed):
    """x = T v by the compiled kernel against the dense block-diagonal T (every pattern)."""
    import scipy.linalg

    gen = _generator(Formulation.TWO_STAGE, TailKind.TRUNCATED)
    n = gen.sample_at(3.0) - 61 + offset
    sol = gen.last_solution
    assert sol is not None
    state = LipState(sol.com_plan[0], np.array([0.1, 0.0]), sol.zmp_plan[0])
    inp, _, _ = gen.stage_input(n, state, VelocityReference(0.1))
    tr, _ = gen._fast._transform_for(inp.structure)
    dense = scipy.linalg.block_diag(*(t for _, t in tr.blocks))
    v = np.random.default_rng(seed).normal(size=tr.layout.size)
    np.testing.assert_allclose(tr.to_x(v), dense @ v, rtol=1e-12, atol=1e-12)


def _offset_stance(ahead: float, yaw: float = 0.0) -> tuple[Footstep, Footstep]:
    """NAO's feet side by side at ell, the left one ``ahead`` (m) of the right along ``yaw``
    (the right one at the origin's lateral offset)."""
    half = 0.5 * NAO_MPC.lateral_distance
    c, s = np.cos(yaw), np.sin(yaw)
    return (
        Footstep(ahead * c - half * s, ahead * s + half * c, yaw, Side.LEFT),
        Footstep(half * s, -half * c, yaw, Side.RIGHT),
    )


def test_a_walk_restarts_from_a_stance_with_one_foot_ahead():
    """An emergency stop can leave one foot ahead of the other with the CoM at rest over it:
    the right foot (the first support) 2.9 cm ahead of the left, the CoM 1.7 cm ahead of the
    stance's centre, over the right foot (a stop of the sensor_faults campaign). With the
    initial stance's box only widened it was infeasible (the recovery ladder widened it to the
    sole); lengthened by half the offset it is feasible, and the fast path's plan is the dense
    QP's."""
    left, right = _offset_stance(-0.029)
    for ahead_of_centre in (0.017, 0.02):
        com = [-0.5 * 0.029 + ahead_of_centre, 0.0]
        for solver in (SolverChoice.FAST, SolverChoice.REFERENCE):
            gen = IsMpc(NAO_MPC, initial_swing=left, initial_support=right, solver=solver)
            sol = gen.plan(0, LipState.at_rest(com), VelocityReference(0.1, 0.0, 0.0))
            assert sol is not None, (ahead_of_centre, solver)
            qp = assemble_qp(NAO_MPC, gen.prediction, sol.stage_input, gen._row)
            np.testing.assert_allclose(sol.x, solve_dense(qp), atol=1e-6)


@settings(max_examples=60, deadline=None)
@given(ahead=st.floats(-0.12, 0.12), yaw=st.floats(-3.2, 3.2))
def test_the_lengthened_stance_box_stays_on_the_soles(ahead, yaw):
    """Every corner of the initial stance's ZMP box lies on one of the two soles (rectangles
    of the robot's foot about each foot), whatever the feet's offset and yaw."""
    left, right = _offset_stance(ahead, yaw)
    gen = IsMpc(NAO_MPC, initial_swing=left, initial_support=right)
    inp = gen.stage_input(0, LipState.at_rest([0.0, 0.0]), VelocityReference())[0]
    hx = 0.5 * NAO_MPC.zmp_box_x + inp.stance_half_length
    hy = 0.5 * NAO_MPC.zmp_box_y + inp.stance_half_width
    assert inp.stance_half_length <= 0.5 * abs(ahead) + 1e-12
    centre = 0.5 * np.array([left.x + right.x, left.y + right.y])
    c, s = np.cos(yaw), np.sin(yaw)
    foot = NAO_MPC.foot
    for sx, sy in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        corner = centre + np.array([c * sx * hx - s * sy * hy, s * sx * hx + c * sy * hy])
        on_a_sole = False
        for f in (left, right):
            d = corner - np.array([f.x, f.y])
            local = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
            if abs(local[0]) <= 0.5 * foot.length + 1e-9 and abs(local[1]) <= 0.5 * foot.width:
                on_a_sole = True
        assert on_a_sole, (ahead, yaw, corner)
