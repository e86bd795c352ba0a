"""Single-stage IS-MPC (end of thesis sec. 3.3.2): footstep yaws as decision variables.

To keep every constraint linear while theta_j is optimised together with the positions:

- ZMP constraint: the box keeps the orientation of the current support foot (the planning
  frame's axes) with its sides reduced by sqrt(2): a square of side d/sqrt(2) is contained in
  a square of side d about the same centre whatever the relative rotation (Fig. 3.6, left).
  The moving constraint of double support moves this axis-aligned box.
- Kinematic feasibility: the region of f_j in the frame of its predecessor p is replaced by a
  reduced box of half-sides (x_f^max, y_f^max) / sqrt(2) with the planning frame's
  orientation, translated with theta_p: its centre f_p + R(theta_p) (0, s_j ell) is linearised
  to f_p + (-s_j ell theta_p, s_j ell) (Fig. 3.6, right), i.e.
  ``|x_j - x_p + s_j ell theta_p| <= x_f^max/sqrt(2)``,
  ``|y_j - y_p - s_j ell| <= y_f^max/sqrt(2)``.
- Orientation: ``|theta_j - theta_p| <= theta_max`` and the cost of eq. 3.11 with weight
  ``orientation_weight`` is added to eq. 3.12.
- The stability constraint (eq. 3.15) is unchanged.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from coexistence.gait.ismpc.constraints import (
    stability_matrix,
    stability_rhs,
    zmp_bounds,
    zmp_matrix,
)
from coexistence.gait.ismpc.layout import DecisionLayout
from coexistence.gait.ismpc.parameters import Formulation, MpcParameters
from coexistence.gait.ismpc.prediction import Prediction
from coexistence.gait.ismpc.problem import StageInput
from coexistence.gait.ismpc.qp import DenseQp, difference_operator, finish_qp

FloatArray = NDArray[np.float64]

_SQRT2 = math.sqrt(2.0)


def reduced_zmp_half_sides(params: MpcParameters) -> tuple[float, float]:
    """(d_x^z, d_y^z) / (2 sqrt 2) (m)."""
    return 0.5 * params.zmp_box_x / _SQRT2, 0.5 * params.zmp_box_y / _SQRT2


def kinematic_matrix(params: MpcParameters, layout: DecisionLayout, inp: StageInput) -> FloatArray:
    """Rows (3M, n): translated x rows, y rows, orientation rows."""
    s = inp.structure
    m, n_fixed = layout.n_footsteps, len(s.fixed)
    a = np.zeros((3 * m, layout.size))
    fx, fy, ft = layout.footstep_x.start, layout.footstep_y.start, layout.footstep_yaw.start
    ell = params.lateral_distance
    for j in range(m):
        p = int(s.previous[j])
        a[j, fx + j] = 1.0
        a[m + j, fy + j] = 1.0
        a[2 * m + j, ft + j] = 1.0
        if p >= n_fixed:
            q = p - n_fixed
            a[j, fx + q] = -1.0
            a[j, ft + q] = inp.free_sides[j] * ell
            a[m + j, fy + q] = -1.0
            a[2 * m + j, ft + q] = -1.0
    return a


def kinematic_bounds(
    params: MpcParameters, layout: DecisionLayout, inp: StageInput
) -> tuple[FloatArray, FloatArray]:
    """Bounds (3M,) each of :func:`kinematic_matrix`, fixed predecessors moved right."""
    s = inp.structure
    m, n_fixed = layout.n_footsteps, len(s.fixed)
    hx, hy = params.feasibility_x / _SQRT2, params.feasibility_y / _SQRT2
    ell = params.lateral_distance
    lower, upper = np.zeros(3 * m), np.zeros(3 * m)
    for j in range(m):
        p = int(s.previous[j])
        side = inp.free_sides[j]
        sx = sy = st = 0.0
        if p < n_fixed:
            fp = inp.fixed_positions[p]
            sx = fp[0] - side * ell * inp.yaws[p]
            sy = fp[1]
            st = inp.yaws[p]
        lower[j], upper[j] = sx - hx, sx + hx
        lower[m + j], upper[m + j] = sy + side * ell - hy, sy + side * ell + hy
        lower[2 * m + j], upper[2 * m + j] = st - params.theta_max, st + params.theta_max
    return lower, upper


def assemble_single_stage(
    params: MpcParameters, pred: Prediction, inp: StageInput, stability_row: FloatArray
) -> DenseQp:
    """The single-stage QP, densely."""
    assert params.formulation is Formulation.SINGLE_STAGE
    m = inp.structure.n_free
    layout = DecisionLayout(params.n_samples, m, with_yaw=True)
    d, _ = difference_operator(inp, len(inp.structure.fixed))
    zero = np.zeros(params.n_samples)
    zl, zu = zmp_bounds(params, inp, zero, reduced_zmp_half_sides(params))
    kl, ku = kinematic_bounds(params, layout, inp)
    rhs = stability_rhs(params.eta, inp)
    blocks = [
        zmp_matrix(layout, pred, inp.structure.weight_free, zero),
        kinematic_matrix(params, layout, inp),
        stability_matrix(layout, stability_row),
    ]
    return finish_qp(params, pred, layout, inp, d, blocks, [zl, kl, rhs], [zu, ku, rhs])
