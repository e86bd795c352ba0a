"""First stage of the two-stage IS-MPC: footstep orientations (eq. 3.11).

    min  sum_(j=1)^M ((theta_j - theta_(j-1)) / T_s - omega)^2  +  sum of extra terms
    s.t. |theta_j - theta_(j-1)| <= theta_max,

theta_0 being the yaw of the last footstep already on the ground (rad, planning frame). The
extra terms are the hook for footstep adaptation (eq. 5.13): a quadratic
``weight * (theta_j - target)^2`` per footstep, e.g. ``weight = k_obs w(theta_obs) / d^2`` and
``target = theta_avo``. Without extra terms the problem separates in the differences and its
solution is closed form: every difference is omega T_s clipped to +-theta_max.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import daqp
import numpy as np
from numpy.typing import NDArray

from coexistence.errors import PlanningError, require_finite, require_non_negative

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class OrientationCost:
    """An extra term ``weight * (theta_j - target)^2`` of the first stage (eq. 5.13).

    Attributes:
        footstep: index 0..M-1 of the decision footstep in the horizon.
        weight: (1/rad^2, in the units of eq. 3.11's terms), >= 0.
        target: theta_avo (rad, planning frame of the MPC cycle).
    """

    footstep: int
    weight: float
    target: float

    def __post_init__(self) -> None:
        require_non_negative("OrientationCost.weight", self.weight)
        require_finite("OrientationCost.target", self.target)


def plan_orientations(
    theta_fixed: float,
    n_footsteps: int,
    *,
    omega: float,
    step_duration: float,
    theta_max: float,
    extra_costs: Sequence[OrientationCost] = (),
) -> FloatArray:
    """Optimal yaws theta_1 ... theta_M (rad, planning frame), shape (M,), of eq. 3.11.

    Args:
        theta_fixed: theta_0, yaw of the last footstep on the ground (rad).
        n_footsteps: M.
        omega: reference angular velocity (rad/s).
        step_duration: T_s (s).
        theta_max: largest yaw change between consecutive footsteps (rad).
        extra_costs: eq. 5.13 terms; when given, the small QP is solved exactly.
    """
    step = min(max(omega * step_duration, -theta_max), theta_max)
    closed = theta_fixed + step * np.arange(1, n_footsteps + 1, dtype=float)
    if not extra_costs:
        return closed
    return _solve_with_extra_costs(
        theta_fixed, n_footsteps, omega, step_duration, theta_max, extra_costs
    )


def _solve_with_extra_costs(
    theta_fixed: float,
    m: int,
    omega: float,
    ts: float,
    theta_max: float,
    extra: Sequence[OrientationCost],
) -> FloatArray:
    # differences D theta - e0 theta_fixed; cost sum ((D theta - e0 theta_0)/T_s - omega)^2
    d = np.eye(m) - np.eye(m, k=-1)
    e0 = np.zeros(m)
    e0[0] = theta_fixed
    h = 2.0 * d.T @ d / ts**2
    q = -2.0 * d.T @ (e0 / ts**2 + omega / ts)
    for term in extra:
        if not 0 <= term.footstep < m:
            raise PlanningError(
                f"OrientationCost.footstep must be in 0..{m - 1}, got {term.footstep}"
            )
        h[term.footstep, term.footstep] += 2.0 * term.weight
        q[term.footstep] -= 2.0 * term.weight * term.target
    # |theta_j - theta_(j-1)| <= theta_max as two-sided rows of D, solved by DAQP directly
    # (through qpsolvers the call cost 170 us, of which DAQP's solve is a few)
    sense = np.zeros(m, dtype=np.int32)
    theta, _, exitflag, _ = daqp.solve(h, q, d, e0 + theta_max, e0 - theta_max, sense)
    if exitflag < 1:
        raise PlanningError(
            f"the orientation stage (eq. 3.11) has no solution (DAQP exit flag {exitflag})"
        )
    return np.asarray(theta, dtype=float)
