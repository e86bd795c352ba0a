"""Goal reaching (thesis ch. 7.4): reference velocities that drive the robot to a goal.

A unicycle-like law on the robot's heading theta (rad) and position p (m, world), goal g:

    e     = wrap(atan2(g - p) - theta)             heading error (rad)
    omega = clip(k_omega * e, -omega_max, omega_max)
    v_x   = v_max * max(0, cos e) * min(1, |g - p| / slow_distance)
    v_y   = 0

so the robot turns on the spot towards a goal behind it, walks forward at v_max and slows down
linearly within ``slow_distance``; the goal is reached within ``tolerance``. The references go
to the IS-MPC (eq. 3.12) after velocity scaling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from coexistence.errors import require_positive
from coexistence.gait.locomotion import VelocityReference


@dataclass(frozen=True)
class GoalReachingParameters:
    """Gains and limits of the goal-reaching law (SI units)."""

    v_max: float = 0.1
    k_omega: float = 0.6
    omega_max: float = 0.3
    slow_distance: float = 0.3
    tolerance: float = 0.08

    def __post_init__(self) -> None:
        for name in ("v_max", "k_omega", "omega_max", "slow_distance", "tolerance"):
            require_positive(name, getattr(self, name))


def goal_reached(position: ArrayLike, goal: ArrayLike, params: GoalReachingParameters) -> bool:
    """Whether ``position`` (m) is within the tolerance of ``goal`` (m)."""
    d = np.asarray(goal, dtype=float) - np.asarray(position, dtype=float)
    return float(np.hypot(d[0], d[1])) < params.tolerance


def goal_reference(
    position: ArrayLike, heading: float, goal: ArrayLike, params: GoalReachingParameters
) -> VelocityReference:
    """The reference velocities towards ``goal`` (see the module docstring)."""
    d = np.asarray(goal, dtype=float) - np.asarray(position, dtype=float)
    distance = float(np.hypot(d[0], d[1]))
    if distance < params.tolerance:
        return VelocityReference()
    error = math.remainder(math.atan2(d[1], d[0]) - heading, 2.0 * math.pi)
    omega = max(-params.omega_max, min(params.omega_max, params.k_omega * error))
    vx = params.v_max * max(0.0, math.cos(error)) * min(1.0, distance / params.slow_distance)
    return VelocityReference(vx=vx, vy=0.0, omega=omega)
