"""Pursuit-evasion with unicycles (thesis sec. 5.1.2, Fig. 5.5-5.6).

Both agents are unicycles (eq. 5.1-5.3) driving forward at constant speed (eq. 5.4) and
re-deciding in pure feedback every control cycle:

- the pursuer aligns with the line of sight n_aim to the evader: omega = k sign(theta_aim -
  theta) (eq. 5.12);
- the evader aligns with n_eva, a direction orthogonal to its line of sight -n_aim to the
  pursuer: omega = k sign(theta_eva - theta) (eq. 5.5). Of the two orthogonal directions it
  takes the one nearer its current heading (it keeps running the way it goes; an exact tie
  takes the counter-clockwise one).

Angle errors are wrapped to (-pi, pi]. With the two agents on top of each other the line of
sight is undefined and both keep their heading (omega = 0). Between decisions the inputs are
held and the motion is integrated exactly (an arc).

With equal speeds v and gains k the coupled system converges to a limit cycle on which both
turn at the full rate k on one circle of radius v / k, a quarter turn apart: relative
orientation pi/2 (:func:`measure_limit_cycle`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError, require_finite, require_positive
from coexistence.world.frames import wrap_angle, wrap_angles
from coexistence.world.motion import steer_towards

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class UnicycleGains:
    """One agent's constant speed v_bar (m/s, > 0) and steering gain k (rad/s, > 0)."""

    speed: float
    k: float

    def __post_init__(self) -> None:
        require_positive("speed (m/s)", self.speed)
        require_positive("k (rad/s)", self.k)

    @property
    def turning_radius(self) -> float:
        """v_bar / k (m), the radius at full turning rate."""
        return self.speed / self.k


@dataclass(frozen=True)
class PursuitEvasionParameters:
    """Parameters of the pursuit-evasion game.

    Attributes:
        pursuer: the pursuer's speed and gain.
        evader: the evader's speed and gain.
        control_period: time between feedback decisions (s), > 0.
    """

    pursuer: UnicycleGains
    evader: UnicycleGains
    control_period: float = 0.01

    def __post_init__(self) -> None:
        require_positive("control_period (s)", self.control_period)

    @classmethod
    def identical(
        cls, speed: float, k: float, *, control_period: float = 0.01
    ) -> PursuitEvasionParameters:
        """Two identical agents (the thesis' two identical humanoids)."""
        gains = UnicycleGains(speed, k)
        return cls(gains, gains, control_period)


def _pose(name: str, value: ArrayLike) -> FloatArray:
    p = np.asarray(value, dtype=float)
    if p.shape != (3,):
        raise ParameterError(f"{name} must have shape (3,) (x, y, theta), got {p.shape}")
    require_finite(name, p)
    return p


def _position(name: str, value: ArrayLike) -> FloatArray:
    p = np.asarray(value, dtype=float)
    if p.shape[-1:] != (2,):
        raise ParameterError(f"{name} must be a position (x, y), got shape {p.shape}")
    require_finite(name, p)
    return p[:2]


def _aim_rate(x: float, y: float, theta: float, tx: float, ty: float, k: float) -> float:
    """omega = k sign(theta_aim - theta) towards (tx, ty) (eq. 5.12); 0 on the target."""
    dx, dy = tx - x, ty - y
    if dx == 0.0 and dy == 0.0:
        return 0.0
    return steer_towards(theta, math.atan2(dy, dx), k)


def _evader_heading(x: float, y: float, theta: float, px: float, py: float) -> float | None:
    dx, dy = x - px, y - py  # -n_aim: away from the pursuer
    if dx == 0.0 and dy == 0.0:
        return None
    away = math.atan2(dy, dx)
    ccw, cw = wrap_angle(away + 0.5 * math.pi), wrap_angle(away - 0.5 * math.pi)
    return ccw if abs(wrap_angle(ccw - theta)) <= abs(wrap_angle(cw - theta)) else cw


