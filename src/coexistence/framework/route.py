"""Goal reaching's route around people standing in the way (issue #15, docs/evasion.md).

A person standing still between the robot and its goal must be passed outside their stop
area, where d_uo > d_stop (sec. 4.2): a centre distance above the robot's and the person's
radii plus d_stop. A local law (footstep adaptation's tangent theta_avo, eq. 5.13, and goal
reaching's detour) passes them along the edge of that area, where the CoM's sideways sway
starts and releases E1 in turn, and walks into the gap of a pair it cannot pass. So the route
is planned over the whole area instead: each standing person is a keep-out disc (the stop
area plus a margin), and the route is the shortest path from the robot to its goal outside
every disc, on the visibility graph (Lozano-Perez & Wesley 1979) of the discs' circumscribed
regular polygons (their edges stay outside the discs) and of a node in front of each candidate
end of the route, searched with Dijkstra's algorithm. A gap narrower than about a twentieth
of a disc's radius between two discs may be missed (no corner sees into it): the discs hold
the robot's margin already.

A goal inside a keep-out disc is *blocked*: the route ends at the free point nearest to it
(on the boundary of the union of the discs), where the robot stops and waits until the person
leaves. A robot already inside a disc (it came closer before the person stood still, or
the person stepped close) first walks straight out of it, radially; where that exit lies
inside another disc, it plans with the discs shrunk to its own distance, so that its route
leads out or along them, never deeper in.

A goal on or next to an obstacle (in the robot's map, mapped after it held an E1 stop, or
the perceived closest point of an inanimate unmapped one) is blocked as well: footstep
adaptation keeps every sole lambda from the obstacle, so the robot cannot stand there, and
goal reaching would circle it for good. The robot's target is then the point nearest to the
goal, on the line back to where the robot was when the goal was first found blocked, where
it can stand clear of every such obstacle (:func:`standing_point`); it stops there and
reports the goal blocked.

All points are (2,) arrays in the world frame (m).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.sparse import csr_array
from scipy.sparse.csgraph import dijkstra

from coexistence.errors import require_positive
from coexistence.perception.person_velocity import PersonEstimate
from coexistence.safety.inputs import UnexpectedObject
from coexistence.world.shapes import Shape

FloatArray = NDArray[np.float64]

#: Relative tolerance of the visibility test: a segment may touch a disc's boundary.
_TOUCH = 1e-9

#: Polygon vertices and substitute goals lie this much (relative) outside their disc.
_OUTSIDE = 1e-6

#: The step (m) of :func:`standing_point`'s search back from a goal an obstacle blocks.
_STEP = 0.01


@dataclass(frozen=True)
class RouteParameters:
    """How goal reaching plans around standing people (SI units).

    Attributes:
        margin: the keep-out disc's radius beyond the stop area (m): the CoM's sideways sway,
            the perception noise and the footstep adaptation's push, > 0.
        standing_speed: people whose perceived speed is below this are planned around (m/s);
            faster ones are left to evasion and velocity scaling, > 0.
        sides: the vertices of each disc's circumscribed polygon, >= 3.
    """

    margin: float = 0.1
    standing_speed: float = 0.1
    sides: int = 16

    def __post_init__(self) -> None:
        require_positive("margin", self.margin)
        require_positive("standing_speed", self.standing_speed)
        require_positive("sides - 2", self.sides - 2)


@dataclass(frozen=True)
class KeepOut:
    """A disc the route stays out of: ``centre`` (2,) (m, world), ``radius`` (m)."""

    centre: FloatArray
    radius: float


@dataclass(frozen=True)
class Route:
    """A route from the robot to its goal.

    Attributes:
        waypoints: the corners of the route after the robot's position, the last one being
            ``target``, shape (n, 2), n >= 1 (m, world).
        target: the goal, or the free point nearest to it when ``blocked`` (m, world), (2,).
        blocked: the goal lies inside a keep-out disc.
    """

    waypoints: FloatArray
    target: FloatArray
    blocked: bool

    def lookahead(self, start: ArrayLike, distance: float) -> FloatArray:
        """The point ``distance`` (m) along the route from ``start`` (m, world), the target
        when the route is shorter (pure pursuit: a corner a few centimetres away does not
        swing the aim as the CoM sways)."""
        points = np.vstack([np.asarray(start, dtype=float)[:2], self.waypoints])
        left = distance
        for a, b in itertools.pairwise(points):
            length = math.hypot(*(b - a))
            if length >= left:
                return a + (b - a) * (left / length)
            left -= length
        return self.target


def standing_point(
    goal: ArrayLike, start: ArrayLike, shapes: Sequence[Shape], clearance: float
) -> FloatArray | None:
    """The point nearest to ``goal`` on the segment from it to ``start`` (m, world) whose
    distance to every shape is at least ``clearance`` (m), in steps of 1 cm; ``start`` when
    no other point is (the robot stays); None when the goal itself is that far from them."""
    g = np.asarray(goal, dtype=float)[:2]
    if not shapes or min(float(o.distance(g)) for o in shapes) >= clearance:
        return None
    back = np.asarray(start, dtype=float)[:2] - g
    length = math.hypot(*back)
    for k in range(1, math.ceil(length / _STEP) + 1):
        point = g + back * min(1.0, k * _STEP / length)
        if min(float(o.distance(point)) for o in shapes) >= clearance:
            return point
    return g + back


def keep_outs(
    objects: Sequence[UnexpectedObject],
    robot: ArrayLike,
    d_stop: float,
    params: RouteParameters,
) -> tuple[KeepOut, ...]:
    """The keep-out discs of the people (objects perception does not mark ``static``) whose
    reported speed is below ``standing_speed``, seen from the robot's CoM ``robot`` (m,
    world): about the centre perception reports, of radius the robot's and the person's radii
    (the centre distance less d_uo) plus ``d_stop`` plus ``margin`` (m). Without person
    tracking; with it, :func:`tracked_keep_outs`."""
    p = np.asarray(robot, dtype=float)[:2]
    discs = []
    for o in objects:
        if o.static or math.hypot(o.velocity[0], o.velocity[1]) >= params.standing_speed:
            continue
        centre = np.array(o.position[:2], dtype=float)
        radii = max(0.0, math.hypot(*(centre - p)) - o.distance)
        discs.append(_keep_out(centre, radii, d_stop, params))
    return tuple(discs)


def tracked_keep_outs(
    estimates: Sequence[PersonEstimate], d_stop: float, params: RouteParameters
) -> tuple[KeepOut, ...]:
    """The keep-out discs of the tracked people (tracks not marked ``static``) whose
    least-squares velocity over the last ``approach_window`` (``PersonEstimate.
    mean_velocity``, from the perceived positions with their noise and latency) is below
    ``standing_speed``: about the estimated centre, of radius ``contact_radius`` plus
    ``d_stop`` plus ``margin`` (m). A track with fewer than 3 samples has no such velocity
    yet and is not planned around."""
    return tuple(
        _keep_out(np.array(e.position, dtype=float), e.contact_radius, d_stop, params)
        for e in estimates
        if not e.static
        and math.isfinite(e.mean_velocity_std)
        and math.hypot(e.mean_velocity[0], e.mean_velocity[1]) < params.standing_speed
    )


def _keep_out(centre: FloatArray, radii: float, d_stop: float, params: RouteParameters) -> KeepOut:
    """The keep-out disc about ``centre`` of a person whose radius plus the robot's is
    ``radii`` (m): their stop area plus the route's margin."""
    return KeepOut(centre, radii + d_stop + params.margin)


