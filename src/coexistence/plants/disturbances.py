"""Pushes on the reduced model.

A horizontal force F (N) on the CoM of mass m adds F/m to eq. 3.1:
c'' = eta^2 (c - z) + F/m = eta^2 (c - (z - F / (m eta^2))). Over a control period with F
constant this is exactly the LIP with its ZMP shifted by -F / (m eta^2), so the exact
propagation of :func:`coexistence.gait.lipm.propagate` applies unchanged. An impulse J (N s) is a
CoM velocity jump J / m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, require_finite

FloatArray = NDArray[np.float64]


def ramp(elapsed: float, rise_time: float) -> float:
    """The fraction (0..1) of a force reached ``elapsed`` s after its start with a linear rise
    over ``rise_time`` s (1 at once for ``rise_time = 0``)."""
    return 1.0 if rise_time <= 0.0 else min(1.0, max(0.0, elapsed / rise_time))


@dataclass(frozen=True)
class Push:
    """``[[pushes]]``: a horizontal push on the CoM, world frame.

    Either ``impulse`` (N s, applied at ``time`` as a velocity jump) or ``force`` (N, held for
    ``duration`` s from ``time``, reached linearly over the first ``rise_time`` s: someone
    leaning on the robot rather than a shove).
    """

    time: float
    force: tuple[float, ...] = ()
    duration: float = 0.0
    impulse: tuple[float, ...] = ()
    rise_time: float = 0.0

    def __post_init__(self) -> None:
        if self.time < 0.0:
            raise ParameterError(f"push time must be >= 0 s, got {self.time}")
        if bool(self.force) == bool(self.impulse):
            raise ParameterError(
                "a push needs exactly one of force = [fx, fy] (with duration) or impulse = [jx, jy]"
            )
        vector = self.force or self.impulse
        if len(vector) != 2:
            raise ParameterError(f"push vector must have 2 components (x, y), got {vector}")
        require_finite("push vector", vector)
        if self.impulse and (self.duration != 0.0 or self.rise_time != 0.0):
            raise ParameterError(
                "an impulse push is instantaneous: expected no duration or rise_time, got "
                f"duration = {self.duration}, rise_time = {self.rise_time}"
            )
        if self.force and self.duration <= 0.0:
            raise ParameterError(f"a force push needs duration > 0 s, got {self.duration}")
        if not 0.0 <= self.rise_time <= self.duration:
            raise ParameterError(
                f"push rise_time must be in [0, duration] = [0, {self.duration}] s, got "
                f"{self.rise_time}"
            )

    def force_at(self, t: float) -> FloatArray:
        """Force (N), shape (2,), at time ``t`` (s): nonzero on [time, time + duration), ramped
        over ``rise_time``."""
        if self.force and self.time <= t < self.time + self.duration:
            return ramp(t - self.time, self.rise_time) * np.array(self.force, dtype=float)
        return np.zeros(2)

    def velocity_jump(self, t0: float, t1: float, mass: float) -> FloatArray:
        """CoM velocity jump (m/s) if the impulse falls in [t0, t1)."""
        if self.impulse and t0 <= self.time < t1:
            return np.array(self.impulse, dtype=float) / mass
        return np.zeros(2)
