"""Swing-foot trajectories (thesis sec. 3.2/3.3: the feet complete the gait).

From lift-off to touch-down the horizontal position and the yaw follow the quintic
s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 (zero velocity and acceleration at both ends) and the
height follows h(tau) = 64 tau^3 (1 - tau)^3 * apex (zero velocity at both ends, ``apex`` at
tau = 1/2), with tau = (t - t_lift) / (t_touch - t_lift).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError, require_positive
from coexistence.gait.footsteps import Footstep
from coexistence.world.frames import wrap_angle

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FootPose:
    """A foot pose: position (x, y, z) (m, world), shape (3,), and yaw (rad)."""

    position: FloatArray
    yaw: float


@dataclass(frozen=True)
class SwingTrajectory:
    """One swing: from ``lift_off`` at ``t_lift`` to ``touch_down`` at ``t_touch`` (s).

    Attributes:
        apex: swing height at mid-swing (m), > 0.
    """

    lift_off: Footstep
    touch_down: Footstep
    t_lift: float
    t_touch: float
    apex: float

    def __post_init__(self) -> None:
        # scalar checks (a generator builds one of these every control period)
        if not (math.isfinite(self.t_lift) and math.isfinite(self.t_touch)):
            raise ParameterError(
                f"swing times (s) must be finite, got {(self.t_lift, self.t_touch)!r}"
            )
        require_positive("swing apex (m)", self.apex)
        if self.t_touch <= self.t_lift:
            raise ParameterError(
                f"touch-down time {self.t_touch} s must be after lift-off {self.t_lift} s"
            )
        if self.lift_off.side != self.touch_down.side:
            raise ParameterError("a swing must lift off and touch down with the same foot")

    def _tau(self, t: ArrayLike) -> FloatArray:
        duration = self.t_touch - self.t_lift
        return np.clip((np.asarray(t, dtype=float) - self.t_lift) / duration, 0.0, 1.0)

    def evaluate(self, t: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Position (..., 3) (m) and yaw (...) (rad) at times ``t``."""
        tau = self._tau(t)
        s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
        start, end = self.lift_off.position, self.touch_down.position
        xy = start + s[..., None] * (end - start)
        z = self.apex * 64.0 * tau**3 * (1.0 - tau) ** 3
        dyaw = float(wrap_angle(self.touch_down.yaw - self.lift_off.yaw))
        return np.concatenate([xy, z[..., None]], axis=-1), self.lift_off.yaw + s * dyaw

    def velocity(self, t: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Linear velocity (..., 3) (m/s) and yaw rate (...) (rad/s) at times ``t``."""
        tau = self._tau(t)
        duration = self.t_touch - self.t_lift
        ds = 30.0 * tau**2 * (1.0 - tau) ** 2 / duration
        start, end = self.lift_off.position, self.touch_down.position
        dxy = ds[..., None] * (end - start)
        dz = self.apex * 64.0 * 3.0 * tau**2 * (1.0 - tau) ** 2 * (1.0 - 2.0 * tau) / duration
        dyaw = float(wrap_angle(self.touch_down.yaw - self.lift_off.yaw))
        return np.concatenate([dxy, dz[..., None]], axis=-1), ds * dyaw
