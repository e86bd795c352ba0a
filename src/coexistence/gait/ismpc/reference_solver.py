"""The slow, obvious reference: the QP assembled densely every call and solved by a generic
solver through qpsolvers (no caching, no warm start).

It is the definition the fast path (:mod:`.solver`) is tested against, and the "generic path" of
the benchmark (dense matrices rebuilt each cycle, DAQP through qpsolvers).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from coexistence.gait.ismpc.qp import DenseQp

FloatArray = NDArray[np.float64]


def solve_dense(qp: DenseQp, *, solver: str = "daqp") -> FloatArray | None:
    """Solve ``qp`` with ``solver`` (a qpsolvers backend name); None if it fails.

    Equality rows (lower == upper) become ``A x = b``; each finite side of the other rows
    becomes a row of ``G x <= h``.
    """
    from qpsolvers import solve_qp

    eq = qp.equality
    ineq = ~eq
    a_in, lo, up = qp.matrix[ineq], qp.lower[ineq], qp.upper[ineq]
    has_up, has_lo = np.isfinite(up), np.isfinite(lo)
    g = np.vstack([a_in[has_up], -a_in[has_lo]])
    h = np.concatenate([up[has_up], -lo[has_lo]])
    a_eq = qp.matrix[eq] if eq.any() else None
    b_eq = qp.lower[eq] if eq.any() else None
    x = solve_qp(qp.hessian, qp.linear, g, h, a_eq, b_eq, solver=solver)
    if x is None or not np.all(np.isfinite(x)):
        return None
    return np.asarray(x, dtype=float)