def plan_route(
    start: ArrayLike, goal: ArrayLike, discs: Sequence[KeepOut], *, sides: int = 16
) -> Route | None:
    """The shortest route from ``start`` to ``goal`` (m, world) outside ``discs`` (see the
    module docstring). A goal inside a disc, or enclosed where no route reaches it, is
    blocked: the route ends at the reachable free point nearest to it (a projection of the
    goal on a disc holding it, a crossing of such a disc's circle with another, or else a
    polygon corner); None when no point is reachable at all (the robot enclosed)."""
    p = np.asarray(start, dtype=float)[:2]
    g = np.asarray(goal, dtype=float)[:2]
    if not discs:
        return Route(g[None, :].copy(), g.copy(), blocked=False)
    centres = np.array([d.centre for d in discs], dtype=float)
    radii = np.array([d.radius for d in discs], dtype=float)
    exit_point = _exit(p, g, centres, radii)
    if exit_point is not None:  # inside a disc: straight out first, then the route
        rest = plan_route(exit_point, g, discs, sides=sides)
        if rest is not None:
            return Route(np.vstack([exit_point, rest.waypoints]), rest.target, rest.blocked)
    radii = np.minimum(radii, np.hypot(*(centres - p).T) * (1.0 - 1e-3))
    targets = _free_points(g, p, centres, radii)
    angles = 2.0 * math.pi * np.arange(sides) / sides
    unit = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    scale = (1.0 + _OUTSIDE) / math.cos(math.pi / sides)
    corners = (centres[:, None, :] + scale * radii[:, None, None] * unit[None]).reshape(-1, 2)
    corners = np.vstack([corners, _approaches(targets, centres, radii)])
    corners = corners[_outside(corners, centres, radii)]
    nodes = np.vstack([p[None], targets, corners])
    cost = _visibility(nodes, centres, radii)
    graph = csr_array(np.where(np.isfinite(cost), cost, 0.0))
    distance, previous = dijkstra(graph, indices=0, return_predecessors=True)
    reachable = np.flatnonzero(np.isfinite(distance[1:])) + 1
    if not len(reachable):
        return None
    # the first reachable of the targets (ordered nearest to the goal first), else a corner
    in_targets = reachable[reachable <= len(targets)]
    if len(in_targets):
        end = int(in_targets[0])
    else:
        end = int(reachable[np.argmin(np.hypot(*(nodes[reachable] - g).T))])
    path = [end]
    while path[-1] != 0:
        path.append(int(previous[path[-1]]))
    target = nodes[end]
    blocked = bool(np.hypot(*(target - g)) > 0.0)
    return Route(nodes[path[-2::-1]], target.copy(), blocked)


