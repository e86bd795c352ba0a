"""Compiled primal-dual active-set steps on the LDP of the position stage (``solver.py``).

The LDP is ``min 1/2 |v|^2 + f^T v`` subject to ``lower <= M v <= upper`` (M: (m, n), rows
with ``lower == upper`` flagged as equalities). For a working set W (rows held at one of their
bounds b_W) the equality-constrained optimum is ``lambda = -K (b_W + M_W f)``,
``v = -f - M_W^T lambda`` with ``K = (M_W M_W^T)^-1``; it is the LDP optimum iff every row is
within its bounds and every inequality multiplier has the sign of its bound (upper >= 0, lower
<= 0). A step drops the rows whose multipliers have the wrong sign and adds the violated rows.

What the compiled kernel adds to the numpy version it replaced: the Cholesky factor
``M_W M_W^T = L L^T`` is kept between the steps of a call and changed, not recomputed, when W
changes (an added row appends one row to L: one product with M_W and a forward substitution; a
dropped row is a rank-one update of the trailing block), and no step pays numpy's per-call
overhead. The optimality check is the same, so the result is the exact optimum of the LDP
whenever the kernel reports one (``solver.py`` falls back to DAQP otherwise).

The functions are compiled when this module is imported (explicit signatures, cached on disk by
numba), so that no IS-MPC cycle pays for compilation.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

#: :func:`repair` outcome: the optimum was found (``v`` and the pattern are the optimum's)
OPTIMAL = 1
#: the step limit ended the steps (the pattern is the last working set)
NOT_CONVERGED = 0
#: a working set with linearly dependent rows, or a solution not tight on its working set
#: (the factorisation is too ill-conditioned to trust): the pattern is the caller's guess
DEGENERATE = -1

#: a row whose component outside the span of the working set is below this fraction of its
#: norm is taken as linearly dependent (squared: 1e-7 of the norm)
_DEPENDENT = 1e-14


@nb.njit(
    nb.boolean(nb.float64[:, ::1], nb.float64[:, ::1], nb.int64, nb.float64[::1], nb.float64),
    cache=True,
)
def _append(chol, rows_m, k, row, gram_diagonal):  # pragma: no cover - compiled
    """Append ``row`` (already written as row k of ``rows_m``) to the factor of the first k
    rows: ``chol[k, :k]`` solves ``L c = M_W row`` and ``chol[k, k] = sqrt(|row|^2 - |c|^2)``;
    False if the row depends linearly on the others."""
    c = chol[k, :k]
    if k > 0:
        c[:] = np.dot(rows_m[:k], row)
        for i in range(k):
            s = c[i]
            for j in range(i):
                s -= chol[i, j] * c[j]
            c[i] = s / chol[i, i]
    d2 = gram_diagonal - np.dot(c, c)
    if not d2 > _DEPENDENT * gram_diagonal:
        return False
    chol[k, k] = math.sqrt(d2)
    return True


@nb.njit(
    nb.boolean(nb.float64[:, ::1], nb.float64[:, ::1], nb.int64[::1], nb.int64, nb.int64),
    cache=True,
)
def _append_kept(chol, gram, rows, k, r):  # pragma: no cover - compiled
    """:func:`_append` with M_W row and |row|^2 read from the kept M M^T (``gram``)."""
    c = chol[k, :k]
    for i in range(k):
        s = gram[rows[i], r]
        for j in range(i):
            s -= chol[i, j] * c[j]
        c[i] = s / chol[i, i]
    d2 = gram[r, r] - np.dot(c, c)
    if not d2 > _DEPENDENT * gram[r, r]:
        return False
    chol[k, k] = math.sqrt(d2)
    return True


@nb.njit(nb.void(nb.float64[:, ::1], nb.float64[:, ::1], nb.int64, nb.int64), cache=True)
def _remove(chol, rows_m, k, p):  # pragma: no cover - compiled
    """Remove position p of the k rows: rows below p move up one place in ``rows_m`` and in
    ``chol``, whose trailing block takes the rank-one update by its column p (L~ L~^T =
    L22 L22^T + l l^T: the factor of M_W M_W^T without row and column p)."""
    x = chol[p + 1 : k, p].copy()
    for i in range(p, k - 1):
        rows_m[i] = rows_m[i + 1]
        for j in range(p):
            chol[i, j] = chol[i + 1, j]
        for j in range(p, i + 1):
            chol[i, j] = chol[i + 1, j + 1]
    n_tail = k - 1 - p
    for i in range(n_tail):
        ii = p + i
        lii = chol[ii, ii]
        r = math.hypot(lii, x[i])
        c, s = r / lii, x[i] / lii
        chol[ii, ii] = r
        for j in range(i + 1, n_tail):
            jj = p + j
            chol[jj, ii] = (chol[jj, ii] + s * x[j]) / c
            x[j] = c * x[j] - s * chol[jj, ii]


@nb.njit(
    nb.int64(
        nb.float64[:, ::1],
        nb.float64[::1],
        nb.float64[:, ::1],
        nb.float64[:, ::1],
        nb.float64[:, ::1],
        nb.int64[::1],
        nb.boolean[::1],
    ),
    cache=True,
)
def _factorise(a, pattern, gram, rows_m, chol, rows, upper_side):  # pragma: no cover
    """Write the working set of ``pattern`` (nonzero rows, > 0 upper) into ``rows``,
    ``upper_side`` and ``rows_m`` and the lower Cholesky factor of its M_W M_W^T (the W x W
    block of ``gram`` when that is M M^T, (m, m); else one product) into ``chol``; returns
    its size, or -1 if its rows are linearly dependent."""
    k = 0
    for r in range(a.shape[0]):
        if pattern[r] != 0.0:
            rows_m[k] = a[r]
            rows[k] = r
            upper_side[k] = pattern[r] > 0.0
            k += 1
    if k == 0:
        return 0
    if gram.shape[0] > 0:
        g = np.empty((k, k))
        for i in range(k):
            for j in range(k):
                g[i, j] = gram[rows[i], rows[j]]
    else:
        g = np.dot(rows_m[:k], rows_m[:k].T)
    try:
        factor = np.linalg.cholesky(g)
    except Exception:  # not positive definite: dependent rows
        return -1
    for i in range(k):
        if not factor[i, i] * factor[i, i] > _DEPENDENT * g[i, i]:
            return -1
        for j in range(i + 1):
            chol[i, j] = factor[i, j]
    return k


@nb.njit(
    nb.types.Tuple((nb.int64, nb.int64, nb.float64[::1], nb.float64[::1]))(
        nb.float64[:, ::1],  # a: M, (m, n)
        nb.boolean[::1],  # equality rows, (m,)
        nb.float64[::1],  # guess: +1 upper, -1 lower, 0 inactive per row, (m,)
        nb.float64[::1],  # f, (n,)
        nb.float64[::1],  # lower, (m,)
        nb.float64[::1],  # upper, (m,)
        nb.int64,  # maximum number of steps
        nb.float64,  # primal tolerance
        nb.float64,  # dual tolerance
        nb.float64[:, ::1],  # M M^T, (m, m), or (0, 0) when not kept
        nb.float64[:, ::1],  # work: rows of the working set, (m, n)
        nb.float64[:, ::1],  # work: Cholesky factor, (m, m)
    ),
    cache=True,
)
def _repair(  # pragma: no cover - compiled
    a, equality, guess, f, lower, upper, max_steps, primal_tol, dual_tol, gram, rows_m, chol
):  # fmt: skip
    m = a.shape[0]
    pattern = guess.copy()
    for r in range(m):
        if equality[r]:
            pattern[r] = 1.0
    rows = np.empty(m, np.int64)
    upper_side = np.empty(m, np.bool_)
    k = _factorise(a, pattern, gram, rows_m, chol, rows, upper_side)
    if k < 0:
        return DEGENERATE, 0, f.copy(), guess.copy()
    b = np.empty(m)
    lam = np.empty(m)
    for step in range(1, max_steps + 1):
        # the equality-constrained optimum on the working set
        for i in range(k):
            b[i] = upper[rows[i]] if upper_side[i] else lower[rows[i]]
        y = b[:k] + np.dot(rows_m[:k], f) if k > 0 else b[:0].copy()
        for i in range(k):  # L z = y
            s = y[i]
            for j in range(i):
                s -= chol[i, j] * y[j]
            y[i] = s / chol[i, i]
        for i in range(k - 1, -1, -1):  # L^T w = z; lambda = -w
            s = y[i]
            for j in range(i + 1, k):
                s -= chol[j, i] * y[j]
            y[i] = s / chol[i, i]
            lam[i] = -y[i]
        v = -f - np.dot(lam[:k], rows_m[:k]) if k > 0 else -f
        mv = np.dot(a, v)
        for i in range(k):
            if abs(mv[rows[i]] - b[i]) > 1e3 * primal_tol:
                return DEGENERATE, step, v, guess.copy()
        # drop the wrong-sign multipliers (from the last position: removal shifts the rest)
        n_wrong = 0
        for i in range(k - 1, -1, -1):
            r = rows[i]
            if equality[r]:
                continue
            signed = lam[i] if upper_side[i] else -lam[i]
            if signed < -dual_tol:
                n_wrong += 1
                pattern[r] = 0.0
                _remove(chol, rows_m, k, i)
                for j in range(i, k - 1):
                    rows[j] = rows[j + 1]
                    upper_side[j] = upper_side[j + 1]
                k -= 1
        # add the violated rows
        n_violated = 0
        for r in range(m):
            above = mv[r] > upper[r] + primal_tol
            if above or mv[r] < lower[r] - primal_tol:
                n_violated += 1
                pattern[r] = 1.0 if above else -1.0
                rows_m[k] = a[r]
                if gram.shape[0] > 0:
                    ok = _append_kept(chol, gram, rows, k, r)
                else:
                    ok = _append(chol, rows_m, k, a[r], np.dot(a[r], a[r]))
                if not ok:
                    return DEGENERATE, step, v, guess.copy()
                rows[k] = r
                upper_side[k] = above
                k += 1
        if n_wrong + n_violated == 0:
            return OPTIMAL, step, v, pattern
    return NOT_CONVERGED, max_steps, -f, pattern


FloatArray = NDArray[np.float64]
_NO_GRAM = np.zeros((0, 0))


def repair(
    a: FloatArray,
    equality: NDArray[np.bool_],
    guess: FloatArray,
    f: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    *,
    max_steps: int,
    primal_tol: float,
    dual_tol: float,
    gram: FloatArray | None = None,
    work_rows: FloatArray,
    work_factor: FloatArray,
) -> tuple[int, int, FloatArray, FloatArray]:
    """Primal-dual active-set steps on the LDP from the working set ``guess``.

    Args:
        a: M, (m, n), C-contiguous.
        equality: rows held as equalities (always in the working set), (m,).
        guess: the starting working set, +1 (upper bound), -1 (lower) or 0 per row, (m,).
        f: linear term, (n,); lower, upper: row bounds, (m,).
        max_steps: at most this many steps (the method can cycle; then the caller finishes
            with a dual active-set solver from the last working set).
        primal_tol: feasibility tolerance of every row (units of the rows);
        dual_tol: sign tolerance of the multipliers.
        gram: M M^T (m, m) when it is kept (the products with M_W are then read from it).
        work_rows, work_factor: scratch arrays of shape (m, n) and (m, m).

    Returns:
        (status, steps, v (n,), pattern (m,)): status :data:`OPTIMAL` with the optimum and its
        active set; :data:`NOT_CONVERGED` with the last working set (a warm start); or
        :data:`DEGENERATE` with ``guess`` back.
    """
    return _repair(
        a, equality, guess, f, lower, upper, max_steps, primal_tol, dual_tol,
        _NO_GRAM if gram is None else gram, work_rows, work_factor,
    )  # fmt: skip
