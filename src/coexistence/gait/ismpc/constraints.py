"""Linear constraints of the two-stage IS-MPC position stage (thesis sec. 3.3.2).

All rows are written ``lower <= A x <= upper`` over the :class:`DecisionLayout` vector, in the
planning frame. Each builder returns the matrix (which only depends on the horizon pattern and
the footstep yaws, so it can be cached) separately from the bounds (which depend on the
measured state and the fixed footsteps).

- ZMP constraint (eq. 3.13), rotated with each foot: for predicted sample i with
  centre c_i = (1 - alpha_i) f_a + alpha_i f_b (the moving constraint of double support, a
  fixed foot in single support) and box yaw theta_i = (1 - alpha_i) theta_a + alpha_i theta_b,
  ``-d^z/2 <= R_i^T (x_z^k + delta sum_(l<=i) x_z'^l - c_i) <= d^z/2``; 2N rows, first the
  N rows along the boxes' x axes, then the N along their y axes.
- Kinematic feasibility (eq. 3.14), alternating left/right: for decision footstep j with
  predecessor p, ``R_p^T (f_j - f_p)`` in the box of half-sides (x_f^max, y_f^max) centred at
  (0, s_j ell), s_j = +1 for a left foot; 2M rows (x rows then y rows).
- Stability constraint (eq. 3.15, :mod:`.stability`): one equality per axis.
- Extra half-planes (eq. 5.14): one row each, ``n^T f_j >= n^T B``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from coexistence.gait.ismpc.layout import DecisionLayout
from coexistence.gait.ismpc.parameters import MpcParameters
from coexistence.gait.ismpc.prediction import Prediction
from coexistence.gait.ismpc.problem import FootstepHalfPlane, StageInput

FloatArray = NDArray[np.float64]


def box_yaws(inp: StageInput) -> FloatArray:
    """theta_i of the ZMP box at each predicted sample (rad), shape (N,)."""
    s = inp.structure
    return (1.0 - s.alpha) * inp.yaws[s.slot_a] + s.alpha * inp.yaws[s.slot_b]


def zmp_matrix(
    layout: DecisionLayout, pred: Prediction, structure_w: FloatArray, theta: FloatArray
) -> FloatArray:
    """Rows of eq. 3.13 (2N, n) for box yaws ``theta`` (N,) and free weights (N, M)."""
    return zmp_rows(layout, pred.zmp_u, pred.zmp_u, structure_w, theta)


def zmp_rows(
    layout: DecisionLayout,
    zu_x: FloatArray,
    zu_y: FloatArray,
    structure_w: FloatArray,
    theta: FloatArray,
    out: FloatArray | None = None,
) -> FloatArray:
    """Rows of eq. 3.13 (2N, n) with the ZMP integration ``zu_x``, ``zu_y`` (N, N) of each
    axis and the free weights (N, M) given; the rotation by ``theta`` (N,) only scales rows,
    so the matrices may already be right-multiplied by a per-axis change of variables (the
    fast solver's LDP form, :mod:`.solver`). ``out`` (2N, n), if given, is filled."""
    n = layout.n_samples
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    a = np.empty((2 * n, layout.size)) if out is None else out
    zx, zy, fx, fy = (
        layout.zmp_velocity_x,
        layout.zmp_velocity_y,
        layout.footstep_x,
        layout.footstep_y,
    )
    top, bottom = a[:n], a[n:]
    np.multiply(c, zu_x, out=top[:, zx])
    np.multiply(s, zu_y, out=top[:, zy])
    np.multiply(-c, structure_w, out=top[:, fx])
    np.multiply(-s, structure_w, out=top[:, fy])
    np.multiply(-s, zu_x, out=bottom[:, zx])
    np.multiply(c, zu_y, out=bottom[:, zy])
    np.multiply(s, structure_w, out=bottom[:, fx])
    np.multiply(-c, structure_w, out=bottom[:, fy])
    if layout.with_yaw:
        a[:, layout.footstep_yaw] = 0.0
    return a


def zmp_bounds(
    params: MpcParameters,
    inp: StageInput,
    theta: FloatArray,
    half_sides: tuple[float, float] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Bounds of eq. 3.13 (2N,) each: +-d^z/2 - R_i^T (x_z^k - fixed part of c_i).

    ``half_sides`` overrides (d_x^z/2, d_y^z/2) (the single stage's reduced box)."""
    fixed_c = inp.structure.weight_fixed @ inp.fixed_positions  # (N, 2)
    px = inp.state[0, 2] - fixed_c[:, 0]
    py = inp.state[1, 2] - fixed_c[:, 1]
    c, s = np.cos(theta), np.sin(theta)
    local_x = c * px + s * py
    local_y = -s * px + c * py
    hx0, hy0 = (
        (0.5 * params.zmp_box_x, 0.5 * params.zmp_box_y) if half_sides is None else half_sides
    )
    hx: float | FloatArray = hx0
    hy: float | FloatArray = hy0
    stance = inp.structure.in_stance
    if stance[0]:  # the initial stance's box spans both standing feet
        hx = np.where(stance, hx + inp.stance_half_length, hx)
        hy = np.where(stance, hy + inp.stance_half_width, hy)
    lower = np.concatenate([-hx - local_x, -hy - local_y])
    upper = np.concatenate([hx - local_x, hy - local_y])
    return lower, upper


def kinematic_matrix(layout: DecisionLayout, inp: StageInput) -> FloatArray:
    """Rows of eq. 3.14 (2M, n)."""
    s = inp.structure
    m, n_fixed = layout.n_footsteps, len(s.fixed)
    a = np.zeros((2 * m, layout.size))
    fx, fy = layout.footstep_x.start, layout.footstep_y.start
    for j in range(m):
        p = int(s.previous[j])
        c, sn = np.cos(inp.yaws[p]), np.sin(inp.yaws[p])
        a[j, fx + j], a[j, fy + j] = c, sn
        a[m + j, fx + j], a[m + j, fy + j] = -sn, c
        if p >= n_fixed:
            q = p - n_fixed
            a[j, fx + q], a[j, fy + q] = -c, -sn
            a[m + j, fx + q], a[m + j, fy + q] = sn, -c
    return a


def kinematic_bounds(
    params: MpcParameters, inp: StageInput, layout: DecisionLayout
) -> tuple[FloatArray, FloatArray]:
    """Bounds of eq. 3.14 (2M,) each, the fixed predecessors moved to the right-hand side."""
    s = inp.structure
    m, n_fixed = layout.n_footsteps, len(s.fixed)
    lower, upper = np.zeros(2 * m), np.zeros(2 * m)
    for j in range(m):
        p = int(s.previous[j])
        sx = sy = 0.0
        if p < n_fixed:
            yaw = float(inp.yaws[p])
            c, sn = math.cos(yaw), math.sin(yaw)
            fx, fy = float(inp.fixed_positions[p, 0]), float(inp.fixed_positions[p, 1])
            sx, sy = c * fx + sn * fy, -sn * fx + c * fy
        centre_y = float(inp.free_sides[j]) * params.lateral_distance
        lower[j] = -params.feasibility_x + sx
        upper[j] = params.feasibility_x + sx
        lower[m + j] = centre_y - params.feasibility_y + sy
        upper[m + j] = centre_y + params.feasibility_y + sy
    return lower, upper


def stability_matrix(layout: DecisionLayout, row: FloatArray) -> FloatArray:
    """The two equality rows of eq. 3.15 (2, n) for the weights ``row``: (N,) for both axes
    or (2, N) per axis (:func:`.stability.stability_rows`)."""
    rows = np.broadcast_to(row, (2, layout.n_samples))
    a = np.zeros((2, layout.size))
    a[0, layout.zmp_velocity_x] = rows[0]
    a[1, layout.zmp_velocity_y] = rows[1]
    return a


def stability_rhs(eta: float, inp: StageInput) -> FloatArray:
    """x_c + x_c'/eta - x_z - tail per axis (m), shape (2,)."""
    st = inp.state
    return st[:, 0] + st[:, 1] / eta - st[:, 2] - inp.tail


def half_plane_rows(
    layout: DecisionLayout, planes: tuple[FootstepHalfPlane, ...]
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Rows of eq. 5.14 (K, n), lower bounds n^T B (K,), upper bounds +inf (K,)."""
    a = np.zeros((len(planes), layout.size))
    lower = np.zeros(len(planes))
    for r, plane in enumerate(planes):
        a[r, layout.footstep_x.start + plane.footstep] = plane.normal[0]
        a[r, layout.footstep_y.start + plane.footstep] = plane.normal[1]
        lower[r] = float(plane.normal @ plane.point)
    return a, lower, np.full(len(planes), np.inf)
