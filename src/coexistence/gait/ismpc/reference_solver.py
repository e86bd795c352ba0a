"""The slow, obvious reference: the QP assembled densely every call and solved by a generic
solver through qpsolvers (no caching, no warm start).

It is the definition the fast path (:mod:`.solver`) is tested against, and the "generic path" of
the benchmark (dense matrices rebuilt each cycle, DAQP through qpsolvers).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from qpsolvers import solve_qp

from coexistence.gait.ismpc.qp import DenseQp

FloatArray = NDArray[np.float64]


def solve_dense(qp: DenseQp, *, solver: str = "daqp", polish: bool = True) -> FloatArray | None:
    """Solve ``qp`` with ``solver`` (a qpsolvers backend name); None if it fails.

    Equality rows (lower == upper) become ``A x = b``; each finite side of the other rows
    becomes a row of ``G x <= h``. ``polish`` refines the result on its active set
    (:func:`polish`); off, this is the plain generic path (the benchmark's baseline).
    """
    eq = qp.equality
    ineq = ~eq
    a_in, lo, up = qp.matrix[ineq], qp.lower[ineq], qp.upper[ineq]
    has_up, has_lo = np.isfinite(up), np.isfinite(lo)
    g = np.vstack([a_in[has_up], -a_in[has_lo]])
    h = np.concatenate([up[has_up], -lo[has_lo]])
    a_eq = qp.matrix[eq] if eq.any() else None
    b_eq = qp.lower[eq] if eq.any() else None
    x = solve_qp(qp.hessian, qp.linear, g, h, a_eq, b_eq, solver=solver)
    if x is None or not np.isfinite(x).all():
        return None
    x = np.asarray(x, dtype=float)
    return polish_solution(qp, x) if polish else x


def polish_solution(qp: DenseQp, x: FloatArray, *, active_tolerance: float = 1e-6) -> FloatArray:
    """Refine an approximate solution on its active set (equality-constrained KKT solve).

    A generic solver stops at tolerances of about 1e-6 on the constraints, which on an
    ill-conditioned problem moves x by much more. With the rows active at ``x`` (within
    ``active_tolerance``) held as equalities, the KKT system
    [[H, A_a^T], [A_a, 0]] [x; lambda] = [-q; b_a] gives the exact minimiser for that active
    set; it is accepted if it stays feasible and its multipliers have the right signs, else the
    unpolished ``x`` is returned.
    """
    a = qp.matrix
    ax = a @ x
    at_upper = np.isfinite(qp.upper) & (ax >= qp.upper - active_tolerance)
    at_lower = np.isfinite(qp.lower) & (ax <= qp.lower + active_tolerance) & ~at_upper
    active = at_upper | at_lower
    bound = np.where(at_upper, qp.upper, qp.lower)[active]
    a_act = a[active]
    n, m = x.size, int(active.sum())
    kkt = np.zeros((n + m, n + m))
    kkt[:n, :n] = qp.hessian
    kkt[:n, n:] = a_act.T
    kkt[n:, :n] = a_act
    rhs = np.concatenate([-qp.linear, bound])
    try:
        sol = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
    except np.linalg.LinAlgError:
        return x
    refined, lam = sol[:n], sol[n:]
    ar = a @ refined
    feasible = np.all(ar <= qp.upper + 1e-9) and np.all(ar >= qp.lower - 1e-9)
    # Stationarity H x + q + A_a^T lam = 0: an upper bound pushes with lam >= 0, a lower
    # bound with lam <= 0 (equality rows are free).
    eq = qp.equality[active]
    upper = at_upper[active]
    signs_ok = np.all(lam[upper & ~eq] >= -1e-9) and np.all(lam[~upper & ~eq] <= 1e-9)
    return refined if feasible and signs_ok else x
