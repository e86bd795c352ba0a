"""Rate limit of the reference velocity a user commands (issue 14).

The IS-MPC tracks the reference velocity (v_x, v_y, omega) of eq. 3.12 from the cycle it
changes. A user's step (0.15 m/s to 0 at once) asks the plan for the fastest deceleration its
ZMP box allows; the LIP (eq. 3.1, x_c'' = eta^2 (x_c - x_z)) realises it only while the ZMP can
sit d_x^z / 2 ahead of the CoM. The full body realises the planned ZMP with an error (JVRC-1:
19 mm rms, 37 mm p95 sagittally), so near that bound its CoP reaches the sole border, the
stance foot tips and the next cycles are infeasible (docs/fullbody.md, "Velocity steps on JVRC-1").

:class:`ReferenceRateLimiter` passes the commanded reference through a bounded acceleration:
each call moves (v_x, v_y) at most ``linear * dt`` (the 2-D change, its direction kept) and
omega at most ``angular * dt`` towards the command. :meth:`ReferenceRateLimits.for_mpc` is the
default from the robot's IS-MPC set:

    a_max = eta^2 (d_x^z / 2 - e_zmp),    alpha_max = a_max / (ell / 2)

the CoM acceleration of the LIP with the ZMP at the sagittal edge of its box less the full
body's ZMP tracking error ``e_zmp`` (the LIP's own bound when 0), and the yaw acceleration at
which the feet, ell / 2 from the CoM, accelerate by a_max.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from coexistence.errors import ParameterError, require_non_negative, require_positive
from coexistence.gait.ismpc.parameters import MpcParameters
from coexistence.gait.locomotion import VelocityReference


@dataclass(frozen=True)
class ReferenceRateLimits:
    """Largest rates of change of the reference velocity.

    Attributes:
        linear: largest |d(v_x, v_y)/dt| (m/s^2), robot frame.
        angular: largest |d omega/dt| (rad/s^2).
    """

    linear: float
    angular: float

    def __post_init__(self) -> None:
        require_positive("ReferenceRateLimits.linear (m/s^2)", self.linear)
        require_positive("ReferenceRateLimits.angular (rad/s^2)", self.angular)

    @classmethod
    def for_mpc(cls, mpc: MpcParameters, *, zmp_error: float = 0.0) -> ReferenceRateLimits:
        """a_max = eta^2 (d_x^z / 2 - ``zmp_error``), alpha_max = a_max / (ell / 2) (module
        docstring); ``zmp_error`` (m) in [0, d_x^z / 2)."""
        require_non_negative("zmp_error (m)", zmp_error)
        half = mpc.zmp_box_x / 2.0
        if zmp_error >= half:
            raise ParameterError(
                f"zmp_error must be below half the ZMP box ({half} m), got {zmp_error} m"
            )
        linear = mpc.lip.eta**2 * (half - zmp_error)
        return cls(linear=linear, angular=linear / (mpc.lateral_distance / 2.0))


class ReferenceRateLimiter:
    """The commanded reference through :class:`ReferenceRateLimits` (module docstring).
    Mutable: it holds the reference it passed last."""

    def __init__(
        self, limits: ReferenceRateLimits, initial: VelocityReference | None = None
    ) -> None:
        self.limits = limits
        self._last = initial if initial is not None else VelocityReference()

    @property
    def last(self) -> VelocityReference:
        """The reference passed last (the ``initial`` one before the first call)."""
        return self._last

    def reset(self, reference: VelocityReference | None = None) -> None:
        """Start again from ``reference`` (rest by default), e.g. when a new walk starts."""
        self._last = reference if reference is not None else VelocityReference()

    def limit(self, command: VelocityReference, dt: float) -> VelocityReference:
        """The reference ``dt`` (s) after the last one, moved towards ``command`` by at most
        ``linear * dt`` in (v_x, v_y) and ``angular * dt`` in omega."""
        if not (math.isfinite(dt) and dt >= 0.0):
            raise ParameterError(f"dt must be a finite number >= 0 s, got {dt!r}")
        last = self._last
        dvx, dvy = command.vx - last.vx, command.vy - last.vy
        change = math.hypot(dvx, dvy)
        step = self.limits.linear * dt
        scale = 1.0 if change <= step else step / change
        dw = command.omega - last.omega
        turn = self.limits.angular * dt
        self._last = VelocityReference(
            vx=last.vx + scale * dvx,
            vy=last.vy + scale * dvy,
            omega=last.omega + max(-turn, min(turn, dw)),
        )
        return self._last