def _evade_rate(x: float, y: float, theta: float, px: float, py: float, k: float) -> float:
    """omega = k sign(theta_eva - theta) (eq. 5.5); 0 on the pursuer."""
    heading = _evader_heading(x, y, theta, px, py)
    return 0.0 if heading is None else steer_towards(theta, heading, k)


def pursuer_command(
    pursuer_pose: ArrayLike, evader_position: ArrayLike, params: PursuitEvasionParameters
) -> tuple[float, float]:
    """(v (m/s), omega (rad/s)) of the pursuer at pose (x, y, theta) (eq. 5.4, 5.12)."""
    x, y, theta = (float(c) for c in _pose("pursuer_pose", pursuer_pose))
    tx, ty = (float(c) for c in _position("evader_position", evader_position))
    gains = params.pursuer
    return gains.speed, _aim_rate(x, y, theta, tx, ty, gains.k)


def evader_heading(evader_pose: ArrayLike, pursuer_position: ArrayLike) -> float | None:
    """theta_eva (rad): the direction orthogonal to the line of sight -n_aim (evader to
    pursuer) nearer the evader's heading; None when the line of sight is undefined."""
    x, y, theta = (float(c) for c in _pose("evader_pose", evader_pose))
    px, py = (float(c) for c in _position("pursuer_position", pursuer_position))
    return _evader_heading(x, y, theta, px, py)


def evader_command(
    evader_pose: ArrayLike, pursuer_position: ArrayLike, params: PursuitEvasionParameters
) -> tuple[float, float]:
    """(v (m/s), omega (rad/s)) of the evader at pose (x, y, theta) (eq. 5.4-5.5)."""
    x, y, theta = (float(c) for c in _pose("evader_pose", evader_pose))
    px, py = (float(c) for c in _position("pursuer_position", pursuer_position))
    gains = params.evader
    return gains.speed, _evade_rate(x, y, theta, px, py, gains.k)


def _arc(
    x: float, y: float, theta: float, v: float, omega: float, dt: float
) -> tuple[float, float, float]:
    """Exact unicycle motion over dt with constant (v, omega), as :func:`unicycle_step`."""
    dtheta = omega * dt
    if abs(dtheta) < 1e-9:
        mid = theta + 0.5 * dtheta
        x += v * dt * math.cos(mid)
        y += v * dt * math.sin(mid)
    else:
        x += v / omega * (math.sin(theta + dtheta) - math.sin(theta))
        y -= v / omega * (math.cos(theta + dtheta) - math.cos(theta))
    return x, y, wrap_angle(theta + dtheta)


@dataclass(frozen=True)
class PursuitEvasionResult:
    """Sampled paths of a pursuit-evasion run.

    Attributes:
        t: times (s), shape (n,), one per control cycle from 0.
        pursuer: pursuer poses (x, y, theta) (m, rad, world), shape (n, 3).
        evader: evader poses, shape (n, 3).
        params: the parameters of the run.
    """

    t: FloatArray
    pursuer: FloatArray
    evader: FloatArray
    params: PursuitEvasionParameters

    @property
    def separation(self) -> FloatArray:
        """Distance between the agents (m), shape (n,)."""
        d = self.evader[:, :2] - self.pursuer[:, :2]
        return np.hypot(d[:, 0], d[:, 1])

    @property
    def relative_orientation(self) -> FloatArray:
        """|theta_evader - theta_pursuer| wrapped to [0, pi] (rad), shape (n,)."""
        return np.abs(wrap_angles(self.evader[:, 2] - self.pursuer[:, 2]))


