"""Add contact (thesis sec. 6.4): an extra support contact of a hand on a known surface.

Two parts:

- where: :func:`reachable_contact_point` picks the point of a known surface (a table top or a
  wall, :data:`KnownSurface`) that the hand reaches, closest to the shoulder along a preferred
  direction (e.g. the direction of the CoM velocity or of the capture point, where the robot
  tends to fall). The framework sets the flag f_cs (a reachable contact surface is present,
  :class:`coexistence.safety.inputs.ContactSurface`) from it (:func:`contact_surface`).
- how: :class:`ContactReach`, a hand generator with the phases APPROACH (to a point above the
  contact point, along the surface normal; lifting first if the hand is below that height),
  DESCEND (to just above the surface), PRESS (towards the surface under the force limiter of
  sec. 6.3, :class:`~coexistence.manipulation.force_limit.ForceLimiter`, until the normal force
  exceeds a threshold for N consecutive periods: the contact is *established*) and HOLD (the
  limiter keeps a modest pressing force; a contact lost for N periods goes back to PRESS).

Reachable point. The surface is a rectangle of a plane (centre c, in-plane axes e1, e2, unit
normal n). With the shoulder s at height h = n . (s - c) > 0 above the plane (the hand comes
from the normal's side) and reach r_a, the reachable part of the plane is the disc of radius
r = sqrt(r_a^2 - h^2) around the projection s_p of s; intersected with the rectangle (shrunk by
``margin``) it is a convex set C. The chosen point is the first point of C on the ray from s_p
along the preferred direction (projected onto the plane); if that ray misses C, the point of
C closest to the ray (and of those, the closest to the shoulder). For a table top the ray is
horizontal; for a wall it runs along the wall (the preferred direction's component along it),
and straight at the wall it is s_p itself (the point closest to the shoulder).
"""

from __future__ import annotations

import enum
import logging
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import (
    ParameterError,
    require_finite,
    require_non_negative,
    require_positive,
)
from coexistence.manipulation.command import HandCommand, vector3
from coexistence.manipulation.force_limit import ForceLimiter, ForceLimitParameters
from coexistence.manipulation.hand_motion import HandMotion, HandMotionParameters, check_scale
from coexistence.safety.inputs import ContactSurface

FloatArray = NDArray[np.float64]
_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SurfaceRectangle:
    """A planar rectangle (m, world): ``centre`` (3,), orthonormal in-plane axes ``axes``
    (2, 3), ``half_size`` (a, b) along them, the unit ``normal`` (3,) of the side a hand comes
    from."""

    centre: FloatArray
    axes: FloatArray
    half_size: tuple[float, float]
    normal: FloatArray

    def to_world(self, xy: FloatArray) -> FloatArray:
        """The world point (3,) of plane coordinates ``xy`` (2,) (m)."""
        return self.centre + xy[0] * self.axes[0] + xy[1] * self.axes[1]


@dataclass(frozen=True)
class TableTop:
    """A horizontal table top (the top face of a box standing on the floor).

    Attributes:
        centre: (x, y) of the top's centre (m, world).
        size: (lx, ly) full side lengths (m), lx along the table's yawed x axis.
        height: height of the top above the floor (m, world z).
        yaw: the table's heading (rad, about world z).
    """

    centre: tuple[float, float]
    size: tuple[float, float]
    height: float
    yaw: float = 0.0

    def __post_init__(self) -> None:
        require_finite("table centre (m)", self.centre)
        if len(self.centre) != 2 or len(self.size) != 2:
            raise ParameterError(
                f"table centre and size must be (x, y) pairs, got {self.centre}, {self.size}"
            )
        for s in self.size:
            require_positive("table size (m)", s)
        require_positive("table height (m)", self.height)
        require_finite("table yaw (rad)", self.yaw)

    @property
    def rectangle(self) -> SurfaceRectangle:
        """The top face as a :class:`SurfaceRectangle`, normal up."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return SurfaceRectangle(
            centre=np.array([self.centre[0], self.centre[1], self.height]),
            axes=np.array([[c, s, 0.0], [-s, c, 0.0]]),
            half_size=(self.size[0] / 2.0, self.size[1] / 2.0),
            normal=np.array([0.0, 0.0, 1.0]),
        )


@dataclass(frozen=True)
class Wall:
    """A vertical wall face from ``start`` to ``end`` (x, y) (m, world), between the heights
    ``z_range`` (low, high) (m). Its normal is horizontal, to the left of start -> end (the
    side the robot is on): list the wall's ends counter-clockwise as seen from the robot."""

    start: tuple[float, float]
    end: tuple[float, float]
    z_range: tuple[float, float]

    def __post_init__(self) -> None:
        require_finite("wall ends (m)", (self.start, self.end))
        require_finite("wall z_range (m)", self.z_range)
        if math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1]) <= 0.0:
            raise ParameterError(f"wall start and end must differ, got {self.start}")
        if not 0.0 <= self.z_range[0] < self.z_range[1]:
            raise ParameterError(f"wall z_range must be 0 <= low < high (m), got {self.z_range}")

    @property
    def rectangle(self) -> SurfaceRectangle:
        """The face as a :class:`SurfaceRectangle`, normal to the left of start -> end."""
        dx, dy = self.end[0] - self.start[0], self.end[1] - self.start[1]
        length = math.hypot(dx, dy)
        along = np.array([dx / length, dy / length, 0.0])
        up = np.array([0.0, 0.0, 1.0])
        low, high = self.z_range
        return SurfaceRectangle(
            centre=np.array(
                [
                    (self.start[0] + self.end[0]) / 2.0,
                    (self.start[1] + self.end[1]) / 2.0,
                    (low + high) / 2.0,
                ]
            ),
            axes=np.array([along, up]),
            half_size=(length / 2.0, (high - low) / 2.0),
            normal=np.cross(up, along),
        )


