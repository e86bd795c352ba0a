"""Safe fall: where and how to fall (thesis sec. 6.1; triggered by r_fall > r_fall_high,
sec. 4.3.1). Pure: the realisation on the full body is
:class:`coexistence.plants.mujoco.fall_controller.FallController`.

Where. The *natural* fall direction psi_n is that of the capture-point error from the support
centre, xi - c_S (xi = c + c'/eta, eq. 5.15; :attr:`FallRisk.fall_direction`). The robot can
bend it by at most ``influence`` (leaning the trunk and bending one knee, cf. [55];
+-45 deg by default), so the candidates are psi in [psi_n - influence, psi_n + influence].
The body lands along the segment from c_S to c_S + L u(psi) (L = ``fall_length``, about the
robot's height); the clearance of a direction to hazards i (people, obstacles: positions p_i
(m, world), radii r_i) is

    clearance(psi) = min_i (dist(p_i, segment(psi)) - r_i) - ``body_half_width``

(+inf without hazards). The chosen direction maximises min(clearance, ``safe_clearance``) and,
among the directions that tie (within 1 mm), deviates least from psi_n: a fall that already
clears every hazard by ``safe_clearance`` is not bent.

How. The protective posture follows the direction relative to the heading, phi = psi - heading
(0 forward, +pi/2 to the left): |phi| <= ``forward_cone`` -> :attr:`PostureKind.FORWARD` (arms
forward to brace, knees and hips bent [53]); |phi| >= pi - ``backward_cone`` ->
:attr:`PostureKind.BACKWARD` (crouch, arms folded, chin tucked [52]); else
:attr:`PostureKind.SIDEWAYS` (crouch, arms folded, chin tucked).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError, require_non_negative, require_positive
from coexistence.perception.fall_risk import FallRisk
from coexistence.world.frames import wrap_angle

FloatArray = NDArray[np.float64]

TIE_TOLERANCE = 1e-3
"""Clearances (m) within this of the best count as equally good."""


class PostureKind(Enum):
    """The protective posture before the impact (module docstring, "How")."""

    FORWARD = "forward"  # arms forward to brace, knees and hips bent
    BACKWARD = "backward"  # crouch, arms folded, chin tucked
    SIDEWAYS = "sideways"  # crouch, arms folded, chin tucked, leaning to the side


@dataclass(frozen=True)
class SafeFallParameters:
    """Parameters of the fall plan (SI units, rad); validated.

    Attributes:
        influence: largest deviation from the natural fall direction the robot can cause
            (rad), in [0, pi].
        fall_length: length L of the landing segment from the support centre (m).
        body_half_width: half the width of the falling body (m), subtracted from clearances.
        hazard_radius: radius of a hazard given without one (m), e.g. a person's 0.25 m.
        safe_clearance: clearance (m) beyond which a direction is not bent further.
        forward_cone, backward_cone: half-angles (rad) of the forward / backward postures.
        samples: candidate directions across the reachable cone (odd, >= 3).
    """

    influence: float = math.pi / 4.0
    fall_length: float = 0.6
    body_half_width: float = 0.1
    hazard_radius: float = 0.25
    safe_clearance: float = 0.3
    forward_cone: float = math.pi / 4.0
    backward_cone: float = math.pi / 4.0
    samples: int = 91

    def __post_init__(self) -> None:
        if not 0.0 <= self.influence <= math.pi:
            raise ParameterError(f"influence must be in [0, pi] rad, got {self.influence!r}")
        require_positive("fall_length (m)", self.fall_length)
        require_non_negative("body_half_width (m)", self.body_half_width)
        require_non_negative("hazard_radius (m)", self.hazard_radius)
        require_non_negative("safe_clearance (m)", self.safe_clearance)
        for name in ("forward_cone", "backward_cone"):
            value = getattr(self, name)
            if not 0.0 <= value <= math.pi / 2.0:
                raise ParameterError(f"{name} must be in [0, pi/2] rad, got {value!r}")
        if self.samples < 3 or self.samples % 2 == 0:
            raise ParameterError(f"samples must be odd and >= 3, got {self.samples!r}")

    @classmethod
    def for_robot(cls, name: str) -> SafeFallParameters:
        """Landing length and body width of robot ``name`` from its standing CoM height
        (NAO 0.57 m tall, JVRC-1 1.7 m: about 2.2 times the standing CoM height)."""
        from coexistence.robots import get_fullbody

        h = get_fullbody(name).standing_com_height
        return cls(fall_length=2.2 * h, body_half_width=0.4 * h)


@dataclass(frozen=True)
class FallPlan:
    """Where and how to fall (module docstring); angles in rad, world frame unless relative.

    Attributes:
        direction: chosen fall direction psi.
        natural_direction: psi_n, of the capture-point error.
        deviation: psi - psi_n (wrapped), |deviation| <= influence.
        heading: the robot's heading when the plan was made.
        relative_direction: phi = psi - heading (wrapped; 0 forward, +pi/2 left).
        kind: the protective posture.
        origin: the support centre c_S (m, world), shape (2,).
        clearance: clearance of the chosen direction to the hazards (m; +inf without).
        natural_clearance: that of the natural direction (m).
    """

    direction: float
    natural_direction: float
    deviation: float
    heading: float
    relative_direction: float
    kind: PostureKind
    origin: FloatArray
    clearance: float
    natural_clearance: float

    @property
    def lateral(self) -> float:
        """sin(phi): +1 falling to the left, -1 to the right, 0 forward/backward."""
        return math.sin(self.relative_direction)

    @property
    def sagittal(self) -> float:
        """cos(phi): +1 falling forward, -1 backward."""
        return math.cos(self.relative_direction)


def posture_kind(
    relative_direction: float, params: SafeFallParameters | None = None
) -> PostureKind:
    """The protective posture for a fall at ``relative_direction`` (rad, robot frame)."""
    p = params or SafeFallParameters()
    phi = abs(wrap_angle(relative_direction))
    if phi <= p.forward_cone:
        return PostureKind.FORWARD
    if phi >= math.pi - p.backward_cone:
        return PostureKind.BACKWARD
    return PostureKind.SIDEWAYS


def _hazards(
    hazards: ArrayLike, radii: ArrayLike | float | None, default: float
) -> tuple[FloatArray, FloatArray]:
    points = np.asarray(hazards, dtype=float).reshape(-1, 2)
    if radii is None:
        r = np.full(len(points), default)
    else:
        r = np.broadcast_to(np.asarray(radii, dtype=float), (len(points),)).copy()
    if not (np.isfinite(points).all() and np.isfinite(r).all()) or np.any(r < 0.0):
        raise ParameterError(
            f"hazards must be finite (n, 2) positions with radii >= 0, got {points} and {r}"
        )
    return points, r


def clearance(
    direction: float,
    origin: ArrayLike,
    hazards: ArrayLike,
    radii: ArrayLike | float | None = None,
    params: SafeFallParameters | None = None,
) -> float:
    """Clearance (m) of a fall towards ``direction`` (rad, world) from ``origin`` (2,) to the
    ``hazards`` (n, 2) (module docstring); +inf without hazards."""
    p = params or SafeFallParameters()
    points, r = _hazards(hazards, radii, p.hazard_radius)
    return float(
        _clearances(np.array([direction]), np.asarray(origin, dtype=float), points, r, p)[0]
    )


def _clearances(
    directions: FloatArray, origin: FloatArray, points: FloatArray, r: FloatArray,
    p: SafeFallParameters,
) -> FloatArray:  # fmt: skip
    if len(points) == 0:
        return np.full(len(directions), np.inf)
    u = np.stack([np.cos(directions), np.sin(directions)], axis=1)  # (k, 2)
    rel = points - origin  # (n, 2)
    along = np.clip(rel @ u.T, 0.0, p.fall_length)  # (n, k)
    nearest = along[:, :, None] * u[None, :, :]  # (n, k, 2)
    dist = np.linalg.norm(rel[:, None, :] - nearest, axis=2)  # (n, k)
    return np.min(dist - r[:, None], axis=0) - p.body_half_width


def choose_fall_direction(
    natural_direction: float,
    origin: ArrayLike,
    hazards: ArrayLike = (),
    radii: ArrayLike | float | None = None,
    params: SafeFallParameters | None = None,
) -> tuple[float, float, float]:
    """(direction (rad), its clearance (m), the natural direction's clearance (m)) within the
    reachable cone around ``natural_direction`` (module docstring, "Where")."""
    p = params or SafeFallParameters()
    if not math.isfinite(natural_direction):
        raise ParameterError(f"natural_direction must be finite, got {natural_direction!r}")
    o = np.asarray(origin, dtype=float)
    if o.shape != (2,) or not np.isfinite(o).all():
        raise ParameterError(f"origin must be a finite (2,) point, got {o!r}")
    points, r = _hazards(hazards, radii, p.hazard_radius)
    offsets = np.linspace(-p.influence, p.influence, p.samples)
    c = _clearances(natural_direction + offsets, o, points, r, p)
    natural = float(c[p.samples // 2])
    score = np.minimum(c, p.safe_clearance)
    best = float(np.max(score))
    ties = np.flatnonzero(score >= best - TIE_TOLERANCE)
    k = int(ties[np.argmin(np.abs(offsets[ties]))])
    return wrap_angle(natural_direction + float(offsets[k])), float(c[k]), natural


def plan_fall(
    risk: FallRisk,
    hazards: ArrayLike = (),
    params: SafeFallParameters | None = None,
    *,
    radii: ArrayLike | float | None = None,
    heading: float | None = None,
) -> FallPlan:
    """The fall plan from the r_fall estimate ``risk`` (its capture point, support centre and
    heading; ``heading`` (rad) overrides the latter) and the ``hazards`` (n, 2) (m, world) of
    ``radii`` (m; default ``params.hazard_radius``).

    Without a support centre (no support at all) the origin is the capture point and the
    natural direction is backward; with the capture point on the centre it is the heading's.
    """
    p = params or SafeFallParameters()
    psi_h = heading if heading is not None else risk.heading
    if psi_h is None:
        raise ParameterError("plan_fall needs the robot's heading (FallRisk.heading or heading=)")
    origin = risk.support_centre if risk.support_centre is not None else risk.capture_point
    natural = risk.fall_direction
    if natural is None:
        natural = psi_h if risk.support_centre is not None else wrap_angle(psi_h + math.pi)
    direction, c, c_natural = choose_fall_direction(natural, origin, hazards, radii, p)
    phi = wrap_angle(direction - psi_h)
    o = np.array(origin, dtype=float)
    o.setflags(write=False)
    return FallPlan(
        direction=direction,
        natural_direction=wrap_angle(natural),
        deviation=wrap_angle(direction - natural),
        heading=wrap_angle(psi_h),
        relative_direction=phi,
        kind=posture_kind(phi, p),
        origin=o,
        clearance=c,
        natural_clearance=c_natural,
    )
