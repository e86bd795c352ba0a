"""The risk of fall r_fall (thesis sec. 4.3: "the robot can estimate the risk of fall r_fall
based on IMU measurement and ZMP support area"; thresholds r_fall_low / r_fall_high of Fig. 4.3).

The thesis gives no formula; this one combines three normalised terms (pure numpy, world frame,
SI units):

1. **Capture point** (eq. 5.15). With eta = sqrt(g / h) (h the LIP height),
   xi = c + c'/eta is where the CoM comes to rest; the viable region V is the convex hull of
   the soles in contact, the sole of the planned touch-down of the swing foot (walking) and
   the ground projections of established hand contacts (add contact, sec. 4.3.1: extra
   contacts enlarge the support area, a simpler stand-in for a multi-contact criterion).
   With d_xi = signed_distance(xi, V) (m, positive inside)::

       r_cp = clip((m_safe - d_xi) / (m_safe + m_fall), 0, 1)

   0 when xi is at least ``capture_safe_margin`` m_safe inside V, 1 when it is more than
   ``capture_fall_distance`` m_fall outside (further than a recovery - ankle and hip torques,
   the CoM-height change - can absorb), linear in between.

2. **Measured ZMP margin** (tipping onset). The ZMP cannot leave the support area S (hull of
   the soles in contact and the hand contacts); reaching its edge means the foot starts to
   roll. With d_z = signed_distance(z, S)::

       r_zmp = r_zmp_max clip((m_zmp - d_z) / m_zmp, 0, 1)

   saturating at ``zmp_risk_max`` (0.5 by default): a sustained lean or push held at the edge
   is significant (above r_fall_low) but recoverable (below r_fall_high). 0 without a measured
   ZMP (no ground contact: the capture-point term then decides).

3. **Torso tilt** (IMU), towards the robot's fall threshold, predicted ``tilt_lookahead``
   T_theta ahead with the measured tilt rate (the gyroscope; a body rotating over a sole edge
   by its angular momentum, which the LIP capture point does not see)::

       theta_p = theta + T_theta max(0, theta'),
       r_tilt = clip((theta_p - theta_safe) / (theta_fall - theta_safe), 0, 1)

and ``r_fall = max(r_cp, r_zmp, r_tilt)`` (the most alarming term; each is monotone in its
input, so r_fall is). Without any support (no sole in contact, no planned foothold, no hand
contact) r_cp = 1.

:class:`FallRiskFilter` removes chattering: the ZMP term is low-passed (first order,
``zmp_time_constant`` 0.5 s: only a *sustained* ZMP at the edge counts - a lean held 0.8 s
reaches 0.4 - not the centre of pressure at a sole edge for a few ticks at every lift-off, nor
JVRC-1's measured ZMP riding the inner sole edge for ~0.35 s of every step of a normal walk),
and the combined value rises instantly but decays with ``release_time_constant`` (0.3 s; a
peak-hold: no delay to reach r_fall_high, no oscillation around r_fall_low).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba as nb
import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import (
    ParameterError,
    finite_vector,
    require_non_negative,
    require_positive,
)
from coexistence.gait.lipm import GRAVITY
from coexistence.gait.support import MIN_EDGE
from coexistence.robots import get_fullbody, get_robot

FloatArray = NDArray[np.float64]


def _points(owner: str, name: str, value: ArrayLike, *, allow_empty: bool) -> FloatArray:
    array = np.array(value, dtype=float)
    if array.size == 0 and allow_empty:
        return np.zeros((0, 2))
    if array.ndim != 2 or array.shape[1] != 2 or len(array) == 0:
        raise ParameterError(f"{owner}.{name} must have shape (k, 2), got {array.shape}")
    if not np.isfinite(array).all():
        raise ParameterError(f"{owner}.{name} must be finite, got {array}")
    array.setflags(write=False)
    return array


def _vector(owner: str, name: str, value: ArrayLike, size: int) -> FloatArray:
    """:func:`coexistence.errors.finite_vector` (the same checks and messages) with the
    array methods, which skip numpy's function wrappers (a sample is built every period)."""
    array = np.array(value, dtype=float)
    if array.shape != (size,) or not np.isfinite(array).all():
        return finite_vector(f"{owner}.{name}", value, size)  # raises with its message
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class BalanceSample:
    """What the r_fall estimate is computed from (world frame, SI units); validated.

    Attributes:
        com: CoM position (m), shape (3,); com_velocity: (m/s), shape (3,).
        zmp: measured ZMP on the floor (m), shape (2,); ``None`` without ground contact.
        support: vertices of the soles now in contact (m), shape (k, 2) (their convex hull is
            taken; k = 0: no sole in contact).
        next_foothold: sole polygon of the planned touch-down of the swing foot (m), shape
            (m, 2); ``None`` when not walking or in double support.
        extra_contacts: ground projections of established hand contacts (m), shape (j, 2).
        torso_tilt: angle of the torso's z axis from the vertical (rad), >= 0.
        torso_tilt_rate: its time derivative (rad/s), from the torso's angular velocity.
        com_height: LIP height h (m) for eta = sqrt(g / h), > 0.
        heading: the robot's heading (rad, world; the mean yaw of its soles), None if unknown
            (the safe fall reads it to choose the protective posture).
    """

    com: FloatArray
    com_velocity: FloatArray
    zmp: FloatArray | None
    support: FloatArray
    next_foothold: FloatArray | None
    extra_contacts: FloatArray
    torso_tilt: float
    com_height: float
    heading: float | None = None
    torso_tilt_rate: float = 0.0

    def __post_init__(self) -> None:
        owner = "BalanceSample"
        object.__setattr__(self, "com", _vector(owner, "com", self.com, 3))
        object.__setattr__(
            self, "com_velocity", _vector(owner, "com_velocity", self.com_velocity, 3)
        )
        if self.zmp is not None:
            object.__setattr__(self, "zmp", _vector(owner, "zmp", self.zmp, 2))
        object.__setattr__(
            self, "support", _points(owner, "support", self.support, allow_empty=True)
        )
        if self.next_foothold is not None:
            object.__setattr__(
                self,
                "next_foothold",
                _points(owner, "next_foothold", self.next_foothold, allow_empty=False),
            )
        object.__setattr__(
            self,
            "extra_contacts",
            _points(owner, "extra_contacts", self.extra_contacts, allow_empty=True),
        )
        require_non_negative("BalanceSample.torso_tilt (rad)", self.torso_tilt)
        if not math.isfinite(self.torso_tilt_rate):
            raise ParameterError(
                f"BalanceSample.torso_tilt_rate must be finite, got {self.torso_tilt_rate!r}"
            )
        require_positive("BalanceSample.com_height (m)", self.com_height)
        if self.heading is not None and not math.isfinite(self.heading):
            raise ParameterError(f"BalanceSample.heading must be finite, got {self.heading!r}")

    @property
    def eta(self) -> float:
        """eta = sqrt(g / h) (1/s)."""
        return math.sqrt(GRAVITY / self.com_height)

    @property
    def capture_point(self) -> FloatArray:
        """xi = c + c'/eta (m, (2,)), eq. 5.15."""
        return self.com[:2] + self.com_velocity[:2] / self.eta

    def support_area(self) -> FloatArray:
        """Hull of the soles in contact and the hand contacts (m, (m, 2)); may be empty."""
        return _hull_points([self.support, self.extra_contacts])

    def viable_region(self) -> FloatArray:
        """Hull of the support area and the next foothold (m, (m, 2)); may be empty."""
        parts = [self.support, self.extra_contacts]
        if self.next_foothold is not None:
            parts.append(self.next_foothold)
        return _hull_points(parts)


