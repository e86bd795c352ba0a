"""Prediction matrices of the dynamically extended LIP (eq. 3.10), one horizontal axis.

With the exact discretization x^(i+1) = A_d x^i + B_d x_z'^(i+1), state x = (x_c, x_c', x_z)
and the ZMP velocity constant over each sample (``coexistence.gait.lipm``), the predicted state
at sample i = 1..N is ``x^i = A_d^i x^0 + sum_(l<=i) A_d^(i-l) B_d x_z'^l``. Stacking the rows::

    x_c  = Pc_s x^0 + Pc_u x_z',    x_c' = Pv_s x^0 + Pv_u x_z',    x_z = Pz_s x^0 + Pz_u x_z'

with ``P*_s`` of shape (N, 3) and ``P*_u`` lower triangular (N, N). ``Pz_u = delta * tril(1)``
is the ZMP integration of eq. 3.13.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.gait.lipm import extended_discretization

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Prediction:
    """Stacked prediction matrices (see the module docstring); positions in m, velocities m/s.

    Attributes:
        com_s, com_u: CoM position rows, shapes (N, 3), (N, N).
        vel_s, vel_u: CoM velocity rows, shapes (N, 3), (N, N).
        zmp_s, zmp_u: ZMP rows, shapes (N, 3), (N, N).
    """

    com_s: FloatArray
    com_u: FloatArray
    vel_s: FloatArray
    vel_u: FloatArray
    zmp_s: FloatArray
    zmp_u: FloatArray


def prediction_matrices(eta: float, delta: float, n_samples: int) -> Prediction:
    """Build the :class:`Prediction` of N = ``n_samples`` samples of ``delta`` (s)."""
    a, b = extended_discretization(eta, delta)
    n = n_samples
    free = np.zeros((n, 3, 3))
    forced = np.zeros((n, 3))  # A^(i-1) B for i = 1..N
    power = np.eye(3)
    for i in range(n):
        forced[i] = power @ b
        power = a @ power
        free[i] = power
    rows_u = np.zeros((3, n, n))
    for i in range(n):
        for lag in range(i + 1):
            rows_u[:, i, i - lag] = forced[lag]
    matrices = (
        free[:, 0, :],
        rows_u[0],
        free[:, 1, :],
        rows_u[1],
        free[:, 2, :],
        rows_u[2],
    )
    frozen = tuple(np.array(m, dtype=float, order="C") for m in matrices)
    for m in frozen:
        m.setflags(write=False)
    return Prediction(*frozen)
