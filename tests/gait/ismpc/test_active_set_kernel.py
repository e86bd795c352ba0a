"""The compiled active-set kernel against DAQP and against fresh Cholesky factorisations."""

from __future__ import annotations

import daqp
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from coexistence.gait.ismpc import active_set_kernel as kernel
from coexistence.gait.ismpc.constraints import zmp_rows
from coexistence.gait.ismpc.layout import DecisionLayout


def _ldp(seed: int, m: int, n: int, n_eq: int):
    """A random LDP (M (m, n), f, equality mask, lower, upper) with ``n_eq`` equalities."""
    rng = np.random.default_rng(seed)
    a = np.ascontiguousarray(rng.normal(size=(m, n)))
    f = rng.normal(size=n) * 3.0
    return (a, f, *_bounds(rng, m, n_eq))


def _bounds(rng: np.random.Generator, m: int, n_eq: int):
    """Random row bounds around 0 (equality mask, lower, upper), the last ``n_eq`` rows
    equalities."""
    lower = -rng.uniform(0.2, 2.0, m)
    upper = rng.uniform(0.2, 2.0, m)
    equality = np.zeros(m, dtype=bool)
    equality[m - n_eq :] = True
    lower[equality] = upper[equality] = rng.normal(size=n_eq) * 0.3
    return equality, lower, upper


def _daqp(a, equality, f, lower, upper) -> np.ndarray:
    """The LDP's optimum by DAQP (an independent dual active-set solver)."""
    sense = np.where(equality, 5, 0).astype(np.int32)
    v, _, exitflag, _ = daqp.solve(np.eye(a.shape[1]), f, a, upper, lower, sense)
    assert exitflag == 1
    return np.asarray(v)


def _run(a, equality, guess, f, lower, upper, max_steps=200, zmp=None):
    """The kernel on M = ``a`` given densely, or on ``zmp`` plus the dense rows ``a``."""
    if zmp is None:
        zmp, a = kernel.dense(a)
    m = len(equality)
    return kernel.repair(
        zmp, a, equality, guess, f, lower, upper, max_steps=max_steps,
        primal_tol=1e-9, dual_tol=1e-10,
        work_factor=np.zeros((m, m)), work_columns=np.zeros((len(a), m)),
    )  # fmt: skip


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    m=st.integers(4, 40),
    n=st.integers(40, 60),
    n_eq=st.integers(0, 3),
    start=st.sampled_from(["empty", "random", "optimal"]),
)
def test_optimum_equals_daqp_and_satisfies_kkt(seed, m, n, n_eq, start):
    a, f, equality, lower, upper = _ldp(seed, m, n, n_eq)
    reference = _daqp(a, equality, f, lower, upper)
    rng = np.random.default_rng(seed + 1)
    if start == "empty":
        guess = np.zeros(m)
    elif start == "random":  # wrong rows at both bounds: the steps must drop and add rows
        guess = rng.choice([-1.0, 0.0, 1.0], size=m, p=[0.2, 0.6, 0.2])
    else:  # the optimum's own active set, from the reference
        mv = a @ reference
        guess = np.where(mv >= upper - 1e-7, 1.0, np.where(mv <= lower + 1e-7, -1.0, 0.0))
    status, steps, v, pattern = _run(a, equality, guess, f, lower, upper)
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
        a, f, equality, lower, upper = _ldp(seed, 10 + seed % 30, 50, seed % 3)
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
    rows_m = rng.normal(size=(k, k + 5))
    chol = np.linalg.cholesky(rows_m @ rows_m.T)
    remaining = np.delete(rows_m, p, axis=0)
    kernel._remove(chol, k, p)
    expected = np.linalg.cholesky(remaining @ remaining.T)
    np.testing.assert_allclose(np.tril(chol[: k - 1, : k - 1]), expected, atol=1e-9)