KnownSurface = TableTop | Wall
"""A surface of the environment map where a support contact may be added."""


def _ray_entry(
    origin: FloatArray, direction: FloatArray, half: tuple[float, float], reach: float
) -> float | None:
    """The first lambda in [0, reach] where ``origin + lambda direction`` (2,) is in the box
    [-a, a] x [-b, b] (slab method); None if the ray misses it within ``reach``."""
    low, high = 0.0, reach
    for k in range(2):
        if abs(direction[k]) < 1e-12:
            if abs(origin[k]) > half[k]:
                return None
            continue
        t1 = (-half[k] - origin[k]) / direction[k]
        t2 = (half[k] - origin[k]) / direction[k]
        low, high = max(low, min(t1, t2)), min(high, max(t1, t2))
        if low > high:
            return None
    return low


def _clip_to_disc(
    a: FloatArray, b: FloatArray, radius: float
) -> tuple[FloatArray, FloatArray] | None:
    """The part of segment ``a b`` (2,) inside the disc of ``radius`` around 0; None if none."""
    d = b - a
    qa, qb, qc = float(d @ d), 2.0 * float(a @ d), float(a @ a) - radius * radius
    disc = qb * qb - 4.0 * qa * qc
    if qa == 0.0 or disc < 0.0:
        return None
    root = math.sqrt(disc)
    t0, t1 = max(0.0, (-qb - root) / (2.0 * qa)), min(1.0, (-qb + root) / (2.0 * qa))
    if t0 > t1:
        return None
    return a + t0 * d, a + t1 * d


def _closest_to_ray(
    origin: FloatArray, direction: FloatArray, half: tuple[float, float], radius: float
) -> FloatArray | None:
    """The point of C = box [-a, a] x [-b, b] intersected with the disc of ``radius`` around
    ``origin`` (plane coordinates, (2,)) closest to the ray from ``origin`` along the unit
    ``direction``; among equally close points the one closest to ``origin``. None if C is
    empty. Exact: the first entry of the ray if it meets C, else the best of C's vertices and
    of the feet of the perpendiculars from ``origin`` on C's straight edges (the distance
    between a ray and a segment it misses is attained at one of these)."""
    entry = _ray_entry(origin, direction, half, radius)
    if entry is not None:
        return origin + entry * direction
    a, b = half
    corners = [np.array(c) - origin for c in ((-a, -b), (a, -b), (a, b), (-a, b))]
    candidates: list[FloatArray] = []
    for k in range(4):
        clipped = _clip_to_disc(corners[k], corners[(k + 1) % 4], radius)
        if clipped is None:
            continue
        p, q = clipped
        candidates += [p, q]
        edge = q - p
        length2 = float(edge @ edge)
        if length2 > 0.0:
            t = min(1.0, max(0.0, -float(p @ edge) / length2))
            candidates.append(p + t * edge)
    if not candidates:
        return None  # (a disc inside the box contains the origin: the ray met C above)

    def key(p: FloatArray) -> tuple[float, float]:
        along = float(p @ direction)
        lateral = (
            float(np.linalg.norm(p))
            if along <= 0.0
            else abs(float(p[0] * direction[1] - p[1] * direction[0]))
        )
        return round(lateral, 9), float(np.linalg.norm(p))

    return origin + min(candidates, key=key)