def _hull_points(parts: Sequence[FloatArray]) -> FloatArray:
    """Convex hull (m, 2) of the vertices of ``parts`` (each (k, 2), m, world),
    counter-clockwise: :func:`coexistence.gait.support.convex_hull` (Andrew's monotone chain,
    the same vertices in the same order), compiled for the few vertices of soles and contacts
    (every control period: numpy's per-call overhead dominated r_fall)."""
    points = np.concatenate([np.asarray(p, dtype=float).reshape(-1, 2) for p in parts])
    return _monotone_chain(np.ascontiguousarray(points))


@nb.njit(nb.float64[:, ::1](nb.float64[:, ::1]), cache=True)
def _monotone_chain(points):  # pragma: no cover - compiled
    """The hull of :func:`_hull_points`: the points sorted by (x, y), exact duplicates
    dropped, then the lower and the upper chain (turns <= 0 removed)."""
    n = points.shape[0]
    order = np.argsort(points[:, 1], kind="mergesort")
    order = order[np.argsort(points[order, 0], kind="mergesort")]
    pts = np.empty((n, 2))
    m = 0
    for i in order:
        x, y = points[i, 0], points[i, 1]
        if m and pts[m - 1, 0] == x and pts[m - 1, 1] == y:
            continue
        pts[m, 0], pts[m, 1] = x, y
        m += 1
    if m <= 2:
        return pts[:m].copy()
    chain = np.empty((2 * m, 2))
    k = 0
    for start, stop, step in ((0, m, 1), (m - 1, -1, -1)):
        base = k
        for i in range(start, stop, step):
            qx, qy = pts[i, 0], pts[i, 1]
            while k - base >= 2:
                ox, oy = chain[k - 2, 0], chain[k - 2, 1]
                ax, ay = chain[k - 1, 0], chain[k - 1, 1]
                if (ax - ox) * (qy - oy) - (ay - oy) * (qx - ox) > 0.0:
                    break
                k -= 1
            chain[k, 0], chain[k, 1] = qx, qy
            k += 1
        k -= 1  # each chain's last point is the other's first
    return chain[:k].copy()


