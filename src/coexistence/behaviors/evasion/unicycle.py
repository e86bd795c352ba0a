"""The controlled reference unicycle of the evasion maneuver, in closed form (eq. 5.1-5.11).

The unicycle starts at the origin of the robot frame at detection, with the robot's heading
(theta = 0), and obeys eq. 5.1-5.3 under the control law eq. 5.4-5.5::

    x' = v cos(theta),  y' = v sin(theta),  theta' = omega,
    v = v_bar,          omega = k sign(theta_eva - theta).

Backward motion (docs/evasion.md): v_bar < 0. theta is the *body heading*, which turns towards
theta_eva (the direction n_eva the robot ends up facing); the body translates along -heading.
The closed form holds for either sign of v_bar: an arc of radius |v_bar| / k until theta_eva
is reached at t_s = |theta_eva| / k, then a straight line,

    x(t) = v_bar sin(kt) / k,  y(t) = sign(theta_eva) v_bar (1 - cos kt) / k,
    theta(t) = sign(theta_eva) k t                                      for t <= t_s (5.6-5.8)
    x(t) = x(t_s) + v_bar (t - t_s) cos(theta_eva),
    y(t) = y(t_s) + v_bar (t - t_s) sin(theta_eva),  theta(t) = theta_eva   for t > t_s (5.9-5.11)

Times are measured from the start of the maneuver (s); before 0 the unicycle rests at the origin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError, require_finite, require_positive

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class EvasionUnicycle:
    """The closed-form evasion unicycle (eq. 5.6-5.11), robot frame at detection.

    Attributes:
        v_bar: driving velocity of eq. 5.4 (m/s), != 0; negative for the backward evasion.
        k: steering gain of eq. 5.5 (rad/s), > 0.
        theta_eva: desired final heading (rad, robot frame), in [-pi, pi].
    """

    v_bar: float
    k: float
    theta_eva: float

    def __post_init__(self) -> None:
        require_finite("v_bar (m/s)", self.v_bar)
        if self.v_bar == 0.0:
            raise ParameterError("v_bar must be non-zero (m/s); the evasion moves at v = v_bar")
        require_positive("k (rad/s)", self.k)
        require_finite("theta_eva (rad)", self.theta_eva)
        if abs(self.theta_eva) > math.pi:
            raise ParameterError(f"theta_eva must be in [-pi, pi] rad, got {self.theta_eva}")

    @property
    def t_s(self) -> float:
        """Alignment time t_s = |theta_eva| / k (s)."""
        return abs(self.theta_eva) / self.k

    @property
    def turn_sign(self) -> float:
        """sign(theta_eva): +1 counter-clockwise, -1 clockwise, 0 no turn."""
        return float(np.sign(self.theta_eva))

    @property
    def radius(self) -> float:
        """Radius of the arc |v_bar| / k (m)."""
        return abs(self.v_bar) / self.k

    def time_for_length(self, length: float) -> float:
        """Time (s) to travel a path length (m) at |v_bar|."""
        return length / abs(self.v_bar)

    def poses(self, t: ArrayLike) -> FloatArray:
        """Poses (x (m), y (m), theta (rad)) at times ``t`` (s): shape (3,) or (n, 3)."""
        tt = np.asarray(t, dtype=float)
        scalar = tt.ndim == 0
        tt = np.maximum(np.atleast_1d(tt), 0.0)
        k, v, s, ts = self.k, self.v_bar, self.turn_sign, self.t_s
        arc = np.minimum(tt, ts)
        straight = tt - arc
        kt = k * arc
        out = np.empty((tt.size, 3))
        out[:, 0] = v * np.sin(kt) / k + v * straight * math.cos(self.theta_eva)
        out[:, 1] = s * v * (1.0 - np.cos(kt)) / k + v * straight * math.sin(self.theta_eva)
        out[:, 2] = np.where(tt >= ts, self.theta_eva, s * kt)
        return out[0] if scalar else out

    def inputs(self, t: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Velocity inputs (v (m/s), omega (rad/s)) of eq. 5.4-5.5 at times ``t`` (s), each of
        the shape of ``t``; zero before 0."""
        tt = np.asarray(t, dtype=float)
        v = np.where(tt >= 0.0, self.v_bar, 0.0)
        omega = np.where((tt >= 0.0) & (tt < self.t_s), self.turn_sign * self.k, 0.0)
        return v, omega
