"""Static unexpected objects that stopped the robot become mapped obstacles (issue #15).

The E1 stop (d_uo < d_stop) is released by the thesis rule only when d_uo > d_stop. A static
unmapped object that the robot came too close to never moves away: E1 would hold forever. The
thesis' footstep adaptation "adds to the current map the unexpected objects" (sec. 4.3.1); so
does this map, for the objects that stopped the robot. Objects that perception marks
``static`` (inanimate, e.g. the unmapped obstacles of the simulated scene) are mapped at once
when they hold the E1 stop of a robot at standstill (:meth:`StaticObjectMap.update_inanimate`);
this needs no person tracking. Mapped objects are no longer unexpected: they leave d_uo and the
objects given to the supervisor (so E1 releases once nothing *unexpected* is within d_stop)
and join the map the footstep adaptation plans around.

An object perception does not mark ``static`` may be a person, and a person standing within
d_stop holds E1 until they step away (the robot waits: with the human speed of ISO/TS 15066,
1.6 m/s, no motion of the robot keeps the protective separation there). For a perception that
cannot tell people from things, ``map_unclassified`` also maps such an object once its track
stood still (estimated speed below ``static_speed``) for ``static_time`` within d_stop (plus
``release_margin``) of the stopped robot and never moved faster than ``max_object_speed``
(:meth:`StaticObjectMap.update`). It is off by default: with it, a person standing next to
the stopped robot was mapped like a pillar, E1 released, and the robot walked on past them at
footstep-adaptation clearance (to 0.08 m of d_uo, in 5 of 80 random placements of one person
0.45-2.5 m from the start), where the protective separation stopped it again every 1.2 s.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import require_non_negative, require_positive
from coexistence.perception.person_velocity import PersonEstimate
from coexistence.safety.inputs import UnexpectedObject
from coexistence.world.shapes import Disc

FloatArray = NDArray[np.float64]

#: Radius (m) of the disc mapped at a surface point of an inanimate object: the point itself
#: (footstep adaptation's lambda + rho keeps the soles off it); a larger disc would put the
#: stopped robot's feet inside the half-planes of eq. 5.14 at once.
SURFACE_POINT_RADIUS = 0.01


@dataclass(frozen=True)
class StaticMapParameters:
    """When an object counts as static (module docstring; m, s, m/s).

    Attributes:
        static_speed: estimated speeds below this are standing still (m/s), > 0.
        static_time: it must stand still this long (s), >= 0.
        max_object_speed: a track ever faster than this is a person, never mapped (m/s), > 0.
        match_radius: an observation this close to a mapped point is that point (m), > 0.
        disc_radius: radius of the mapped disc (m), >= 0.
        release_margin: objects within d_stop plus this (m) are mapped: the supervisor
            releases E1 only above d_stop plus its hysteresis, >= 0 (keep it above that).
        map_unclassified: also map the tracked objects perception does not mark ``static``
            once they stand still (module docstring; off: only inanimate objects are mapped).
    """

    static_speed: float = 0.03
    static_time: float = 1.0
    max_object_speed: float = 0.2
    match_radius: float = 0.05
    disc_radius: float = 0.1
    release_margin: float = 0.1
    map_unclassified: bool = False

    def __post_init__(self) -> None:
        require_positive("static_speed (m/s)", self.static_speed)
        require_non_negative("static_time (s)", self.static_time)
        require_positive("max_object_speed (m/s)", self.max_object_speed)
        require_positive("match_radius (m)", self.match_radius)
        require_non_negative("disc_radius (m)", self.disc_radius)
        require_non_negative("release_margin (m)", self.release_margin)


class StaticObjectMap:
    """The objects mapped so far (mutable)."""

    def __init__(self, params: StaticMapParameters) -> None:
        self.params = params
        self._points: list[FloatArray] = []
        self._radii: list[float] = []
        self._still_since: dict[int, float] = {}

    @property
    def points(self) -> tuple[FloatArray, ...]:
        """Mapped points (m, world), each shape (2,)."""
        return tuple(self._points)

    @property
    def shapes(self) -> tuple[Disc, ...]:
        """The mapped objects as discs (world): ``disc_radius`` for a tracked object,
        :data:`SURFACE_POINT_RADIUS` for a point of an inanimate one's surface."""
        return tuple(Disc(p, r) for p, r in zip(self._points, self._radii, strict=True))

    def update(
        self,
        t: float,
        estimates: Sequence[PersonEstimate],
        robot_xy: FloatArray,
        *,
        stopped_by_e1: bool,
        d_stop: float,
    ) -> int:
        """Map the static objects that hold the robot's E1 stop at time ``t`` (s); returns how
        many were mapped now."""
        p = self.params
        alive = {e.track_id for e in estimates}
        self._still_since = {k: v for k, v in self._still_since.items() if k in alive}
        added = 0
        for e in estimates:
            if e.speed >= p.static_speed:
                self._still_since.pop(e.track_id, None)
                continue
            since = self._still_since.setdefault(e.track_id, t)
            clearance = float(np.hypot(*(e.position - robot_xy[:2]))) - e.contact_radius
            if (
                stopped_by_e1
                and clearance < d_stop + p.release_margin
                and t - since >= p.static_time
                and e.max_speed < p.max_object_speed
                and not self._matches(e.position)
            ):
                self._points.append(np.array(e.position, dtype=float))
                self._radii.append(p.disc_radius)
                added += 1
        return added

    def update_inanimate(
        self, objects: Sequence[UnexpectedObject], *, stopped_by_e1: bool, d_stop: float
    ) -> int:
        """Map the objects perception marks ``static`` (inanimate) that hold the robot's E1
        stop: their clearance (``distance``, m) below d_stop plus ``release_margin``. They
        need no standing-still time (they cannot move); returns how many were mapped now."""
        if not stopped_by_e1:
            return 0
        added = 0
        for o in objects:
            if not o.static or o.distance >= d_stop + self.params.release_margin:
                continue
            point = np.array(o.position[:2], dtype=float)
            if not self._matches(point, self.params.disc_radius):
                self._points.append(point)
                self._radii.append(SURFACE_POINT_RADIUS)
                added += 1
        return added

    def _matches(self, position: FloatArray, radius: float | None = None) -> bool:
        r = self.params.match_radius if radius is None else max(radius, self.params.match_radius)
        return any(float(np.hypot(*(q - position))) <= r for q in self._points)

    def unexpected(
        self, objects: Sequence[UnexpectedObject], sensing_range: float
    ) -> tuple[tuple[UnexpectedObject, ...], float]:
        """The objects not mapped here, and their d_uo (m; ``sensing_range`` if none). A
        ``static`` object's closest point slides along its surface as the robot moves: it is
        mapped while it lies on a mapped disc (within ``disc_radius`` of its centre)."""
        if not self._points:
            d = min((o.distance for o in objects), default=sensing_range)
            return tuple(objects), d
        covered = self.params.disc_radius
        kept = tuple(
            o
            for o in objects
            if not self._matches(
                np.array(o.position[:2], dtype=float), covered if o.static else None
            )
        )
        return kept, min((o.distance for o in kept), default=sensing_range)