@nb.njit(nb.float64(nb.float64, nb.float64, nb.float64[:, ::1], nb.float64), cache=True)
def _distance(px, py, polygon, min_edge):  # pragma: no cover - compiled
    n = polygon.shape[0]
    inside, outside = math.inf, math.inf  # nearest half-plane depth, nearest edge distance
    all_inside = True
    any_edge = False
    for i in range(n):
        ax, ay = polygon[i, 0], polygon[i, 1]
        bx, by = polygon[(i + 1) % n, 0], polygon[(i + 1) % n, 1]
        ex, ey = bx - ax, by - ay
        length = math.hypot(ex, ey)
        if length <= min_edge:
            continue
        any_edge = True
        dx, dy = px - ax, py - ay
        depth = (ex * dy - ey * dx) / length  # along the inward normal (-e_y, e_x) / |e|
        inside = min(inside, depth)
        if depth < 0.0:
            all_inside = False
        u = min(1.0, max(0.0, (dx * ex + dy * ey) / (length * length)))
        outside = min(outside, math.hypot(dx - u * ex, dy - u * ey))
    if not any_edge:
        return -math.hypot(px - polygon[0, 0], py - polygon[0, 1])
    return inside if all_inside else -outside


def _signed_distance(px: float, py: float, polygon: FloatArray) -> float:
    """Signed distance (m) from (px, py) to a convex CCW ``polygon`` (m, 2) (non-empty),
    positive inside: :func:`coexistence.gait.support.signed_distance` (edges shorter than
    ``MIN_EDGE`` ignored; a polygon without edges gives minus the distance to its first
    vertex), compiled."""
    return float(_distance(float(px), float(py), polygon, MIN_EDGE))


