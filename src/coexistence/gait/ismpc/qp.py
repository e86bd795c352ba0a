"""The dense position-stage QP (eq. 3.12-3.15): its type, its cost and the final assembly
step shared by both formulations (:mod:`.assembly` builds the constraint rows).

``minimize 1/2 x^T H x + q^T x  subject to  lower <= A x <= upper`` over the
:class:`DecisionLayout` vector; rows with ``lower == upper`` are equalities.

Cost (eq. 3.12), per axis a with weight k_a and the CoM velocity predicted by
:mod:`.prediction`: ``sum_i (x_z'^i)^2 + k_a (x_c'^i - v_a^i)^2``, i.e.
``H_aa = 2 (I + k_a Pv_u^T Pv_u)`` and ``q_a = 2 k_a Pv_u^T (Pv_s x^k - v_a)``.

Footsteps do not appear in eq. 3.12, so without more the Hessian is singular in their
directions (the footsteps are only pinned where a ZMP or kinematic constraint is active). We
add the regularising term ``epsilon sum_j |f_j - f_p - R_p d_j^nom|^2`` (p the footstep before
j, d_j^nom the nominal displacement of the reference velocity in p's frame); it makes H
positive definite, is translation and rotation invariant (its Hessian ``2 epsilon D^T D`` per
axis does not depend on the yaws) and, with epsilon = 1e-2 1/s^2, weighs about 1e-5 of the
tracking cost, so it only breaks ties (docs/ismpc.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.gait.ismpc.constraints import half_plane_rows
from coexistence.gait.ismpc.layout import DecisionLayout
from coexistence.gait.ismpc.parameters import MpcParameters
from coexistence.gait.ismpc.prediction import Prediction
from coexistence.gait.ismpc.problem import StageInput

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class DenseQp:
    """A dense QP ``min 1/2 x'Hx + q'x, lower <= A x <= upper`` (equalities: lower == upper).

    Attributes:
        hessian: H, shape (n, n).
        linear: q, shape (n,).
        matrix: A, shape (m, n).
        lower, upper: bounds, shape (m,) (may be infinite).
        layout: the decision-vector layout.
    """

    hessian: FloatArray
    linear: FloatArray
    matrix: FloatArray
    lower: FloatArray
    upper: FloatArray
    layout: DecisionLayout

    @property
    def equality(self) -> NDArray[np.bool_]:
        """Mask of the equality rows, shape (m,)."""
        return np.asarray(self.lower == self.upper)


def difference_operator(inp: StageInput, n_fixed: int) -> tuple[FloatArray, NDArray[np.int64]]:
    """D (M, M) with (D f)_j = f_j - f_p for free predecessors, and the predecessor slots."""
    prev = inp.structure.previous
    m = len(prev)
    d = np.eye(m)
    for j in range(m):
        if prev[j] >= n_fixed:
            d[j, prev[j] - n_fixed] = -1.0
    return d, prev


def regularisation_target(inp: StageInput) -> FloatArray:
    """e_j = R_p d_j^nom + (f_p if p is fixed) (m), shape (M, 2)."""
    n_fixed = len(inp.structure.fixed)
    prev = inp.structure.previous
    d = inp.nominal_steps
    e = np.empty_like(d)
    for j, p in enumerate(prev.tolist()):
        c, s = math.cos(inp.yaws[p]), math.sin(inp.yaws[p])
        e[j, 0] = c * d[j, 0] - s * d[j, 1]
        e[j, 1] = s * d[j, 0] + c * d[j, 1]
        if p < n_fixed:
            e[j] += inp.fixed_positions[p]
    return e


def cost_hessian(
    params: MpcParameters, pred: Prediction, layout: DecisionLayout, d: FloatArray
) -> FloatArray:
    """H of eq. 3.12 plus the footstep regularisation (and eq. 3.11 in the single stage)."""
    h = np.zeros((layout.size, layout.size))
    vu = pred.vel_u
    eye = np.eye(layout.n_samples)
    h[layout.zmp_velocity_x, layout.zmp_velocity_x] = 2.0 * (eye + params.k_x * vu.T @ vu)
    h[layout.zmp_velocity_y, layout.zmp_velocity_y] = 2.0 * (eye + params.k_y * vu.T @ vu)
    reg = 2.0 * params.footstep_cost_weight * d.T @ d
    h[layout.footstep_x, layout.footstep_x] = reg
    h[layout.footstep_y, layout.footstep_y] = reg
    if layout.with_yaw:
        w = 2.0 * params.orientation_weight / params.step_duration**2
        h[layout.footstep_yaw, layout.footstep_yaw] = w * d.T @ d
    return h


def cost_linear(
    params: MpcParameters, pred: Prediction, layout: DecisionLayout, inp: StageInput, d: FloatArray
) -> FloatArray:
    """q of eq. 3.12 plus the regularisation (and eq. 3.11 in the single stage)."""
    q = np.zeros(layout.size)
    vu, vs = pred.vel_u, pred.vel_s
    v = inp.velocity_reference
    q[layout.zmp_velocity_x] = 2.0 * params.k_x * vu.T @ (vs @ inp.state[0] - v[:, 0])
    q[layout.zmp_velocity_y] = 2.0 * params.k_y * vu.T @ (vs @ inp.state[1] - v[:, 1])
    e = regularisation_target(inp)
    eps = params.footstep_cost_weight
    q[layout.footstep_x] = -2.0 * eps * d.T @ e[:, 0]
    q[layout.footstep_y] = -2.0 * eps * d.T @ e[:, 1]
    if layout.with_yaw:
        n_fixed = len(inp.structure.fixed)
        prev = inp.structure.previous
        e0 = np.where(prev < n_fixed, inp.yaws[np.minimum(prev, len(inp.yaws) - 1)], 0.0)
        e0 = e0 + inp.omega * params.step_duration
        w = 2.0 * params.orientation_weight / params.step_duration**2
        q[layout.footstep_yaw] = -w * d.T @ e0
    return q


def finish_qp(
    params: MpcParameters,
    pred: Prediction,
    layout: DecisionLayout,
    inp: StageInput,
    d: FloatArray,
    blocks: list[FloatArray],
    lower: list[FloatArray],
    upper: list[FloatArray],
) -> DenseQp:
    """The dense QP from its constraint row blocks (and bounds), adding the forbidden
    half-planes of eq. 5.14 and the cost of eq. 3.12 (shared by both formulations)."""
    if inp.half_planes:
        a, lo, up = half_plane_rows(layout, inp.half_planes)
        blocks.append(a)
        lower.append(lo)
        upper.append(up)
    return DenseQp(
        hessian=cost_hessian(params, pred, layout, d),
        linear=cost_linear(params, pred, layout, inp, d),
        matrix=np.vstack(blocks),
        lower=np.concatenate(lower),
        upper=np.concatenate(upper),
        layout=layout,
    )