def reachable_contact_point(
    surface: KnownSurface,
    shoulder_position: ArrayLike,
    reach: float,
    preferred_direction: ArrayLike,
    *,
    margin: float = 0.02,
) -> FloatArray | None:
    """The contact point (3,) (m, world) of ``surface`` within ``reach`` (m) of the shoulder
    ``shoulder_position`` (3,) (m, world), closest to the shoulder along
    ``preferred_direction`` (2,) (world xy; normalised; zero: no preference, the point
    closest to the shoulder), at least ``margin`` (m) inside the surface's edges (module
    docstring). None if no such point exists (out of reach, or the shoulder is not on the
    normal's side of the surface)."""
    s = vector3("reachable_contact_point", "shoulder_position", shoulder_position)
    require_positive("reach (m)", reach)
    require_non_negative("margin (m)", margin)
    u = np.array(preferred_direction, dtype=float)
    if u.shape != (2,) or not np.isfinite(u).all():
        raise ParameterError(f"preferred_direction must be a finite (2,) vector, got {u!r}")
    rect = surface.rectangle
    rel = s - rect.centre
    height = float(rect.normal @ rel)
    if not 0.0 < height <= reach:
        return None
    radius = math.sqrt(reach * reach - height * height)
    half = (rect.half_size[0] - margin, rect.half_size[1] - margin)
    if half[0] < 0.0 or half[1] < 0.0:
        return None
    origin = rect.axes @ rel  # the shoulder's projection, plane coordinates (2,)
    u_plane = rect.axes @ np.array([u[0], u[1], 0.0])
    norm = float(np.linalg.norm(u_plane))
    if norm < 1e-9:  # no in-plane preference: the point closest to the shoulder
        closest = np.clip(origin, [-half[0], -half[1]], [half[0], half[1]])
        if float(np.linalg.norm(closest - origin)) > radius:
            return None
        return rect.to_world(closest)
    point = _closest_to_ray(origin, u_plane / norm, half, radius)
    return None if point is None else rect.to_world(point)


def contact_surface(surface: KnownSurface, point: ArrayLike) -> ContactSurface:
    """The supervisor's :class:`~coexistence.safety.inputs.ContactSurface` (f_cs) of a contact
    ``point`` (3,) (m, world) on ``surface``."""
    p = vector3("contact_surface", "point", point)
    n = surface.rectangle.normal
    return ContactSurface(
        (float(p[0]), float(p[1]), float(p[2])), (float(n[0]), float(n[1]), float(n[2]))
    )


class ContactPhase(enum.Enum):
    """Phases of :class:`ContactReach` (module docstring)."""

    APPROACH = "approach"
    DESCEND = "descend"
    PRESS = "press"
    HOLD = "hold"


@dataclass(frozen=True)
class ContactReachParameters:
    """Parameters of :class:`ContactReach` (distances along the surface normal, m).

    Attributes:
        approach: speed and acceleration limits of the approach (m/s, m/s^2).
        descend_speed: speed limit of the descent (m/s).
        hand_offset: distance from the hand site to the hand's contact face when it touches
            (m): the hand site touches at ``point + hand_offset n``.
        approach_height: the approach ends this far above the touching pose (m).
        press_start: the descent ends (and pressing begins) this far above it (m).
        force: the force limiter of PRESS and HOLD (its ``desired_force`` is the holding force;
            in free space it presses at min(``max_speed``, ``admittance_gain`` F_des)).
        contact_force: the normal force (N) above which the hand is in contact, below the
            desired force.
        contact_periods: N, consecutive periods in contact to establish the contact (and out
            of contact to lose it).
    """

    approach: HandMotionParameters = field(
        default_factory=lambda: HandMotionParameters(max_speed=0.3, max_acceleration=2.0)
    )
    descend_speed: float = 0.1
    hand_offset: float = 0.0
    approach_height: float = 0.04
    press_start: float = 0.01
    force: ForceLimitParameters = field(default_factory=ForceLimitParameters)
    contact_force: float = 1.0
    contact_periods: int = 3

    def __post_init__(self) -> None:
        require_positive("descend_speed (m/s)", self.descend_speed)
        require_finite("hand_offset (m)", self.hand_offset)
        require_non_negative("press_start (m)", self.press_start)
        if not self.approach_height >= self.press_start:
            raise ParameterError(
                f"approach_height {self.approach_height} m must be >= press_start "
                f"{self.press_start} m"
            )
        require_positive("contact_force (N)", self.contact_force)
        if self.contact_force >= self.force.desired_force:
            raise ParameterError(
                f"contact_force {self.contact_force} N must be below the desired force "
                f"{self.force.desired_force} N, or the contact is never established"
            )
        if not (isinstance(self.contact_periods, int) and self.contact_periods >= 1):
            raise ParameterError(
                f"contact_periods must be an integer >= 1, got {self.contact_periods!r}"
            )


