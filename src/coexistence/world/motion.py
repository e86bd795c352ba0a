"""Motion models of moving people and obstacles, and tracked observations.

Open-loop models are pure functions of time: ``position(t)`` and ``velocity(t)`` take a scalar
time (s) or an array of shape (n,) and return shape (2,) or (n, 2) (m, m/s, world frame).
Before its ``start_time`` a model stands still at its first position.

The pursuer is closed loop: :class:`PursuerMotion` holds its static parameters and
:meth:`PursuerMotion.initial_state` builds the small mutable :class:`PursuerState` that the
simulation advances with ``state.step(dt, target)``. A unicycle pursuer steers with
omega = k sign(theta_aim - theta) (thesis eq. 5.12) at constant speed.

:class:`Track` holds observed positions (timestamps (n,), positions (n, 2)) at the perception
rate; :func:`observe` samples one from a model, with optional Gaussian noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import (
    ParameterError,
    SensorInputError,
    require_finite,
    require_non_negative,
    require_positive,
)
from coexistence.world.frames import wrap_angle

FloatArray = NDArray[np.float64]


class Motion(Protocol):
    """An open-loop motion model (see the module docstring)."""

    @property
    def start_time(self) -> float: ...

    def position(self, t: ArrayLike) -> FloatArray: ...

    def velocity(self, t: ArrayLike) -> FloatArray: ...


def _vector2(name: str, value: ArrayLike) -> FloatArray:
    v = np.array(value, dtype=float)
    if v.shape != (2,):
        raise ParameterError(f"{name} must have shape (2,), got {v.shape}")
    require_finite(name, v)
    v.setflags(write=False)
    return v


def _times(t: ArrayLike) -> tuple[FloatArray, bool]:
    tt = np.asarray(t, dtype=float)
    if tt.ndim > 1:
        raise ParameterError(f"times must be a scalar or shape (n,), got {tt.shape}")
    require_finite("time (s)", tt)
    return np.atleast_1d(tt), tt.ndim == 0


def _out(values: FloatArray, scalar: bool) -> FloatArray:
    return values[0] if scalar else values


@dataclass(frozen=True)
class StraightLineMotion:
    """Straight line at constant velocity from ``start``, starting at ``start_time``.

    Attributes:
        start: position at ``start_time`` (m), shape (2,).
        velocity_vector: constant velocity (m/s), shape (2,).
        start_time: time the motion begins (s); before it the obstacle stands at ``start``.
    """

    start: FloatArray
    velocity_vector: FloatArray
    start_time: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _vector2("start (m)", self.start))
        object.__setattr__(
            self, "velocity_vector", _vector2("velocity (m/s)", self.velocity_vector)
        )
        require_finite("start_time (s)", self.start_time)

    @classmethod
    def towards(
        cls, start: ArrayLike, target: ArrayLike, speed: float, *, start_time: float = 0.0
    ) -> StraightLineMotion:
        """Motion from ``start`` aimed at ``target`` (m) at ``speed`` (m/s) (and beyond it)."""
        require_non_negative("speed (m/s)", speed)
        s, g = _vector2("start (m)", start), _vector2("target (m)", target)
        d = g - s
        norm = float(np.linalg.norm(d))
        if norm == 0.0:
            raise ParameterError("target must differ from start to define a direction")
        return cls(s, d / norm * speed, start_time)

    def position(self, t: ArrayLike) -> FloatArray:
        if isinstance(t, float) and math.isfinite(t):  # the loop's one time: no array checks
            return self.start + max(t - self.start_time, 0.0) * self.velocity_vector
        tt, scalar = _times(t)
        elapsed = np.maximum(tt - self.start_time, 0.0)
        return _out(self.start + elapsed[:, None] * self.velocity_vector, scalar)

    def velocity(self, t: ArrayLike) -> FloatArray:
        if isinstance(t, float) and math.isfinite(t):
            return self.velocity_vector.copy() if t >= self.start_time else np.zeros(2)
        tt, scalar = _times(t)
        moving = (tt >= self.start_time)[:, None]
        return _out(np.where(moving, self.velocity_vector, 0.0), scalar)


@dataclass(frozen=True)
class WaypointMotion:
    """Piecewise-straight motion through waypoints at constant speed, then standing still.

    Attributes:
        waypoints: positions (m), shape (m, 2), m >= 1; consecutive duplicates are allowed.
        speed: walking speed (m/s), > 0.
        start_time: time it leaves the first waypoint (s).
    """

    waypoints: FloatArray
    speed: float
    start_time: float = 0.0
    _arc: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        w = np.array(self.waypoints, dtype=float)
        if w.ndim != 2 or w.shape[1] != 2 or w.shape[0] < 1:
            raise ParameterError(f"waypoints must have shape (m, 2), m >= 1, got {w.shape}")
        require_finite("waypoints (m)", w)
        require_positive("speed (m/s)", self.speed)
        require_finite("start_time (s)", self.start_time)
        w.setflags(write=False)
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(w, axis=0), axis=1))])
        arc.setflags(write=False)
        object.__setattr__(self, "waypoints", w)
        object.__setattr__(self, "_arc", arc)

    @property
    def end_time(self) -> float:
        """Time it reaches the last waypoint (s)."""
        return self.start_time + float(self._arc[-1]) / self.speed

    def position(self, t: ArrayLike) -> FloatArray:
        tt, scalar = _times(t)
        s = np.clip((tt - self.start_time) * self.speed, 0.0, self._arc[-1])
        xy = np.stack([np.interp(s, self._arc, self.waypoints[:, k]) for k in range(2)], axis=-1)
        return _out(xy, scalar)

    def velocity(self, t: ArrayLike) -> FloatArray:
        tt, scalar = _times(t)
        out = np.zeros((tt.size, 2))
        if self.waypoints.shape[0] >= 2:
            s = (tt - self.start_time) * self.speed
            seg = np.clip(np.searchsorted(self._arc, s, side="right") - 1, 0, self._arc.size - 2)
            d = np.diff(self.waypoints, axis=0)
            length = np.linalg.norm(d, axis=1)
            unit = np.where(length[:, None] > 0.0, d / np.maximum(length, 1e-300)[:, None], 0.0)
            moving = (s >= 0.0) & (s < self._arc[-1])
            out = np.where(moving[:, None], unit[seg] * self.speed, 0.0)
        return _out(out, scalar)


def steer_towards(heading: float, desired: float, gain: float) -> float:
    """Turning rate omega = k sign(theta_des - theta) (rad/s) (eq. 5.5, 5.12), the angle error
    wrapped to (-pi, pi]; 0 when aligned."""
    error = wrap_angle(desired - heading)
    return 0.0 if error == 0.0 else math.copysign(gain, error)


def unicycle_step(pose: ArrayLike, v: float, omega: float, dt: float) -> FloatArray:
    """Exact unicycle motion (eq. 5.1-5.3) over ``dt`` (s) with constant (v, omega).

    Returns the new pose (x, y, theta), shape (3,); theta is wrapped to (-pi, pi].
    """
    x, y, theta = (float(c) for c in np.asarray(pose, dtype=float))
    dtheta = omega * dt
    if abs(dtheta) < 1e-9:
        # second-order expansion of the arc; exact for omega = 0
        mid = theta + 0.5 * dtheta
        x += v * dt * math.cos(mid)
        y += v * dt * math.sin(mid)
    else:
        x += v / omega * (math.sin(theta + dtheta) - math.sin(theta))
        y += -v / omega * (math.cos(theta + dtheta) - math.cos(theta))
    return np.array([x, y, wrap_angle(theta + dtheta)])


@dataclass(frozen=True)
class PursuerMotion:
    """Static parameters of a pursuer that steers at its target every step.

    Attributes:
        start: initial position (m), shape (2,).
        speed: driving speed (m/s), > 0.
        heading: initial heading (rad, world).
        turn_rate: k of eq. 5.12 (rad/s), > 0, for a unicycle pursuer; ``None`` for a point
            pursuer, which moves straight at the target every step.
        start_time: the pursuer stands still before this time (s).
    """

    start: FloatArray
    speed: float
    heading: float = 0.0
    turn_rate: float | None = None
    start_time: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _vector2("start (m)", self.start))
        require_positive("speed (m/s)", self.speed)
        require_finite("heading (rad)", self.heading)
        if self.turn_rate is not None:
            require_positive("turn_rate (rad/s)", self.turn_rate)
        require_finite("start_time (s)", self.start_time)

    def initial_state(self) -> PursuerState:
        """The mutable state at ``start_time``."""
        return PursuerState(
            motion=self,
            position=self.start.copy(),
            heading=wrap_angle(self.heading),
            time=self.start_time,
        )


@dataclass
class PursuerState:
    """Mutable state of a :class:`PursuerMotion`: position (m, (2,)), heading (rad), time (s)."""

    motion: PursuerMotion
    position: FloatArray
    heading: float
    time: float

    @property
    def velocity(self) -> FloatArray:
        """Current velocity (m/s), shape (2,) (of a unicycle: along its heading)."""
        return self.motion.speed * np.array([math.cos(self.heading), math.sin(self.heading)])

    def step(self, dt: float, target: ArrayLike) -> None:
        """Advance by ``dt`` (s) steering at ``target`` (m, (2,)); time advances by ``dt``.

        A unicycle turns at omega = k sign(theta_aim - theta) (eq. 5.12) and moves exactly along
        the arc; a point moves straight at the target and stops on it. With the target on the
        pursuer, the line of sight is undefined: the unicycle keeps its heading, the point
        stays put.
        """
        require_positive("dt (s)", dt)
        goal = np.asarray(target, dtype=float)
        if goal.shape != (2,) or not np.isfinite(goal).all():
            raise SensorInputError(f"target must be a finite (2,) position, got {target!r}")
        if self.time + dt <= self.motion.start_time:
            self.time += dt
            return
        active = min(dt, self.time + dt - self.motion.start_time)
        los = goal - self.position
        distance = float(np.hypot(los[0], los[1]))
        m = self.motion
        if m.turn_rate is None:
            if distance > 0.0:
                travel = min(m.speed * active, distance)
                self.position = self.position + los / distance * travel
                self.heading = math.atan2(los[1], los[0])
        else:
            aim = math.atan2(los[1], los[0]) if distance > 0.0 else self.heading
            omega = steer_towards(self.heading, aim, m.turn_rate)
            pose = unicycle_step((*self.position, self.heading), m.speed, omega, active)
            self.position, self.heading = pose[:2].copy(), float(pose[2])
        self.time += dt


@dataclass(frozen=True)
class Track:
    """Observed positions of one moving obstacle at the perception rate.

    Attributes:
        timestamps: observation times (s), shape (n,), n >= 1, strictly increasing.
        positions: observed positions (m, world), shape (n, 2).
    """

    timestamps: FloatArray
    positions: FloatArray

    def __post_init__(self) -> None:
        t = np.array(self.timestamps, dtype=float)
        p = np.array(self.positions, dtype=float)
        if t.ndim != 1 or t.size < 1:
            raise SensorInputError(f"track timestamps must have shape (n,), n >= 1: {t.shape}")
        if p.shape != (t.size, 2):
            raise SensorInputError(f"track positions must have shape ({t.size}, 2): {p.shape}")
        if not (np.isfinite(t).all() and np.isfinite(p).all()):
            raise SensorInputError("track timestamps and positions must be finite (NaN or inf)")
        if np.any(np.diff(t) <= 0.0):
            bad = int(np.argmax(np.diff(t) <= 0.0))
            raise SensorInputError(
                f"track timestamps must be strictly increasing: t[{bad}] = {t[bad]} s, "
                f"t[{bad + 1}] = {t[bad + 1]} s"
            )
        t.setflags(write=False)
        p.setflags(write=False)
        object.__setattr__(self, "timestamps", t)
        object.__setattr__(self, "positions", p)

    def __len__(self) -> int:
        return int(self.timestamps.size)

    @property
    def last_time(self) -> float:
        """Time of the latest observation (s)."""
        return float(self.timestamps[-1])

    @property
    def last_position(self) -> FloatArray:
        """Latest observed position (m), shape (2,)."""
        return self.positions[-1]

    def window(self, duration: float) -> Track:
        """The observations within ``duration`` (s) of the latest one (at least the latest)."""
        require_non_negative("duration (s)", duration)
        keep = self.timestamps >= self.last_time - duration
        return Track(self.timestamps[keep], self.positions[keep])

    def appended(self, t: float, position: ArrayLike) -> Track:
        """A new track with one more observation (t must be later than the last)."""
        p = np.asarray(position, dtype=float).reshape(1, 2)
        return Track(np.append(self.timestamps, t), np.vstack([self.positions, p]))


def observe(
    motion: Motion,
    times: ArrayLike,
    *,
    noise_std: float = 0.0,
    rng: np.random.Generator | None = None,
) -> Track:
    """Sample a :class:`Track` of ``motion`` at ``times`` (s, (n,)) with isotropic Gaussian
    position noise of standard deviation ``noise_std`` (m)."""
    require_non_negative("noise_std (m)", noise_std)
    t = np.atleast_1d(np.asarray(times, dtype=float))
    p = np.atleast_2d(motion.position(t))
    if noise_std > 0.0:
        generator = rng if rng is not None else np.random.default_rng(0)
        p = p + generator.normal(0.0, noise_std, size=p.shape)
    return Track(t, p)