@dataclass(frozen=True)
class FallRiskParameters:
    """Margins and scales of r_fall (module docstring); validated. The defaults are NAO's
    (:meth:`for_robot`).

    Attributes:
        capture_safe_margin: m_safe (m), r_cp = 0 with the capture point this deep inside.
        capture_fall_distance: m_fall (m), r_cp = 1 with it this far outside.
        zmp_safe_margin: m_zmp (m), r_zmp = 0 with the measured ZMP this deep inside.
        zmp_risk_max: r_zmp at (and beyond) the support edge, in [0, 1].
        tilt_safe: theta_safe (rad), r_tilt = 0 below.
        tilt_fall: theta_fall (rad), r_tilt = 1 above (the robot's fall threshold).
        tilt_lookahead: T_theta (s), how far ahead the tilt is predicted with its rate.
        zmp_time_constant: low-pass of the ZMP term in :class:`FallRiskFilter` (s), 0 = none.
        release_time_constant: decay of the filtered r_fall (s), 0 = none (it rises at once).
    """

    capture_safe_margin: float = 0.022
    capture_fall_distance: float = 0.08
    zmp_safe_margin: float = 0.009
    zmp_risk_max: float = 0.5
    tilt_safe: float = 0.15
    tilt_fall: float = 0.5
    tilt_lookahead: float = 0.2
    zmp_time_constant: float = 0.5
    release_time_constant: float = 0.3

    def __post_init__(self) -> None:
        require_non_negative("capture_safe_margin (m)", self.capture_safe_margin)
        require_non_negative("capture_fall_distance (m)", self.capture_fall_distance)
        if self.capture_safe_margin + self.capture_fall_distance <= 0.0:
            raise ParameterError(
                "capture_safe_margin + capture_fall_distance must be > 0, got "
                f"{self.capture_safe_margin} + {self.capture_fall_distance} m"
            )
        require_positive("zmp_safe_margin (m)", self.zmp_safe_margin)
        if not 0.0 <= self.zmp_risk_max <= 1.0 or not math.isfinite(self.zmp_risk_max):
            raise ParameterError(f"zmp_risk_max must be in [0, 1], got {self.zmp_risk_max!r}")
        require_non_negative("tilt_safe (rad)", self.tilt_safe)
        require_positive("tilt_fall (rad)", self.tilt_fall)
        if not self.tilt_safe < self.tilt_fall:
            raise ParameterError(
                f"tilt_safe must be < tilt_fall, got {self.tilt_safe} >= {self.tilt_fall} rad"
            )
        require_non_negative("tilt_lookahead (s)", self.tilt_lookahead)
        require_non_negative("zmp_time_constant (s)", self.zmp_time_constant)
        require_non_negative("release_time_constant (s)", self.release_time_constant)

    @classmethod
    def for_robot(cls, name: str) -> FallRiskParameters:
        """The tuned parameters of robot ``name`` (``nao`` or ``jvrc1``): the capture-point and
        ZMP margins in sole widths w (NAO 0.088 m, JVRC-1 0.12 m): m_safe = 0.25 w,
        m_fall = 0.9 w (r_cp = 0.7 at xi 0.55 w outside), m_zmp = 0.1 w; theta_fall the robot's
        fall threshold. Tuned on the full body (sim/fall_study.py): the capture-point
        excursions of recovered pushes on the standing robots scale with the sole width (NAO
        up to 0.43 w outside, JVRC-1 0.49 w), not with the CoM height."""
        w = get_robot(name).foot.width
        return cls(
            capture_safe_margin=0.25 * w,
            capture_fall_distance=0.9 * w,
            zmp_safe_margin=0.1 * w,
            tilt_fall=get_fullbody(name).fall.max_tilt,
        )


@dataclass(frozen=True)
class FallRisk:
    """One r_fall estimate (module docstring).

    Attributes:
        value: r_fall = max of the terms, in [0, 1].
        capture_risk, zmp_risk, tilt_risk: the terms r_cp, r_zmp, r_tilt, in [0, 1].
        capture_point: xi (m, world), shape (2,).
        capture_margin: signed distance of xi to the viable region (m, positive inside;
            -inf without any support).
        zmp_margin: signed distance of the measured ZMP to the support area (m, positive
            inside); None without a measured ZMP or support area.
        support_centre: centroid of the vertices of the support area (of the viable region
            without one) (m, world), shape (2,); None without any support.
        heading: the sample's heading (rad, world), None if unknown.
        zmp: the sample's measured ZMP (m, world), (2,), None without ground contact.
    """

    value: float
    capture_risk: float
    zmp_risk: float
    tilt_risk: float
    capture_point: FloatArray
    capture_margin: float
    zmp_margin: float | None
    support_centre: FloatArray | None = None
    heading: float | None = None
    zmp: FloatArray | None = None

    @property
    def fall_direction(self) -> float | None:
        """The natural fall direction (rad, world): of the capture-point error from the support
        centre, xi - c_S (sec. 6.1); None without support or with xi on the centre."""
        if self.support_centre is None:
            return None
        d = self.capture_point - self.support_centre
        if float(np.hypot(d[0], d[1])) < 1e-9:
            return None
        return math.atan2(float(d[1]), float(d[0]))


