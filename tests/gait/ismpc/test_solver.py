"""The fast solver path against the dense qpsolvers reference on random states/references."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from coexistence.gait.ismpc import Formulation, IsMpc, SolverChoice, TailKind
from coexistence.gait.ismpc.qp import assemble_qp
from coexistence.gait.ismpc.reference_solver import solve_dense
from coexistence.gait.lipm import LipState, propagate
from coexistence.gait.locomotion import VelocityReference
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
        np.testing.assert_allclose(result.x, x_ref, atol=1e-6)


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
