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
or (-s, c): a few flops from the prepared Z Z^T, instead of a product over n columns.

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
        gram_x, gram_y: Z_x Z_x^T and Z_y Z_y^T, (N, N).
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


_MAT = nb.float64[:, ::1]
_VEC = nb.float64[::1]
_ZMP = nb.types.Tuple((_MAT, _MAT, _MAT, _MAT, _MAT, _VEC, _VEC))


@nb.njit(nb.void(_ZMP, _MAT, _VEC, _VEC), cache=True)
def _mul(zmp, other, x, out):  # pragma: no cover - compiled
    """out = M x, (m,)."""
    zx, zy, _, _, u, c, s = zmp
    n, m_feet = zx.shape[0], u.shape[1]
    if n > 0:
        px = np.dot(zx, x[:n]) - np.dot(u, x[2 * n : 2 * n + m_feet])
        py = np.dot(zy, x[n : 2 * n]) - np.dot(u, x[2 * n + m_feet : 2 * n + 2 * m_feet])
        for i in range(n):
            out[i] = c[i] * px[i] + s[i] * py[i]
            out[n + i] = c[i] * py[i] - s[i] * px[i]
    if other.shape[0] > 0:
        out[2 * n :] = np.dot(other, x)


@nb.njit(nb.void(_ZMP, _MAT, _VEC, _VEC), cache=True)
def _mul_transposed(zmp, other, lam, out):  # pragma: no cover - compiled
    """out = M^T lam, (n,)."""
    zx, zy, _, _, u, c, s = zmp
    n, m_feet = zx.shape[0], u.shape[1]
    if other.shape[0] > 0:
        out[:] = np.dot(lam[2 * n :], other)
    else:
        out[:] = 0.0
    if n > 0:
        a = c * lam[:n] - s * lam[n : 2 * n]
        b = s * lam[:n] + c * lam[n : 2 * n]
        out[:n] += np.dot(a, zx)
        out[n : 2 * n] += np.dot(b, zy)
        out[2 * n : 2 * n + m_feet] -= np.dot(a, u)
        out[2 * n + m_feet : 2 * n + 2 * m_feet] -= np.dot(b, u)


@nb.njit(nb.void(_MAT, nb.int64, nb.int64), cache=True)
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
)
def _repair(  # pragma: no cover - compiled
    zmp, other, equality, guess, f, lower, upper, max_steps, primal_tol, dual_tol, chol, columns
):  # fmt: skip
    m = equality.size
    # Gram entries (module docstring): ZMP row r is alpha_r [Z_x, -U] + beta_r [Z_y, -U] of
    # sample[r]; the column of a dense row is one product with M, once per call
    _, _, gx, gy, u, cos, sin = zmp
    n_samples = gx.shape[0]
    n2 = 2 * n_samples
    feet = np.dot(u, u.T) if n_samples > 0 else np.zeros((0, 0))
    known = np.zeros(other.shape[0], np.bool_)

    def entry(r, q):
        if r >= n2 or q >= n2:
            o, p = (r, q) if r >= n2 else (q, r)
            if not known[o - n2]:
                _mul(zmp, other, other[o - n2], columns[o - n2])
                known[o - n2] = True
            return columns[o - n2, p]
        i, j = r % n_samples, q % n_samples
        ar, br = (cos[i], sin[i]) if r < n_samples else (-sin[i], cos[i])
        aq, bq = (cos[j], sin[j]) if q < n_samples else (-sin[j], cos[j])
        return ar * aq * (gx[i, j] + feet[i, j]) + br * bq * (gy[i, j] + feet[i, j])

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
    if k > 0:  # the factor of the starting set in one Cholesky factorisation
        g = np.empty((k, k))
        for i in range(k):
            for j in range(i + 1):
                g[i, j] = entry(rows[i], rows[j])
                g[j, i] = g[i, j]
        try:
            factor = np.linalg.cholesky(g)
        except Exception:  # not positive definite: dependent rows
            return DEGENERATE, 0, f.copy(), guess.copy()
        for i in range(k):
            if not factor[i, i] * factor[i, i] > _DEPENDENT * g[i, i]:
                return DEGENERATE, 0, f.copy(), guess.copy()
            chol[i, : i + 1] = factor[i, : i + 1]
    n = f.size
    mf = np.empty(m)
    _mul(zmp, other, f, mf)
    lam = np.zeros(m)
    y = np.empty(m)
    b = np.empty(m)
    v = np.empty(n)
    mv = np.empty(m)
    for step in range(1, max_steps + 1):
        # the equality-constrained optimum on the working set: L L^T w = b_W + M_W f
        for i in range(k):
            b[i] = upper[rows[i]] if upper_side[i] else lower[rows[i]]
            s = b[i] + mf[rows[i]]
            for j in range(i):
                s -= chol[i, j] * y[j]
            y[i] = s / chol[i, i]
        for i in range(k - 1, -1, -1):
            s = y[i]
            for j in range(i + 1, k):
                s -= chol[j, i] * y[j]
            y[i] = s / chol[i, i]
        lam[:] = 0.0
        for i in range(k):
            lam[rows[i]] = -y[i]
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
        # add the violated rows
        n_violated = 0
        for r in range(m):
            above = mv[r] > upper[r] + primal_tol
            if not (above or mv[r] < lower[r] - primal_tol):
                continue
            n_violated += 1
            pattern[r] = 1.0 if above else -1.0
            c = chol[k, :k]
            for i in range(k):
                s = entry(rows[i], r)
                for j in range(i):
                    s -= chol[i, j] * c[j]
                c[i] = s / chol[i, i]
            diagonal = entry(r, r)
            d2 = diagonal - np.dot(c, c)
            if not d2 > _DEPENDENT * diagonal:
                return DEGENERATE, step, v, guess.copy()
            chol[k, k] = math.sqrt(d2)
            rows[k] = r
            upper_side[k] = above
            k += 1
        if n_wrong + n_violated == 0:
            return OPTIMAL, step, v, pattern
    return NOT_CONVERGED, max_steps, v, pattern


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
