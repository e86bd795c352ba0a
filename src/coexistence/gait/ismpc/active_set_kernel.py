"""Compiled primal-dual active-set steps on the LDP of the position stage (``solver.py``).

The LDP is ``min 1/2 |v|^2 + f^T v`` subject to ``lower <= M v <= upper`` (M: (m, n), rows
with ``lower == upper`` flagged as equalities). For a working set W (rows held at one of their
bounds b_W) the equality-constrained optimum is ``lambda = -K (b_W + M_W f)``,
``v = -f - M_W^T lambda`` with ``K = (M_W M_W^T)^-1``; it is the LDP optimum iff every row is
within its bounds and every inequality multiplier has the sign of its bound (upper >= 0, lower
<= 0). A step drops the rows whose multipliers have the wrong sign and adds the violated rows.

M is never formed. Its first 2N rows are the ZMP rows of eq. 3.13 in LDP form
(:func:`constraints.zmp_rows`): with Z_x = Pz_u T_zx, Z_y = Pz_u T_zy (N, N) and the footstep
weights U = W_free T_f (N, M), the row of sample i along the box's x axis is
``c_i [Z_x,i, 0, -U_i, 0] + s_i [0, Z_y,i, 0, -U_i]`` and the one along its y axis
``-s_i [Z_x,i, 0, -U_i, 0] + c_i [0, Z_y,i, 0, -U_i]`` (c_i, s_i: cos and sin of the box yaw;
columns: x and y ZMP velocities, x and y footsteps, then footstep yaws, which these rows do not
touch). The remaining rows (kinematic, stability, half-planes) are given densely (``other``).
So ``M v`` and ``M^T lambda`` are four (N, N) or (N, M) products, and the Gram entry of two ZMP
rows is ``a_r a_q (Z_x Z_x^T + U U^T)_ij + b_r b_q (Z_y Z_y^T + U U^T)_ij`` with (a, b) = (c, s)
or (-s, c): a few flops from the prepared Gram matrices, not a product over n columns.

The Cholesky factor ``M_W M_W^T = L L^T`` is kept between the steps of a call and changed, not
recomputed, when W changes (an added row appends one row to L: its Gram entries and a forward
substitution; a dropped row is a rank-one update of the trailing block). The optimality check
is the one above, so the result is the exact optimum of the LDP whenever the kernel reports one
(``solver.py`` falls back to DAQP otherwise). With N = 0 every row is dense: any LDP.

The functions are compiled when this module is imported (explicit signatures, cached on disk by
numba), so no IS-MPC cycle pays for compilation.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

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


class ZmpRows(NamedTuple):
    """The ZMP rows of M (module docstring), C-contiguous float64 arrays.

    Attributes:
        zmp_x, zmp_y: Z_x and Z_y, (N, N).
        gram_x, gram_y: Z_x Z_x^T + U U^T and Z_y Z_y^T + U U^T, (N, N).
        weights: U, (N, M).
        cos, sin: cos and sin of the box yaws, (N,).
    """

    zmp_x: FloatArray
    zmp_y: FloatArray
    gram_x: FloatArray
    gram_y: FloatArray
    weights: FloatArray
    cos: FloatArray
    sin: FloatArray


#: LLVM may reassociate and contract (FMA) floating-point sums, so the reductions of the
#: triangular solves and the factor updates vectorise; NaN and infinity keep their meaning
#: (the dependence and tightness checks rely on it)
_FAST = {"reassoc", "contract"}
_MAT = nb.float64[:, ::1]
_VEC = nb.float64[::1]
_ZMP = nb.types.Tuple((_MAT, _MAT, _MAT, _MAT, _MAT, _VEC, _VEC))


@nb.njit(nb.void(_ZMP, _MAT, _MAT, _MAT), cache=True, fastmath=_FAST)
def _mul_many(zmp, other, x, out):  # pragma: no cover - compiled
    """out = M x for x (n, q): (m, q)."""
    zx, zy, _, _, u, c, s = zmp
    n, feet = zx.shape[0], u.shape[1]
    if n > 0:
        px = np.dot(zx, x[:n])
        py = np.dot(zy, x[n : 2 * n])
        if feet > 0:
            px -= np.dot(u, x[2 * n : 2 * n + feet])
            py -= np.dot(u, x[2 * n + feet : 2 * n + 2 * feet])
        for i in range(n):
            for j in range(x.shape[1]):
                out[i, j] = c[i] * px[i, j] + s[i] * py[i, j]
                out[n + i, j] = c[i] * py[i, j] - s[i] * px[i, j]
    if other.shape[0] > 0:
        out[2 * n :] = np.dot(other, x)


@nb.njit(nb.void(_ZMP, _MAT, _MAT, _MAT), cache=True, fastmath=_FAST)
def _mul_transposed_many(zmp, other, lam, out):  # pragma: no cover - compiled
    """out = M^T lam for lam (m, q): (n, q)."""
    zx, zy, _, _, u, c, s = zmp
    n, feet = zx.shape[0], u.shape[1]
    if other.shape[0] > 0:
        out[:] = np.dot(other.T, lam[2 * n :])
    else:
        out[:] = 0.0
    if n > 0:
        cc, ss = c.reshape((n, 1)), s.reshape((n, 1))
        a = cc * lam[:n] - ss * lam[n : 2 * n]
        b = ss * lam[:n] + cc * lam[n : 2 * n]
        out[:n] += np.dot(zx.T, a)
        out[n : 2 * n] += np.dot(zy.T, b)
        if feet > 0:
            out[2 * n : 2 * n + feet] -= np.dot(u.T, a)
            out[2 * n + feet : 2 * n + 2 * feet] -= np.dot(u.T, b)


@nb.njit(nb.void(_ZMP, _MAT, _VEC, _VEC), cache=True, fastmath=_FAST)
def _mul(zmp, other, x, out):  # pragma: no cover - compiled
    """out = M x, (m,): :func:`_mul_many` for one column, as loops (a step's products are
    (N, N) matrix-vector products, which BLAS calls cost more than their flops)."""
    zx, zy, _, _, u, c, s = zmp
    n, feet = zx.shape[0], u.shape[1]
    for i in range(n):
        px = 0.0
        py = 0.0
        for k in range(n):
            px += zx[i, k] * x[k]
            py += zy[i, k] * x[n + k]
        for k in range(feet):
            px -= u[i, k] * x[2 * n + k]
            py -= u[i, k] * x[2 * n + feet + k]
        out[i] = c[i] * px + s[i] * py
        out[n + i] = c[i] * py - s[i] * px
    for o in range(other.shape[0]):
        acc = 0.0
        for k in range(x.size):
            acc += other[o, k] * x[k]
        out[2 * n + o] = acc


@nb.njit(nb.void(_ZMP, _MAT, _VEC, _VEC), cache=True, fastmath=_FAST)
def _mul_transposed(zmp, other, lam, out):  # pragma: no cover - compiled
    """out = M^T lam, (n,): :func:`_mul_transposed_many` for one column, as loops."""
    zx, zy, _, _, u, c, s = zmp
    n, feet = zx.shape[0], u.shape[1]
    out[:] = 0.0
    for o in range(other.shape[0]):
        w = lam[2 * n + o]
        if w != 0.0:
            for k in range(out.size):
                out[k] += w * other[o, k]
    for i in range(n):
        a = c[i] * lam[i] - s[i] * lam[n + i]
        b = s[i] * lam[i] + c[i] * lam[n + i]
        if a == 0.0 and b == 0.0:
            continue
        for k in range(n):
            out[k] += a * zx[i, k]
            out[n + k] += b * zy[i, k]
        for k in range(feet):
            out[2 * n + k] -= a * u[i, k]
            out[2 * n + feet + k] -= b * u[i, k]


_ROWS = nb.int64[::1]


@nb.njit(nb.types.Tuple((_ROWS, _VEC, _VEC))(_ZMP, _ROWS), cache=True, fastmath=_FAST)
def _coefficients(zmp, rows):  # pragma: no cover - compiled
    """Per row of ``rows``: its sample i (-1 for a dense row) and (a, b), the row being
    ``a [Z_x,i, 0, -U_i, 0] + b [0, Z_y,i, 0, -U_i]`` (module docstring)."""
    cos, sin = zmp[5], zmp[6]
    n_samples = cos.size
    sample = np.empty(rows.size, np.int64)
    a, b = np.empty(rows.size), np.empty(rows.size)
    for k in range(rows.size):
        r = rows[k]
        if r >= 2 * n_samples:
            sample[k], a[k], b[k] = -1, 0.0, 0.0
        else:
            i = r % n_samples
            sample[k] = i
            a[k], b[k] = (cos[i], sin[i]) if r < n_samples else (-sin[i], cos[i])
    return sample, a, b


@nb.njit(
    nb.void(_ZMP, _MAT, _ROWS, _ROWS, nb.boolean, nb.boolean[::1], _MAT, _MAT),
    cache=True,
    fastmath=_FAST,
)
def _gram_block(
    zmp, other, rows_a, rows_b, symmetric, known, columns, out
):  # pragma: no cover - compiled
    """out[i, j] = (M M^T)[rows_a[i], rows_b[j]] (only j <= i, mirrored, if ``symmetric``:
    rows_a is rows_b). ZMP pairs by the module docstring's formula (:class:`ZmpRows`'s
    Gram matrices); a dense row's column
    M M^T e_o is computed once per call, into ``columns[o - 2N]`` (``known`` says which)."""
    gram_x, gram_y = zmp[2], zmp[3]
    n2 = 2 * gram_x.shape[0]
    sample_a, a_a, b_a = _coefficients(zmp, rows_a)
    sample_b, a_b, b_b = _coefficients(zmp, rows_b)
    for i in range(rows_a.size):
        si = sample_a[i]
        for j in range(i + 1 if symmetric else rows_b.size):
            sj = sample_b[j]
            if si >= 0 and sj >= 0:
                value = a_a[i] * a_b[j] * gram_x[si, sj] + b_a[i] * b_b[j] * gram_y[si, sj]
            else:
                o, p = (rows_a[i], rows_b[j]) if si < 0 else (rows_b[j], rows_a[i])
                if not known[o - n2]:
                    _mul(zmp, other, other[o - n2], columns[o - n2])
                    known[o - n2] = True
                value = columns[o - n2, p]
            out[i, j] = value
            if symmetric:
                out[j, i] = value


@nb.njit(nb.boolean(_ZMP, _MAT, _ROWS, nb.boolean[::1], _MAT, _MAT), cache=True, fastmath=_FAST)
def _factor(zmp, other, rows, known, columns, chol):  # pragma: no cover - compiled
    """The lower Cholesky factor of (M M^T)[rows, rows] into ``chol``; False if the rows are
    linearly dependent."""
    k = rows.size
    if k == 0:
        return True
    g = np.empty((k, k))
    _gram_block(zmp, other, rows, rows, True, known, columns, g)
    try:
        factor = np.linalg.cholesky(g)
    except Exception:  # not positive definite
        return False
    for i in range(k):
        if not factor[i, i] * factor[i, i] > _DEPENDENT * g[i, i]:
            return False
        chol[i, : i + 1] = factor[i, : i + 1]
    return True


@nb.njit(nb.void(_MAT, nb.int64, _MAT), cache=True, fastmath=_FAST)
def _solve(chol, k, rhs):  # pragma: no cover - compiled
    """rhs <- (L L^T)^-1 rhs for the first k rows of the factor, rhs (k, q)."""
    for j in range(rhs.shape[1]):
        for i in range(k):
            s = rhs[i, j]
            for p in range(i):
                s -= chol[i, p] * rhs[p, j]
            rhs[i, j] = s / chol[i, i]
        for i in range(k - 1, -1, -1):
            s = rhs[i, j]
            for p in range(i + 1, k):
                s -= chol[p, i] * rhs[p, j]
            rhs[i, j] = s / chol[i, i]


@nb.njit(nb.void(_MAT, nb.int64, nb.int64), cache=True, fastmath=_FAST)
def _remove(chol, k, p):  # pragma: no cover - compiled
    """Remove position p of the k rows of the factor: rows below p move up one place and the
    trailing block takes the rank-one update by its column p (L~ L~^T = L22 L22^T + l l^T:
    the factor of M_W M_W^T without row and column p)."""
    x = chol[p + 1 : k, p].copy()
    for i in range(p, k - 1):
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
    nb.types.Tuple((nb.int64, nb.int64, _VEC, _VEC))(
        _ZMP,  # the ZMP rows of M
        _MAT,  # the other rows of M, (m - 2N, n)
        nb.boolean[::1],  # equality rows, (m,)
        _VEC,  # guess: +1 upper, -1 lower, 0 inactive per row, (m,)
        _VEC,  # f, (n,)
        _VEC,  # lower, (m,)
        _VEC,  # upper, (m,)
        nb.int64,  # maximum number of steps
        nb.float64,  # primal tolerance
        nb.float64,  # dual tolerance
        _MAT,  # work: Cholesky factor, (m, m)
        _MAT,  # work: Gram columns of the dense rows, (m - 2N, m)
    ),
    cache=True,
    fastmath=_FAST,
)
def _repair(  # pragma: no cover - compiled
    zmp, other, equality, guess, f, lower, upper, max_steps, primal_tol, dual_tol, chol, columns
):  # fmt: skip
    m = equality.size
    known = np.zeros(other.shape[0], np.bool_)
    pattern = guess.copy()
    rows = np.empty(m, np.int64)
    upper_side = np.empty(m, np.bool_)
    k = 0
    for r in range(m):
        if equality[r]:
            pattern[r] = 1.0
        if pattern[r] != 0.0:
            rows[k] = r
            upper_side[k] = pattern[r] > 0.0
            k += 1
    if not _factor(zmp, other, rows[:k], known, columns, chol):
        return DEGENERATE, 0, f.copy(), guess.copy()
    n = f.size
    mf = np.empty(m)
    _mul(zmp, other, f, mf)
    lam = np.zeros(m)
    y = np.empty((m, 1))
    b = np.empty(m)
    v = np.empty(n)
    mv = np.empty(m)
    column = np.empty((m, 1))
    for step in range(1, max_steps + 1):
        # the equality-constrained optimum on the working set: L L^T w = b_W + M_W f
        for i in range(k):
            b[i] = upper[rows[i]] if upper_side[i] else lower[rows[i]]
            y[i, 0] = b[i] + mf[rows[i]]
        _solve(chol, k, y[:k])
        lam[:] = 0.0
        for i in range(k):
            lam[rows[i]] = -y[i, 0]
        _mul_transposed(zmp, other, lam, v)
        v[:] = -f - v
        _mul(zmp, other, v, mv)
        for i in range(k):
            if abs(mv[rows[i]] - b[i]) > 1e3 * primal_tol:
                return DEGENERATE, step, v, guess.copy()
        # drop the wrong-sign multipliers (from the last position: removal shifts the rest)
        n_wrong = 0
        for i in range(k - 1, -1, -1):
            r = rows[i]
            if equality[r]:
                continue
            if (lam[r] if upper_side[i] else -lam[r]) < -dual_tol:
                n_wrong += 1
                pattern[r] = 0.0
                _remove(chol, k, i)
                for j in range(i, k - 1):
                    rows[j] = rows[j + 1]
                    upper_side[j] = upper_side[j + 1]
                k -= 1
        # add the violated rows: one row of the factor each (its Gram column, forward
        # substitution, the new diagonal)
        n_violated = 0
        for r in range(m):
            above = mv[r] > upper[r] + primal_tol
            if not (above or mv[r] < lower[r] - primal_tol):
                continue
            n_violated += 1
            pattern[r] = 1.0 if above else -1.0
            rows[k] = r
            _gram_block(
                zmp, other, rows[: k + 1], rows[k : k + 1], False, known, columns, column,
            )  # fmt: skip
            c = chol[k, :k]
            for i in range(k):
                s = column[i, 0]
                for j in range(i):
                    s -= chol[i, j] * c[j]
                c[i] = s / chol[i, i]
            d2 = column[k, 0] - np.dot(c, c)
            if not d2 > _DEPENDENT * column[k, 0]:
                return DEGENERATE, step, v, guess.copy()
            chol[k, k] = math.sqrt(d2)
            upper_side[k] = above
            k += 1
        if n_wrong + n_violated == 0:
            return OPTIMAL, step, v, pattern
    return NOT_CONVERGED, max_steps, v, pattern


@nb.njit(
    nb.types.Tuple((nb.boolean, _MAT, _MAT, _MAT, _ROWS, nb.boolean[::1]))(
        _ZMP, _MAT, nb.boolean[::1], _VEC, _MAT, _MAT, _MAT, _MAT, _MAT
    ),
    cache=True,
    fastmath=_FAST,
)
def _affine_map(  # pragma: no cover - compiled
    zmp, other, equality, pattern, f, lower, upper, chol, columns
):  # fmt: skip
    m = equality.size
    rows = np.empty(m, np.int64)
    upper_side = np.empty(m, np.bool_)
    k = 0
    for r in range(m):
        if pattern[r] != 0.0 or equality[r]:
            rows[k] = r
            upper_side[k] = pattern[r] > 0.0 or equality[r]
            k += 1
    rows, upper_side = rows[:k].copy(), upper_side[:k].copy()
    q = f.shape[1]
    empty = np.zeros((0, q))
    known = np.zeros(other.shape[0], np.bool_)
    if not _factor(zmp, other, rows, known, columns, chol):
        return False, empty, empty, empty, rows, upper_side
    mf = np.empty((m, q))
    _mul_many(zmp, other, f, mf)
    w = np.empty((k, q))
    for i in range(k):
        bound = upper[rows[i]] if upper_side[i] else lower[rows[i]]
        w[i] = bound + mf[rows[i]]
    _solve(chol, k, w)
    lam = np.zeros((m, q))
    for i in range(k):
        lam[rows[i]] = -w[i]
    v = np.empty((f.shape[0], q))
    _mul_transposed_many(zmp, other, lam, v)
    v = -f - v
    mv = np.empty((m, q))
    _mul_many(zmp, other, v, mv)
    return True, v, mv, -w, rows, upper_side


def dense(a: FloatArray) -> tuple[ZmpRows, FloatArray]:
    """The arguments of :func:`repair` for a dense M (N = 0: every row is dense)."""
    empty = np.zeros((0, 0))
    none = ZmpRows(empty, empty, empty, empty, np.zeros((0, 0)), np.zeros(0), np.zeros(0))
    return none, np.ascontiguousarray(a, dtype=float)


def repair(
    zmp: ZmpRows,
    other: FloatArray,
    equality: NDArray[np.bool_],
    guess: FloatArray,
    f: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    *,
    max_steps: int,
    primal_tol: float,
    dual_tol: float,
    work_factor: FloatArray,
    work_columns: FloatArray,
) -> tuple[int, int, FloatArray, FloatArray]:
    """Primal-dual active-set steps on the LDP from the working set ``guess``.

    Args:
        zmp: the ZMP rows of M (module docstring); other: its remaining rows, (m - 2N, n).
        equality: rows held as equalities (always in the working set), (m,).
        guess: the starting working set, +1 (upper bound), -1 (lower) or 0 per row, (m,).
        f: linear term, (n,); lower, upper: row bounds, (m,).
        max_steps: at most this many steps (the method can cycle; then the caller finishes
            with a dual active-set solver from the last working set).
        primal_tol: feasibility tolerance of every row (units of the rows);
        dual_tol: sign tolerance of the multipliers.
        work_factor, work_columns: scratch arrays of shape (m, m) and (m - 2N, m).

    Returns:
        (status, steps, v (n,), pattern (m,)): status :data:`OPTIMAL` with the optimum and its
        active set; :data:`NOT_CONVERGED` with the last working set (a warm start); or
        :data:`DEGENERATE` with ``guess`` back.
    """
    return _repair(
        tuple(zmp), other, equality, guess, f, lower, upper, max_steps, primal_tol, dual_tol,
        work_factor, work_columns,
    )  # fmt: skip


def affine_map(
    zmp: ZmpRows,
    other: FloatArray,
    equality: NDArray[np.bool_],
    pattern: FloatArray,
    f: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    *,
    work_factor: FloatArray,
    work_columns: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.int64], NDArray[np.bool_]] | None:
    """The optimum on the working set ``pattern`` for q data vectors at once.

    ``f`` (n, q), ``lower`` and ``upper`` (m, q) are the linear term and the bounds as columns
    (the affine data maps of ``solver.py`` with their constant column); returns
    (v (n, q), M v (m, q), multipliers (|W|, q), rows of W, upper-bound side of each), or
    None if the rows of W are linearly dependent. Nothing is checked: the caller decides where
    the working set is optimal.
    """
    ok, v, mv, lam, rows, upper_side = _affine_map(
        tuple(zmp), other, equality, pattern, f, lower, upper, work_factor, work_columns
    )
    return (v, mv, lam, rows, upper_side) if ok else None