def _ramp(x: float) -> float:
    return min(1.0, max(0.0, x))


def fall_risk(sample: BalanceSample, params: FallRiskParameters | None = None) -> FallRisk:
    """r_fall of ``sample`` (module docstring); ``params`` default :class:`FallRiskParameters`."""
    p = params or FallRiskParameters()
    xi = sample.capture_point
    area = _hull_points([sample.support, sample.extra_contacts])
    if sample.next_foothold is None:
        viable = area
    else:
        viable = _hull_points([sample.support, sample.extra_contacts, sample.next_foothold])
    xi_x, xi_y = xi.tolist()
    if len(viable):
        d_xi = _signed_distance(xi_x, xi_y, viable)
        r_cp = _ramp((p.capture_safe_margin - d_xi) / (p.capture_safe_margin
                                                       + p.capture_fall_distance))  # fmt: skip
    else:
        d_xi, r_cp = -math.inf, 1.0
    d_z: float | None = None
    r_zmp = 0.0
    if sample.zmp is not None and len(area):
        zx, zy = sample.zmp.tolist()
        d_z = _signed_distance(zx, zy, area)
        r_zmp = p.zmp_risk_max * _ramp((p.zmp_safe_margin - d_z) / p.zmp_safe_margin)
    tilt = sample.torso_tilt + p.tilt_lookahead * max(0.0, sample.torso_tilt_rate)
    r_tilt = _ramp((tilt - p.tilt_safe) / (p.tilt_fall - p.tilt_safe))
    xi_out = np.array(xi, dtype=float)
    xi_out.setflags(write=False)
    centre_of = area if len(area) else viable
    centre = None
    if len(centre_of):
        k = len(centre_of)
        sx = sy = 0.0
        for vx, vy in centre_of.tolist():
            sx += vx
            sy += vy
        centre = np.array([sx / k, sy / k])
        centre.setflags(write=False)
    return FallRisk(
        value=max(r_cp, r_zmp, r_tilt),
        capture_risk=r_cp,
        zmp_risk=r_zmp,
        tilt_risk=r_tilt,
        capture_point=xi_out,
        capture_margin=float(d_xi),
        zmp_margin=d_z,
        support_centre=centre,
        heading=sample.heading,
        zmp=sample.zmp,
    )


class FallRiskFilter:
    """The r_fall the supervisor reads, without chattering (module docstring): the ZMP term
    low-passed with ``zmp_time_constant``, then ``max`` with the capture-point and tilt terms,
    then a peak-hold decaying with ``release_time_constant`` (rises at once). Mutable.

    Args:
        params: the time constants (and nothing else is used here).
    """

    def __init__(self, params: FallRiskParameters | None = None) -> None:
        self.params = params or FallRiskParameters()
        self._zmp = 0.0  # the low-passed ZMP term, from 0 (no history: no sustained lean)
        self.value: float = 0.0
        """The filtered r_fall, in [0, 1] (0 before the first update)."""

    def reset(self) -> None:
        """Forget the history."""
        self._zmp = 0.0
        self.value = 0.0

    @property
    def zmp_risk(self) -> float:
        """The low-passed ZMP term, in [0, zmp_risk_max]."""
        return self._zmp

    def update(self, risk: FallRisk, dt: float) -> float:
        """Fold in ``risk`` measured ``dt`` (s) after the previous one; returns the filtered
        r_fall in [0, 1]."""
        require_positive("dt (s)", dt)
        p = self.params
        if p.zmp_time_constant == 0.0:
            self._zmp = risk.zmp_risk
        else:
            self._zmp += (1.0 - math.exp(-dt / p.zmp_time_constant)) * (risk.zmp_risk - self._zmp)
        raw = max(risk.capture_risk, self._zmp, risk.tilt_risk)
        if p.release_time_constant == 0.0 or raw >= self.value:
            self.value = raw
        else:
            self.value = raw + math.exp(-dt / p.release_time_constant) * (self.value - raw)
        return self.value
