"""Cartesian hand motion through waypoints with velocity scaling (thesis secs. 4.5.2, 6.3).

The hand target p (3,) (m) moves in straight lines towards the current waypoint w_i. Each
period ``dt`` (s), with the supervisor's scale factor s in [0, 1] (the ``ScaleRequest`` of
sec. 6.3, :func:`coexistence.safety.supervisor.scale_factor`: 1 outside d_scale, 0 at d_stop):

1. desired velocity v_d = min(s v_max, v_brake(d)) (w_i - p) / d, d = |w_i - p|, where
   v_brake(d) (:func:`braking_speed`) is the largest speed from which the target still stops
   exactly at w_i decelerating by a dt per period (discrete braking profile: the target stops
   at every waypoint, so a corner or a reversal is never cut);
2. acceleration limit: v = v_prev + clip(v_d - v_prev, a dt) (norm clipped), so the target's
   velocity is continuous;
3. speed bound: |v| <= s v_max is enforced after the acceleration limit: the scale is a safety
   bound and wins (a drop of s cuts the speed at once; the scale law is continuous in d_uo,
   so the speed stays continuous as long as d_uo is);
4. p += v dt, clamped at w_i; at w_i the next waypoint becomes current (cyclic: after the last
   comes the first; otherwise the target holds at the last waypoint, :attr:`finished`) after
   one period at rest there (the last speed of the braking staircase is <= a dt, so the stop
   keeps the velocity continuous and no corner is rounded).

s = 0 holds the hand still. The reported velocity is the target's actual displacement / dt.
A target within ``arrival_tolerance`` of its waypoint has arrived: the stop then changes the
velocity by at most a dt + arrival_tolerance / dt.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import LifecycleError, ParameterError, require_positive
from coexistence.manipulation.command import HandCommand, vector3

FloatArray = NDArray[np.float64]


def check_scale(scale: float) -> float:
    """``scale`` (dimensionless) if it is a number in [0, 1]; :class:`ParameterError`
    otherwise."""
    if not (isinstance(scale, int | float) and 0.0 <= scale <= 1.0):
        raise ParameterError(f"scale must be a number in [0, 1], got {scale!r}")
    return float(scale)


@dataclass(frozen=True)
class HandMotionParameters:
    """Limits of the hand target's motion.

    Attributes:
        max_speed: v_max, the target speed at scale 1 (m/s).
        max_acceleration: a, the bound on the change of the target velocity (m/s^2).
        arrival_tolerance: a waypoint closer than this (m) counts as reached.
    """

    max_speed: float = 0.1
    max_acceleration: float = 0.5
    arrival_tolerance: float = 1e-6

    def __post_init__(self) -> None:
        require_positive("max_speed (m/s)", self.max_speed)
        require_positive("max_acceleration (m/s^2)", self.max_acceleration)
        require_positive("arrival_tolerance (m)", self.arrival_tolerance)


def braking_speed(distance: float, max_acceleration: float, dt: float) -> float:
    """v_brake(d) (m/s) of the module docstring: the largest speed v from which the speeds v,
    v - a dt, ..., v - m a dt in (0, a dt], then 0, cover exactly ``distance`` d (m):
    d = dt ((m + 1) v - a dt m (m + 1) / 2), m the smallest integer >= 0 with
    d <= a dt^2 (m + 1)(m + 2) / 2. Every period the remaining distance is then that of the
    staircase one step shorter, so the target lands exactly on the waypoint with a last
    speed <= a dt."""
    step = max_acceleration * dt
    x = distance / (step * dt)
    m = max(0, math.ceil((-3.0 + math.sqrt(1.0 + 8.0 * x)) / 2.0 - 1e-12))
    return (distance / dt + step * m * (m + 1) / 2.0) / (m + 1)


class HandMotion:
    """The hand target moving through ``waypoints`` (module docstring). Mutable.

    Args:
        waypoints: (n, 3) positions (m), n >= 1, in the frame of the hand targets (world or
            the frame of the plan).
        params: speed and acceleration limits.
        cyclic: after the last waypoint go back to the first (a wiping motion); otherwise hold
            at the last.
        start: initial target (3,) (m), at rest; default: the first waypoint (then the motion
            heads to the second).
    """

    def __init__(
        self,
        waypoints: ArrayLike,
        params: HandMotionParameters | None = None,
        cyclic: bool = True,
        *,
        start: ArrayLike | None = None,
    ) -> None:
        points = np.array(waypoints, dtype=float)
        if points.ndim != 2 or points.shape[0] < 1 or points.shape[1] != 3:
            raise ParameterError(f"waypoints must have shape (n, 3), n >= 1, got {points.shape}")
        if not np.isfinite(points).all():
            raise ParameterError("waypoints must be finite")
        points.setflags(write=False)
        self.waypoints = points
        self.params = params or HandMotionParameters()
        self.cyclic = cyclic
        if start is None:
            self._position = points[0].copy()
            self._index = 1 % len(points) if cyclic else min(1, len(points) - 1)
        else:
            self._position = np.array(vector3("HandMotion", "start", start))
            self._index = 0
        self._velocity = np.zeros(3)
        self._time: float | None = None
        self._finished = not cyclic and self._index == len(points) - 1 and self._at_waypoint()

    @property
    def position(self) -> FloatArray:
        """The current target (3,) (m)."""
        return self._position.copy()

    @property
    def velocity(self) -> FloatArray:
        """The current target velocity (3,) (m/s)."""
        return self._velocity.copy()

    @property
    def waypoint(self) -> int:
        """Index of the current waypoint."""
        return self._index

    @property
    def finished(self) -> bool:
        """A non-cyclic motion has reached its last waypoint (always False when cyclic)."""
        return self._finished

    def _at_waypoint(self) -> bool:
        gap = self.waypoints[self._index] - self._position
        return float(np.linalg.norm(gap)) <= self.params.arrival_tolerance

    def step(self, t: float, dt: float, scale: float = 1.0) -> HandCommand:
        """Advance the target over ``[t, t + dt]`` (s) with the scale factor ``scale`` in
        [0, 1]; returns it for ``t + dt``. ``t`` must not decrease from call to call."""
        require_positive("dt (s)", dt)
        s = check_scale(scale)
        if self._time is not None and t < self._time:
            raise LifecycleError(f"HandMotion.step(t={t} s) after t={self._time} s")
        self._time = t
        p = self.params
        n = len(self.waypoints)
        if not self._finished and self._at_waypoint():
            if self._index < n - 1 or self.cyclic:
                self._index = (self._index + 1) % n
            else:
                self._finished = True
            if np.any(self._velocity):  # landed this period: hold one period, from rest
                self._velocity = np.zeros(3)
                return HandCommand(self._position.copy(), self._velocity.copy(), self._index)
        goal = self.waypoints[self._index]
        gap = goal - self._position
        distance = float(np.linalg.norm(gap))
        limit = s * p.max_speed
        if distance > 0.0:
            speed = min(limit, braking_speed(distance, p.max_acceleration, dt))
            desired = gap * (speed / distance)
        else:
            desired = np.zeros(3)
        change = desired - self._velocity
        norm = float(np.linalg.norm(change))
        bound = p.max_acceleration * dt
        if norm > bound:
            change *= bound / norm
        v = self._velocity + change
        speed = float(np.linalg.norm(v))
        if speed > limit:
            v = v * (limit / speed) if speed > 0.0 else v
        move = v * dt
        if distance > 0.0 and float(move @ gap) >= distance * distance:
            # would reach or pass the waypoint: stop on it, unless the landing speed would
            # exceed a dt (the stop next period would then break the acceleration bound):
            # then go a dt^2 along the gap, and land next period
            move = gap.copy() if distance <= bound * dt else gap * (bound * dt / distance)
        self._position = self._position + move
        self._velocity = move / dt
        return HandCommand(self._position.copy(), self._velocity.copy(), self._index)
