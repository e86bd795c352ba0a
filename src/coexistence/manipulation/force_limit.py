"""Contact-force limit with force scaling (thesis sec. 6.3): an admittance law on the hand
target along the surface normal.

The hand is position controlled; pressing on a surface is commanding its target a little
beyond the surface, the force then builds up through the stiffness of the servos (and of the
contact). The limiter moves that target along the surface normal n by an offset o (m, along
+n, so o < 0 is into the surface), each period ``dt``, from the measured normal force F >= 0
(N, the surface pushing the hand back):

    F_ref = min(F_des, s F_max)                           (force scaling, s in [0, 1])
    o_dot = k_a (F - F_ref) + k_r max(0, F - s F_max)     (admittance, m/s)
    o    <- clip(o + dt clip(o_dot, -v_press, v_retract), -d_max, h_max)

k_a the admittance gain (m/(N s)), k_r the extra retraction gain above the scaled limit. In
free space (F = 0) the target advances towards the surface at k_a F_ref (bounded by v_press);
in contact it settles where F = F_ref; whenever F exceeds the scaled limit s F_max it retracts
at once, faster by k_r and up to the (higher) retraction speed v_retract. s = 0 asks for no
force at all: the hand backs off until it no longer presses. ``d_max`` bounds how far beyond
the surface the target may go.

Gains. On a contact of stiffness k (N/m) the law is a first-order follower of time constant
1 / (k_a k), without oscillation while k_a k dt < 1 (the force is measured one period before
the offset acts). NAO's hand on a table (tests/manipulation) is two springs: about 3000 N/m
within a period (servos and contact), relaxing to about 400 N/m in a few tenths of a second
(the body gives way); with k_a + k_r >= 0.03 m/(N s) the force alternated at the control
period after a step of the limit (0.9 N). The defaults (0.015 + 0.005) keep it steady: a
step of the limit from 4 to 2 N is followed to 0.3 N after 0.2 s and 0.15 N after 0.4 s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from coexistence.errors import ParameterError, require_non_negative, require_positive
from coexistence.manipulation.hand_motion import check_scale


@dataclass(frozen=True)
class ForceLimitParameters:
    """Parameters of the admittance law (module docstring).

    Attributes:
        max_force: F_max, the force limit at scale 1 (N).
        desired_force: F_des, the pressing force asked for (N), <= max_force.
        admittance_gain: k_a (m/(N s)).
        retract_gain: k_r, added above the scaled limit (m/(N s)).
        max_speed: v_press, bound on the offset's rate towards the surface (m/s): the
            pressing speed in free space.
        max_retract_speed: v_retract, bound on its rate away from the surface (m/s).
        max_depth: d_max, how far the target may go beyond its nominal point, into the
            surface (m).
        max_lift: h_max, how far the target may back off from it (m).
    """

    max_force: float = 5.0
    desired_force: float = 2.0
    admittance_gain: float = 0.015
    retract_gain: float = 0.005
    max_speed: float = 0.05
    max_retract_speed: float = 0.1
    max_depth: float = 0.04
    max_lift: float = 0.05

    def __post_init__(self) -> None:
        require_positive("max_force (N)", self.max_force)
        require_non_negative("desired_force (N)", self.desired_force)
        if self.desired_force > self.max_force:
            raise ParameterError(
                f"desired_force {self.desired_force} N must not exceed max_force {self.max_force} N"
            )
        require_positive("admittance_gain (m/(N s))", self.admittance_gain)
        require_non_negative("retract_gain (m/(N s))", self.retract_gain)
        require_positive("max_speed (m/s)", self.max_speed)
        require_positive("max_retract_speed (m/s)", self.max_retract_speed)
        require_positive("max_depth (m)", self.max_depth)
        require_non_negative("max_lift (m)", self.max_lift)


class ForceLimiter:
    """The offset o (m, along the surface normal) of the module docstring. Mutable.

    Args:
        params: the law's parameters.
        offset: the initial offset (m).
    """

    def __init__(self, params: ForceLimitParameters | None = None, *, offset: float = 0.0) -> None:
        self.params = params or ForceLimitParameters()
        if not (math.isfinite(offset) and -self.params.max_depth <= offset <= self.params.max_lift):
            raise ParameterError(
                f"offset must be in [-{self.params.max_depth}, {self.params.max_lift}] m, got "
                f"{offset!r}"
            )
        self.offset = float(offset)
        """The current offset o (m, along +n)."""
        self.rate = 0.0
        """The last offset rate (m/s)."""

    def force_reference(self, scale: float) -> float:
        """F_ref (N) at scale ``scale``: min(F_des, scale F_max)."""
        p = self.params
        return min(p.desired_force, check_scale(scale) * p.max_force)

    def step(self, measured_normal_force: float, scale: float, dt: float) -> float:
        """Fold in the normal force F (N, >= 0) measured now; returns the offset (m) for the
        end of the period ``dt`` (s)."""
        require_positive("dt (s)", dt)
        force = float(measured_normal_force)
        if not (math.isfinite(force) and force >= 0.0):
            raise ParameterError(f"measured normal force must be finite and >= 0 N, got {force!r}")
        p = self.params
        limit = check_scale(scale) * p.max_force
        rate = p.admittance_gain * (force - min(p.desired_force, limit))
        rate += p.retract_gain * max(0.0, force - limit)
        self.rate = min(p.max_retract_speed, max(-p.max_speed, rate))
        self.offset = min(p.max_lift, max(-p.max_depth, self.offset + dt * self.rate))
        return self.offset
