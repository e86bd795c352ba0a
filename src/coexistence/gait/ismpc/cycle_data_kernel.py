"""Compiled cycle data of the two-stage position stage in LDP form (``solver.py``): the
bounds and linear term (:func:`cycle_data`), the rows of M other than the ZMP rows
(:func:`other_rows`), the decision vector x = T v of an LDP solution (:func:`to_decision`)
and the previous cycle's active set moved to this cycle's rows (:func:`shift_active`).

One call writes what a cycle's QP needs from its :class:`~.problem.StageInput` once the
workspace (the footstep yaws' box rotation) is known: the linear term ``f = T^T q`` of the LDP
and the lower and upper bounds of every row, the same numbers as ``FastSolver._data`` followed
by ``_Transform.linear`` (to rounding), without the thirty-odd small numpy operations of that
path. Rows, in order:

- ZMP rows (eq. 3.13), 2N: the box of half sides (hx, hy) about the moving constraint centre
  ``W_fixed f_fixed + W_free f_free``, rotated by the box yaws (cos, sin); the free footsteps
  are decision variables (their part is in M), so the bounds are ``+-h - R_i^T (x_z -
  W_fixed,i f_fixed)``, the y half side widened by the initial stance's half width where the
  predicted sample is in the initial stance;
- kinematic rows (eq. 3.14), 2M: ``+-(feasibility_x)`` along the previous footstep's x axis,
  ``s_j ell +- feasibility_y`` along its y axis, a fixed previous footstep's position moved to
  the right-hand side;
- the stability constraint (eq. 3.15), 2 equalities: ``x_c + x_c'/eta - x_z - tail`` per axis;
- half-planes (eq. 5.14): their lower bounds are written by the caller.

q (eq. 3.12 and the footstep regularisation): ``q_z = 2 k V_u^T (V_s x - v_ref)`` per axis and
``q_f = -2 beta D^T e`` with the regularisation targets e_j = R(yaw_p) d_j^nom (+ f_p when the
previous footstep p is fixed). The caller passes the products with T^T prepared per horizon
pattern (``T_z^T 2 k V_u^T V_s``, ``-T_z^T 2 k V_u^T``, and ``-2 beta T_f^T D^T``, one for
both axes: the two footstep blocks of H are equal).

The other rows (:func:`other_rows`) are those of ``constraints.kinematic_matrix``, the
stability rows and ``constraints.half_plane_rows`` times T: with the footstep block T_f (upper
triangular, the same for both axes), kinematic row j of footstep j with predecessor p is
``(c, s) (T_f,j - T_f,q)`` and ``(-s, c) (T_f,j - T_f,q)`` (q = p - F when p is a decision
footstep, else no second term; c, s: cos and sin of p's yaw), a half-plane on footstep j with
normal n is ``(n_x T_f,j, n_y T_f,j)``, and the stability rows are prepared (row times T_z).

Compiled when this module is imported (an explicit signature, cached on disk by numba), so no
IS-MPC cycle pays for compilation.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: positions in the ``scalars`` argument of :func:`cycle_data`
(ETA, HALF_X, HALF_Y, STANCE_HALF_WIDTH, LATERAL, FEASIBILITY_X, FEASIBILITY_Y,
 STANCE_HALF_LENGTH) = range(8)  # fmt: skip
N_SCALARS = 8

# inputs read-only (the stage input's arrays are; a writable array converts), outputs writable
_M = nb.types.Array(nb.float64, 2, "A", readonly=True)
_V = nb.types.Array(nb.float64, 1, "A", readonly=True)
_BOOL = nb.types.Array(nb.boolean, 1, "A", readonly=True)
_INT = nb.types.Array(nb.int64, 1, "A", readonly=True)
_OUT = nb.float64[::1]


@nb.njit(
    nb.void(
        _M,
        _V,
        _V,
        nb.boolean,
        _M,
        _M,
        _V,
        _V,
        _BOOL,
        _INT,
        nb.int64,
        _V,
        _V,
        _M,
        _M,
        _M,
        _M,
        _M,
        _M,
        _M,
        _OUT,
        _OUT,
        _OUT,
    ),
    cache=True,
)
def cycle_data(  # pragma: no cover - compiled
    state,  # (2, 3): (x_c, x_c', x_z) per axis, planning frame
    tail,  # (2,) m
    scalars,  # (N_SCALARS,): see the constants above
    stability,  # bool: the two rows of eq. 3.15 follow the kinematic rows
    weight_fixed,  # (N, F)
    fixed_positions,  # (F, 2) m
    cos,  # (N,) box yaws
    sin,
    in_stance,  # (N,) bool
    previous,  # (M,) slot of each decision footstep's predecessor in fixed + free
    n_fixed,  # F
    yaws,  # (F + M,) rad
    free_sides,  # (M,) +1 / -1
    state_x,  # (N, 3): T_zx^T 2 k_x V_u^T V_s
    state_y,
    reference_x,  # (N, N): -T_zx^T 2 k_x V_u^T
    reference_y,
    velocity_reference,  # (N, 2) m/s
    nominal_steps,  # (M, 2) m
    foot,  # (M, M): -2 beta T_f^T D^T (the same T_f for both axes)
    f,  # out (2N + 2M,): T^T q
    lower,  # out (rows,)
    upper,  # out (rows,)
):
    n = cos.shape[0]
    m = previous.shape[0]
    hx, hy = scalars[HALF_X], scalars[HALF_Y]
    widen = in_stance[0]
    zx, zy = state[0, 2], state[1, 2]
    for i in range(n):
        px, py = zx, zy
        for k in range(n_fixed):
            w = weight_fixed[i, k]
            px -= w * fixed_positions[k, 0]
            py -= w * fixed_positions[k, 1]
        c, s = cos[i], sin[i]
        lx = c * px + s * py
        ly = c * py - s * px
        hxs = hx + scalars[STANCE_HALF_LENGTH] if widen and in_stance[i] else hx
        upper[i] = hxs - lx
        lower[i] = -hxs - lx
        hys = hy + scalars[STANCE_HALF_WIDTH] if widen and in_stance[i] else hy
        upper[n + i] = hys - ly
        lower[n + i] = -hys - ly
    r = 2 * n
    for j in range(m):
        p = previous[j]
        sx = sy = 0.0
        if p < n_fixed:
            c, s = math.cos(yaws[p]), math.sin(yaws[p])
            fx, fy = fixed_positions[p, 0], fixed_positions[p, 1]
            sx, sy = c * fx + s * fy, -s * fx + c * fy
        centre = free_sides[j] * scalars[LATERAL]
        lower[r + j] = -scalars[FEASIBILITY_X] + sx
        upper[r + j] = scalars[FEASIBILITY_X] + sx
        lower[r + m + j] = centre - scalars[FEASIBILITY_Y] + sy
        upper[r + m + j] = centre + scalars[FEASIBILITY_Y] + sy
    r += 2 * m
    if stability:
        for axis in range(2):
            rhs = state[axis, 0] + state[axis, 1] / scalars[ETA] - state[axis, 2] - tail[axis]
            lower[r + axis] = rhs
            upper[r + axis] = rhs
    for i in range(n):
        ax = state_x[i, 0] * state[0, 0] + state_x[i, 1] * state[0, 1]
        ax += state_x[i, 2] * state[0, 2]
        ay = state_y[i, 0] * state[1, 0] + state_y[i, 1] * state[1, 1]
        ay += state_y[i, 2] * state[1, 2]
        for k in range(n):
            ax += reference_x[i, k] * velocity_reference[k, 0]
            ay += reference_y[i, k] * velocity_reference[k, 1]
        f[i] = ax
        f[n + i] = ay
    ex = np.empty(m)
    ey = np.empty(m)
    for j in range(m):
        p = previous[j]
        c, s = math.cos(yaws[p]), math.sin(yaws[p])
        dx, dy = nominal_steps[j, 0], nominal_steps[j, 1]
        ex[j] = c * dx - s * dy
        ey[j] = s * dx + c * dy
        if p < n_fixed:
            ex[j] += fixed_positions[p, 0]
            ey[j] += fixed_positions[p, 1]
    for j in range(m):
        bx = by = 0.0
        for k in range(m):
            bx += foot[j, k] * ex[k]
            by += foot[j, k] * ey[k]
        f[2 * n + j] = bx
        f[2 * n + m + j] = by


@nb.njit(
    nb.void(_INT, nb.int64, _V, _M, _V, _V, nb.boolean, _INT, _M, nb.int64, nb.float64[:, ::1]),
    cache=True,
)
def other_rows(  # pragma: no cover - compiled
    previous,  # (M,) slot of each decision footstep's predecessor in fixed + free
    n_fixed,  # F
    yaws,  # (F + M,) rad
    foot,  # (M, M): T_f
    row_x,  # (N,): stability row times T_zx
    row_y,
    stability,  # bool: the two rows of eq. 3.15 follow the kinematic rows
    plane_steps,  # (K,) decision footstep of each half-plane
    plane_normals,  # (K, 2) planning frame
    n,  # N
    out,  # out (2M + 2 + K, 2N + 2M): the rows, in that order
):
    out[:, :] = 0.0
    m = previous.shape[0]
    fx, fy = 2 * n, 2 * n + m
    for j in range(m):
        p = previous[j]
        c, s = math.cos(yaws[p]), math.sin(yaws[p])
        q = p - n_fixed
        for k in range(m):
            d = foot[j, k] - (foot[q, k] if q >= 0 else 0.0)
            out[j, fx + k] = c * d
            out[j, fy + k] = s * d
            out[m + j, fx + k] = -s * d
            out[m + j, fy + k] = c * d
    r = 2 * m
    if stability:
        for i in range(n):
            out[r, i] = row_x[i]
            out[r + 1, n + i] = row_y[i]
        r += 2
    for i in range(plane_steps.shape[0]):
        j = plane_steps[i]
        for k in range(m):
            out[r + i, fx + k] = plane_normals[i, 0] * foot[j, k]
            out[r + i, fy + k] = plane_normals[i, 1] * foot[j, k]


_CM = nb.types.Array(nb.float64, 2, "C", readonly=True)
_CV = nb.types.Array(nb.float64, 1, "C", readonly=True)


@nb.njit(nb.void(_CV, _CM, _CM, _CM, nb.float64[::1]), cache=True, fastmath={"reassoc", "contract"})
def to_decision(v, zmp_x, zmp_y, foot, out):  # pragma: no cover - compiled
    """out = T v for the two-stage layout (x and y ZMP velocities, x and y footsteps): T is
    block diagonal with the upper triangular blocks T_zx, T_zy (N, N) and T_f (M, M) twice."""
    n, m = zmp_x.shape[0], foot.shape[0]
    for block, start, size in (
        (zmp_x, 0, n),
        (zmp_y, n, n),
        (foot, 2 * n, m),
        (foot, 2 * n + m, m),
    ):
        for i in range(size):
            total = 0.0
            for k in range(i, size):
                total += block[i, k] * v[start + k]
            out[start + i] = total


@nb.njit(nb.void(_V, nb.int64, nb.int64, nb.int64, nb.int64, nb.int64, nb.float64[::1]), cache=True)
def shift_active(previous, n, groups, m_previous, m, moved, out):  # pragma: no cover - compiled
    """out = the previous cycle's active set (+1 / -1 / 0 per row) on this cycle's rows: ZMP
    rows one sample earlier (the entering last sample as the one before it), footstep rows of
    each of the ``groups`` (x, y and, single stage, yaw) moved by ``moved`` footsteps (the
    footsteps that touched down since); a footstep new to the horizon inactive. ``out`` is
    this cycle's row count long; rows after the footstep rows are left for the caller."""
    out[:] = 0.0
    for i in range(n - 1):
        out[i] = previous[i + 1]
        out[n + i] = previous[n + i + 1]
    out[n - 1] = previous[n - 1]
    out[2 * n - 1] = previous[2 * n - 1]
    for r in range(m):
        old = r + moved
        if 0 <= old < m_previous:
            for g in range(groups):
                out[2 * n + g * m + r] = previous[2 * n + g * m_previous + old]