def _exit(
    start: FloatArray, goal: FloatArray, centres: FloatArray, radii: FloatArray
) -> FloatArray | None:
    """For a start inside discs: its radial projection (pushed out by 1e-3 of the radius) on
    the boundary of one of them that lies outside all of them, the nearest first (from a
    centre, towards the goal); None when the start is outside every disc or no such point
    exists (the route is then planned with the discs shrunk to the start's distance)."""
    away = start - centres
    distance = np.hypot(away[:, 0], away[:, 1])
    holding = np.flatnonzero(distance < radii)
    if not len(holding):
        return None
    candidates = []
    for i in holding[np.argsort(radii[holding] - distance[holding])]:
        direction = away[i] if distance[i] > 0.0 else goal - centres[i]
        norm = math.hypot(*direction)
        if norm == 0.0:
            continue
        candidates.append(centres[i] + radii[i] * (1.0 + 1e-3) * direction / norm)
    for point in candidates:
        if _outside(point[None], centres, radii)[0]:
            return point
    return None


def _outside(points: FloatArray, centres: FloatArray, radii: FloatArray) -> NDArray[np.bool_]:
    """Which ``points`` (n, 2) lie outside (or on) every disc."""
    d = np.hypot(*(points[:, None, :] - centres[None]).transpose(2, 0, 1))
    return np.all(d >= radii[None] * (1.0 - _TOUCH), axis=1)


