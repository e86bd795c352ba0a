"""The compiled active-set kernel against DAQP and against fresh Cholesky factorisations."""

from __future__ import annotations

import daqp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coexistence.gait.ismpc import active_set_kernel as kernel


def _ldp(seed: int, m: int, n: int, n_eq: int):
    """A random LDP (M (m, n), equality mask, f, lower, upper) with ``n_eq`` equalities."""
    rng = np.random.default_rng(seed)
    a = np.ascontiguousarray(rng.normal(size=(m, n)))
    f = rng.normal(size=n) * 3.0
    lower = -rng.uniform(0.2, 2.0, m)
    upper = rng.uniform(0.2, 2.0, m)
    equality = np.zeros(m, dtype=bool)
    equality[m - n_eq :] = True
    lower[equality] = upper[equality] = rng.normal(size=n_eq) * 0.3
    return a, equality, f, lower, upper


def _daqp(a, equality, f, lower, upper) -> np.ndarray:
    """The LDP's optimum by DAQP (an independent dual active-set solver)."""
    sense = np.where(equality, 5, 0).astype(np.int32)
    v, _, exitflag, _ = daqp.solve(np.eye(a.shape[1]), f, a, upper, lower, sense)
    assert exitflag == 1
    return np.asarray(v)


def _run(a, equality, guess, f, lower, upper, gram=None, max_steps=200):
    m, n = a.shape
    return kernel.repair(
        a, equality, guess, f, lower, upper, max_steps=max_steps,
        primal_tol=1e-9, dual_tol=1e-10, gram=gram,
        work_rows=np.zeros((m, n)), work_factor=np.zeros((m, m)),
    )  # fmt: skip


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    m=st.integers(4, 40),
    n=st.integers(40, 60),
    n_eq=st.integers(0, 3),
    start=st.sampled_from(["empty", "random", "optimal"]),
    kept_gram=st.booleans(),
)
def test_optimum_equals_daqp_and_satisfies_kkt(seed, m, n, n_eq, start, kept_gram):
    a, equality, f, lower, upper = _ldp(seed, m, n, n_eq)
    reference = _daqp(a, equality, f, lower, upper)
    rng = np.random.default_rng(seed + 1)
    if start == "empty":
        guess = np.zeros(m)
    elif start == "random":  # wrong rows at both bounds: the steps must drop and add rows
        guess = rng.choice([-1.0, 0.0, 1.0], size=m, p=[0.2, 0.6, 0.2])
    else:  # the optimum's own active set, from the reference
        mv = a @ reference
        guess = np.where(mv >= upper - 1e-7, 1.0, np.where(mv <= lower + 1e-7, -1.0, 0.0))
    status, steps, v, pattern = _run(
        a, equality, guess, f, lower, upper, gram=a @ a.T if kept_gram else None
    )
    if status != kernel.OPTIMAL:  # a primal-dual active-set method may cycle: then DAQP
        assert start != "optimal"  # (the convergence rate: the next test)
        return
    np.testing.assert_allclose(v, reference, atol=1e-6)
    # KKT checked here, independently of the kernel's own check: feasible, and v + f lies in
    # the cone of the active rows with multipliers of the right signs
    mv = a @ v
    assert np.all(mv <= upper + 1e-8) and np.all(mv >= lower - 1e-8)
    active = np.flatnonzero((pattern != 0) | equality)
    bound = np.where(pattern > 0, upper, lower)
    np.testing.assert_allclose(mv[active], bound[active], atol=1e-9)
    lam, *_ = np.linalg.lstsq(a[active].T, -(v + f), rcond=None)
    np.testing.assert_allclose(a[active].T @ lam, -(v + f), atol=1e-7)
    signs = np.where(pattern[active] > 0, 1.0, -1.0) * lam
    assert np.all(signs[~equality[active]] >= -1e-7)
    if start == "optimal":
        assert steps == 1


def test_steps_from_an_empty_set_reach_the_optimum_in_most_cases():
    converged = 0
    for seed in range(100):
        a, equality, f, lower, upper = _ldp(seed, 10 + seed % 30, 50, seed % 3)
        status, _, v, _ = _run(a, equality, np.zeros(len(a)), f, lower, upper)
        if status == kernel.OPTIMAL:
            np.testing.assert_allclose(v, _daqp(a, equality, f, lower, upper), atol=1e-6)
            converged += 1
    assert converged >= 95


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), k=st.integers(2, 30), position=st.integers(0, 29))
def test_removing_a_row_gives_the_factor_of_the_remaining_rows(seed, k, position):
    p = min(position, k - 1)
    rng = np.random.default_rng(seed)
    rows_m = np.ascontiguousarray(rng.normal(size=(k, k + 5)))
    chol = np.zeros((k, k))
    chol[:, :] = np.linalg.cholesky(rows_m @ rows_m.T)
    remaining = np.delete(rows_m, p, axis=0)
    kernel._remove(chol, rows_m, k, p)
    np.testing.assert_array_equal(rows_m[: k - 1], remaining)
    expected = np.linalg.cholesky(remaining @ remaining.T)
    np.testing.assert_allclose(np.tril(chol[: k - 1, : k - 1]), expected, atol=1e-9)


@pytest.mark.parametrize("kept_gram", [False, True])
def test_dependent_rows_are_degenerate_and_give_the_guess_back(kept_gram):
    a, equality, f, lower, upper = _ldp(3, 6, 8, 0)
    a[1] = 2.0 * a[0]  # row 1 depends on row 0
    guess = np.array([1.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    status, _, _, pattern = _run(
        a, equality, guess, f, lower, upper, gram=a @ a.T if kept_gram else None
    )
    assert status == kernel.DEGENERATE
    np.testing.assert_array_equal(pattern, guess)


def test_step_limit_returns_the_last_working_set():
    a, equality, f, lower, upper = _ldp(5, 30, 40, 0)
    reference = _daqp(a, equality, f, lower, upper)
    n_active = int(np.sum((a @ reference >= upper - 1e-7) | (a @ reference <= lower + 1e-7)))
    assert n_active >= 2  # the case needs more than one step from an empty set
    status, steps, _, pattern = _run(a, equality, np.zeros(30), f, lower, upper, max_steps=1)
    assert status == kernel.NOT_CONVERGED and steps == 1
    np.testing.assert_array_equal(pattern != 0, (a @ -f > upper) | (a @ -f < lower))