def test_dependent_rows_are_degenerate_and_give_the_guess_back():
    a, f, equality, lower, upper = _ldp(3, 6, 8, 0)
    a[1] = 2.0 * a[0]  # row 1 depends on row 0
    guess = np.array([1.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    status, _, _, pattern = _run(a, equality, guess, f, lower, upper)
    assert status == kernel.DEGENERATE
    np.testing.assert_array_equal(pattern, guess)


def test_step_limit_returns_the_last_working_set():
    a, f, equality, lower, upper = _ldp(5, 30, 40, 0)
    reference = _daqp(a, equality, f, lower, upper)
    n_active = int(np.sum((a @ reference >= upper - 1e-7) | (a @ reference <= lower + 1e-7)))
    assert n_active >= 2  # the case needs more than one step from an empty set
    status, steps, _, pattern = _run(a, equality, np.zeros(30), f, lower, upper, max_steps=1)
    assert status == kernel.NOT_CONVERGED and steps == 1
    np.testing.assert_array_equal(pattern != 0, (a @ -f > upper) | (a @ -f < lower))


def _structured(seed: int, n_samples: int, n_feet: int, n_other: int, with_yaw: bool):
    """Random ZMP rows (the kernel's form) and other rows, and the same M written densely by
    ``constraints.zmp_rows`` (the matrix DAQP receives)."""
    rng = np.random.default_rng(seed)
    layout = DecisionLayout(n_samples, n_feet, with_yaw=with_yaw)
    zx = np.tril(rng.normal(size=(n_samples, n_samples)))
    zy = np.tril(rng.normal(size=(n_samples, n_samples)))
    u = rng.uniform(0.0, 1.0, size=(n_samples, n_feet))
    theta = rng.uniform(-np.pi, np.pi, n_samples)
    other = rng.normal(size=(n_other, layout.size))
    feet = u @ u.T
    zmp = kernel.ZmpRows(
        zx, zy, zx @ zx.T + feet, zy @ zy.T + feet, u, np.cos(theta), np.sin(theta)
    )
    dense = np.vstack([zmp_rows(layout, zx, zy, u, theta), other])
    return zmp, other, dense


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    n_samples=st.integers(1, 30),
    n_feet=st.integers(1, 4),
    n_other=st.integers(0, 6),
    with_yaw=st.booleans(),
)
def test_structured_products_equal_the_dense_matrix(seed, n_samples, n_feet, n_other, with_yaw):
    zmp, other, dense = _structured(seed, n_samples, n_feet, n_other, with_yaw)
    rng = np.random.default_rng(seed + 1)
    x, lam = rng.normal(size=dense.shape[1]), rng.normal(size=dense.shape[0])
    out_m, out_t = np.empty(dense.shape[0]), np.empty(dense.shape[1])
    kernel._mul(tuple(zmp), other, x, out_m)
    kernel._mul_transposed(tuple(zmp), other, lam, out_t)
    np.testing.assert_allclose(out_m, dense @ x, atol=1e-10)
    np.testing.assert_allclose(out_t, dense.T @ lam, atol=1e-10)
    # the many-column twins (BLAS products, used by the affine map) on three columns
    xs, lams = rng.normal(size=(dense.shape[1], 3)), rng.normal(size=(dense.shape[0], 3))
    many_m, many_t = np.empty((dense.shape[0], 3)), np.empty((dense.shape[1], 3))
    kernel._mul_many(tuple(zmp), other, xs, many_m)
    kernel._mul_transposed_many(tuple(zmp), other, lams, many_t)
    np.testing.assert_allclose(many_m, dense @ xs, atol=1e-10)
    np.testing.assert_allclose(many_t, dense.T @ lams, atol=1e-10)


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    n_samples=st.integers(5, 30),
    n_feet=st.integers(1, 4),
    with_yaw=st.booleans(),
)
def test_structured_optimum_equals_daqp_on_the_dense_matrix(seed, n_samples, n_feet, with_yaw):
    zmp, other, dense = _structured(seed, n_samples, n_feet, 2 * n_feet + 2, with_yaw)
    m = dense.shape[0]
    rng = np.random.default_rng(seed + 2)
    f = rng.normal(size=dense.shape[1])
    equality, lower, upper = _bounds(rng, m, 2)  # the stability rows of eq. 3.15
    reference = _daqp(dense, equality, f, lower, upper)
    status, _, v, _ = _run(other, equality, np.zeros(m), f, lower, upper, zmp=zmp)
    if status == kernel.OPTIMAL:
        np.testing.assert_allclose(v, reference, atol=1e-6)
    else:  # the ZMP rows of a random Z may be dependent; never a wrong optimum
        assert status in (kernel.DEGENERATE, kernel.NOT_CONVERGED)


def test_structured_steps_reach_the_optimum_in_most_cases():
    converged = 0
    for seed in range(50):
        n_feet = 1 + seed % 4
        zmp, other, dense = _structured(seed, 5 + seed % 25, n_feet, 2 * n_feet + 2, seed % 2 == 0)
        m = dense.shape[0]
        rng = np.random.default_rng(seed)
        f = 3.0 * rng.normal(size=dense.shape[1])
        equality, lower, upper = _bounds(rng, m, 0)
        status, _, v, _ = _run(other, equality, np.zeros(m), f, lower, upper, zmp=zmp)
        if status == kernel.OPTIMAL:
            np.testing.assert_allclose(v, _daqp(dense, equality, f, lower, upper), atol=1e-6)
            converged += 1
    assert converged >= 40  # 43 measured: the others add dependent rows at once, or cycle