def _free_points(
    goal: FloatArray, start: FloatArray, centres: FloatArray, radii: FloatArray
) -> FloatArray:
    """The candidate ends of the route (m, 2), nearest to the goal first: the goal itself
    when it is outside every disc; else the points outside all of them among the goal's
    radial projections on the discs holding it and the crossings of those discs' circles
    with every other circle (the nearest point of the union's boundary is one of them)."""
    if _outside(goal[None], centres, radii)[0]:
        return goal[None].copy()
    holding = np.flatnonzero(np.hypot(*(goal - centres).T) < radii)
    candidates = []
    for i in holding:
        away = goal - centres[i]
        norm = math.hypot(*away)
        if norm == 0.0:  # the goal at the person's centre: step out towards the robot
            away, norm = start - centres[i], max(math.hypot(*(start - centres[i])), 1e-12)
        candidates.append(centres[i] + radii[i] * (1.0 + _OUTSIDE) * away / norm)
    for i in holding:
        for j in range(len(centres)):
            if j != i and not (j in holding and j < i):  # each pair once
                candidates += _crossings(centres[i], radii[i], centres[j], radii[j])
    points = np.array(candidates).reshape(-1, 2)
    points = points[_outside(points, centres, radii)]
    return points[np.argsort(np.hypot(*(points - goal).T), kind="stable")]


def _approaches(targets: FloatArray, centres: FloatArray, radii: FloatArray) -> FloatArray:
    """A node in front of each target on a disc's boundary (m, (n, 2)): 0.1 of the smallest
    radius out along the sum of the outward normals of the circles through it. A crossing of
    two circles is a corner of the free region that the polygon corners may not see (their
    chords dip into the discs), this node does."""
    if not len(targets):
        return targets
    offset = targets[:, None, :] - centres[None]  # (n, k, 2)
    distance = np.hypot(offset[..., 0], offset[..., 1])
    on = np.abs(distance - radii[None]) <= 1e-4 * radii[None]
    normal = np.sum(
        np.where(on[..., None], offset / np.maximum(distance, 1e-12)[..., None], 0.0), 1
    )
    norm = np.hypot(normal[:, 0], normal[:, 1])
    keep = norm > 1e-9
    return targets[keep] + 0.1 * float(np.min(radii)) * normal[keep] / norm[keep, None]


def _crossings(c1: FloatArray, r1: float, c2: FloatArray, r2: float) -> list[FloatArray]:
    """The crossing points of two circles, pushed out of both by :data:`_OUTSIDE`."""
    r1, r2 = r1 * (1.0 + _OUTSIDE), r2 * (1.0 + _OUTSIDE)
    d = math.hypot(*(c2 - c1))
    if d == 0.0 or d > r1 + r2 or d < abs(r1 - r2):
        return []
    along = (d * d + r1 * r1 - r2 * r2) / (2.0 * d)
    across = math.sqrt(max(0.0, r1 * r1 - along * along))
    u = (c2 - c1) / d
    n = np.array([-u[1], u[0]])
    base = c1 + along * u
    return [base + across * n, base - across * n]


def _visibility(nodes: FloatArray, centres: FloatArray, radii: FloatArray) -> FloatArray:
    """Edge lengths (n, n) (m) between nodes whose segment stays outside every disc, inf
    where it enters one."""
    n = len(nodes)
    i, j = np.triu_indices(n, k=1)
    a, b = nodes[i], nodes[j]
    ab = b - a
    length2 = np.einsum("pk,pk->p", ab, ab)
    ac = centres[None] - a[:, None, :]
    u = np.clip(np.einsum("pkd,pd->pk", ac, ab) / np.maximum(length2, 1e-18)[:, None], 0.0, 1.0)
    closest = a[:, None, :] + u[..., None] * ab[:, None, :]
    gap = np.hypot(*(closest - centres[None]).transpose(2, 0, 1))
    clear = np.all(gap >= radii[None] * (1.0 - _TOUCH), axis=1)
    cost = np.full((n, n), np.inf)
    cost[i[clear], j[clear]] = np.sqrt(length2[clear])
    cost[j[clear], i[clear]] = np.sqrt(length2[clear])
    return cost


__all__ = [
    "KeepOut",
    "Route",
    "RouteParameters",
    "keep_outs",
    "plan_route",
    "standing_point",
    "tracked_keep_outs",
]
