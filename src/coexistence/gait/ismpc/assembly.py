"""The position-stage QP (eq. 3.12-3.15) assembled densely from scratch: the obvious path of
the dense reference (:mod:`.reference_solver`) and of the benchmark's generic baseline.

Two-stage and standard formulations here (ZMP rows eq. 3.13, kinematic rows eq. 3.14, the
stability constraint eq. 3.15 unless standard); the single stage in :mod:`.single_stage`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from coexistence.gait.ismpc.constraints import (
    box_yaws,
    kinematic_bounds,
    kinematic_matrix,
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
from coexistence.gait.ismpc.single_stage import assemble_single_stage

FloatArray = NDArray[np.float64]


def assemble_qp(
    params: MpcParameters, pred: Prediction, inp: StageInput, stability_row: FloatArray
) -> DenseQp:
    """Assemble the whole QP densely (the obvious path; used by the reference and generic
    solvers). ``stability_row`` is :func:`.stability.stability_row` for the parameters' tail."""
    if params.formulation is Formulation.SINGLE_STAGE:
        return assemble_single_stage(params, pred, inp, stability_row)
    m = inp.structure.n_free
    layout = DecisionLayout(params.n_samples, m)
    d, _ = difference_operator(inp, len(inp.structure.fixed))
    theta = box_yaws(inp)
    blocks = [zmp_matrix(layout, pred, inp.structure.weight_free, theta)]
    zl, zu = zmp_bounds(params, inp, theta)
    kl, ku = kinematic_bounds(params, inp, layout)
    blocks.append(kinematic_matrix(layout, inp))
    lower = [zl, kl]
    upper = [zu, ku]
    if params.formulation is not Formulation.STANDARD:
        rhs = stability_rhs(params.eta, inp)
        blocks.append(stability_matrix(layout, stability_row))
        lower.append(rhs)
        upper.append(rhs)
    return finish_qp(params, pred, layout, inp, d, blocks, lower, upper)