class ContactReach:
    """The hand generator of add contact (module docstring). Mutable.

    Args:
        point: the contact point (3,) (m, world or frame of the plan), e.g. from
            :func:`reachable_contact_point`.
        normal: the surface's unit normal there (3,).
        start: the hand target now (3,) (m), at rest.
        params: the generator's parameters.
        via: waypoints (k, 3) (m) of the approach before the point above the contact, e.g.
            around the surface's edge from a hand hanging beside the body (NAO: its hand cannot
            rise straight up beside the hip, closer to the shoulder than its folded arm).
            None: lift along the normal to the approach height first if the hand is below it.
    """

    def __init__(
        self,
        point: ArrayLike,
        normal: ArrayLike,
        start: ArrayLike,
        params: ContactReachParameters | None = None,
        *,
        via: ArrayLike | None = None,
    ) -> None:
        self.params = p = params or ContactReachParameters()
        n = np.array(vector3("ContactReach", "normal", normal))
        length = float(np.linalg.norm(n))
        if abs(length - 1.0) > 1e-6:
            raise ParameterError(f"ContactReach.normal must be a unit vector, got {normal!r}")
        self.normal = n / length
        self.point = vector3("ContactReach", "point", point)
        self.touch = self.point + p.hand_offset * self.normal
        """The hand-site position touching the surface (3,) (m)."""
        start = np.array(vector3("ContactReach", "start", start))
        above = self.touch + p.approach_height * self.normal
        waypoints = [above]
        rise = p.approach_height - float((start - self.touch) @ self.normal)
        if via is not None:
            points = np.array(via, dtype=float)
            if points.ndim != 2 or points.shape[1] != 3:
                raise ParameterError(f"ContactReach.via must have shape (k, 3), got {points.shape}")
            waypoints = [*points, above]
        elif rise > p.approach.arrival_tolerance:  # lift along the normal first
            waypoints.insert(0, start + rise * self.normal)
        self._motion = HandMotion(waypoints, p.approach, cyclic=False, start=start)
        self._limiter = ForceLimiter(p.force)
        self._base = start
        self._target = start
        self._count = 0
        self.phase = ContactPhase.APPROACH

    @property
    def established(self) -> bool:
        """The contact is established (phase HOLD)."""
        return self.phase is ContactPhase.HOLD

    def step(
        self, t: float, dt: float, measured_force: float, *, scale: float = 1.0
    ) -> HandCommand:
        """Advance over ``[t, t + dt]`` (s) with the hand's measured normal force (N, >= 0) and
        the velocity/force scale (sec. 6.3) in [0, 1]; returns the hand target for ``t + dt``.

        Order: an early contact (force above the threshold during APPROACH or DESCEND) starts
        PRESS where the hand is; APPROACH -> DESCEND -> PRESS when each motion ends; PRESS ->
        HOLD after N periods in contact, HOLD -> PRESS after N periods out of contact.
        """
        require_positive("dt (s)", dt)
        check_scale(scale)
        p = self.params
        force = float(measured_force)
        if not (math.isfinite(force) and force >= 0.0):
            raise ParameterError(f"measured force must be finite and >= 0 N, got {force!r}")
        touching = force > p.contact_force
        previous = self._target
        if self.phase in (ContactPhase.APPROACH, ContactPhase.DESCEND) and touching:
            self._start_press(t)
        if self.phase is ContactPhase.APPROACH:
            self._target = self._motion.step(t, dt, scale).target
            if self._motion.finished:
                self._enter(ContactPhase.DESCEND, t)
                descend = HandMotionParameters(
                    max_speed=p.descend_speed,
                    max_acceleration=p.approach.max_acceleration,
                    arrival_tolerance=p.approach.arrival_tolerance,
                )
                end = self.touch + p.press_start * self.normal
                self._motion = HandMotion([end], descend, cyclic=False, start=self._target)
        elif self.phase is ContactPhase.DESCEND:
            self._target = self._motion.step(t, dt, scale).target
            if self._motion.finished:
                self._start_press(t)
        else:
            offset = self._limiter.step(force, scale, dt)
            self._target = self._base + offset * self.normal
            if self.phase is ContactPhase.PRESS:
                self._count = self._count + 1 if touching else 0
                if self._count >= p.contact_periods:
                    self._enter(ContactPhase.HOLD, t)
            else:
                self._count = self._count + 1 if not touching else 0
                if self._count >= p.contact_periods:
                    self._enter(ContactPhase.PRESS, t)
        return HandCommand(
            self._target.copy(),
            (self._target - previous) / dt,
            0,
            established=self.established,
        )

    def _enter(self, phase: ContactPhase, t: float) -> None:
        _log.debug("add contact: %s -> %s at t = %.2f s", self.phase.value, phase.value, t)
        self.phase = phase
        self._count = 0

    def _start_press(self, t: float) -> None:
        """PRESS from where the target is, with a fresh limiter."""
        self._enter(ContactPhase.PRESS, t)
        self._base = self._target.copy()
        self._limiter = ForceLimiter(self.params.force)
