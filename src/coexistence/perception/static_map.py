"""Static unexpected objects that stopped the robot become mapped obstacles (issue #15).

The E1 stop (d_uo < d_stop) is released by the thesis rule only when d_uo > d_stop. A static
unmapped object that the robot came too close to never moves away: E1 would hold forever. The
thesis' footstep adaptation "adds to the current map the unexpected objects" (sec. 4.3.1); so
does this map, for the objects that stopped the robot: while the robot stands in an E1 stop,
every tracked object within d_stop (plus ``release_margin``) that has stood still for
``static_time`` (estimated speed below ``static_speed``) and never moved faster than
``max_object_speed`` since its track's velocity was known (people walk faster than a sliding
closest point of an obstacle) is mapped as a small disc at its position. Mapped objects are
no longer unexpected: they leave d_uo and
the objects given to the supervisor (so E1 releases once nothing *unexpected* is within
d_stop) and join the map the footstep adaptation plans around.

Limitation: a person who came slower than ``max_object_speed`` and then stands still within
d_stop of a stopped robot for ``static_time`` is mapped like an object (the robot then walks
around it with the footstep adaptation's clearance).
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
    """

    static_speed: float = 0.03
    static_time: float = 1.0
    max_object_speed: float = 0.2
    match_radius: float = 0.05
    disc_radius: float = 0.1
    release_margin: float = 0.1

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
        self._still_since: dict[int, float] = {}

    @property
    def points(self) -> tuple[FloatArray, ...]:
        """Mapped points (m, world), each shape (2,)."""
        return tuple(self._points)

    @property
    def shapes(self) -> tuple[Disc, ...]:
        """The mapped objects as discs (world)."""
        return tuple(Disc(p, self.params.disc_radius) for p in self._points)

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
                added += 1
        return added

    def _matches(self, position: FloatArray) -> bool:
        r = self.params.match_radius
        return any(float(np.hypot(*(q - position))) <= r for q in self._points)

    def unexpected(
        self, objects: Sequence[UnexpectedObject], sensing_range: float
    ) -> tuple[tuple[UnexpectedObject, ...], float]:
        """The objects not mapped here, and their d_uo (m; ``sensing_range`` if none)."""
        if not self._points:
            d = min((o.distance for o in objects), default=sensing_range)
            return tuple(objects), d
        kept = tuple(o for o in objects if not self._matches(np.array(o.position[:2], dtype=float)))
        return kept, min((o.distance for o in kept), default=sensing_range)