def simulate_pursuit_evasion(
    pursuer_pose: ArrayLike,
    evader_pose: ArrayLike,
    params: PursuitEvasionParameters,
    *,
    duration: float,
) -> PursuitEvasionResult:
    """Run the coupled feedback loop for ``duration`` (s); both decide from the same sampled
    poses, then move exactly under their held inputs for one control period."""
    require_positive("duration (s)", duration)
    p = _pose("pursuer_pose", pursuer_pose).copy()
    e = _pose("evader_pose", evader_pose).copy()
    p[2], e[2] = wrap_angle(float(p[2])), wrap_angle(float(e[2]))
    dt = params.control_period
    n = math.ceil(duration / dt - 1e-9) + 1
    pursuer = np.empty((n, 3))
    evader = np.empty((n, 3))
    pursuer[0], evader[0] = p, e
    px, py, pth = (float(c) for c in p)
    ex, ey, eth = (float(c) for c in e)
    vp, kp = params.pursuer.speed, params.pursuer.k
    ve, ke = params.evader.speed, params.evader.k
    for i in range(1, n):
        wp = _aim_rate(px, py, pth, ex, ey, kp)
        we = _evade_rate(ex, ey, eth, px, py, ke)
        px, py, pth = _arc(px, py, pth, vp, wp, dt)
        ex, ey, eth = _arc(ex, ey, eth, ve, we, dt)
        pursuer[i] = (px, py, pth)
        evader[i] = (ex, ey, eth)
    return PursuitEvasionResult(np.arange(n, dtype=np.float64) * dt, pursuer, evader, params)


@dataclass(frozen=True)
class CircleFit:
    """A least-squares circle: centre (m, (2,)), radius (m), RMS radial residual (m)."""

    center: FloatArray
    radius: float
    residual: float


def fit_circle(points: ArrayLike) -> CircleFit:
    """Algebraic (Kasa) least-squares circle through points (n, 2), n >= 3, not collinear."""
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 3:
        raise ParameterError(f"fit_circle needs points of shape (n, 2), n >= 3, got {p.shape}")
    mean = p.mean(axis=0)
    q = p - mean
    a = np.column_stack([2.0 * q, np.ones(len(q))])
    b = np.einsum("ij,ij->i", q, q)
    solution, _, rank, _ = np.linalg.lstsq(a, b, rcond=None)
    if rank < 3:
        raise ParameterError("fit_circle: the points are collinear (no finite circle)")
    center = solution[:2]
    radius = math.sqrt(max(float(solution[2] + center @ center), 0.0))
    residual = float(np.sqrt(np.mean((np.linalg.norm(q - center, axis=1) - radius) ** 2)))
    return CircleFit(center + mean, radius, residual)


@dataclass(frozen=True)
class LimitCycle:
    """The final cycle of a pursuit-evasion run, measured over its last part.

    Attributes:
        relative_orientation: mean |theta_evader - theta_pursuer| (rad).
        pursuer_circle: circle fitted to the pursuer's path.
        evader_circle: circle fitted to the evader's path.
        separation: mean distance between the agents (m).
    """

    relative_orientation: float
    pursuer_circle: CircleFit
    evader_circle: CircleFit
    separation: float

    @property
    def radius(self) -> float:
        """Mean of the two fitted radii (m)."""
        return 0.5 * (self.pursuer_circle.radius + self.evader_circle.radius)


def measure_limit_cycle(result: PursuitEvasionResult, *, tail: float) -> LimitCycle:
    """Measure the cycle over the last ``tail`` seconds of ``result``; choose ``tail`` of at
    least one revolution (2 pi / k) for a meaningful circle fit."""
    require_positive("tail (s)", tail)
    keep = result.t >= result.t[-1] - tail
    if np.count_nonzero(keep) < 3:
        raise ParameterError(f"tail {tail} s holds fewer than 3 samples")
    return LimitCycle(
        relative_orientation=float(np.mean(result.relative_orientation[keep])),
        pursuer_circle=fit_circle(result.pursuer[keep, :2]),
        evader_circle=fit_circle(result.evader[keep, :2]),
        separation=float(np.mean(result.separation[keep])),
    )
