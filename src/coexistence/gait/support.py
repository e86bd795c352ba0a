"""Support polygons and the ZMP balance margin (thesis sec. 3.2).

The support polygon is the sole rectangle of the support foot in single support and the convex
hull of both soles in double support. Polygons are arrays of vertices (m, world), shape (m, 2),
counter-clockwise.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.gait.footsteps import Footstep, GaitPhase
from coexistence.gait.timing import FootGeometry

FloatArray = NDArray[np.float64]

#: Edges shorter than this (m) are skipped by :func:`signed_distance`.
MIN_EDGE = 1e-12


def foot_rectangle(foot: Footstep, geometry: FootGeometry) -> FloatArray:
    """Corners of a sole rectangle (m, world), counter-clockwise, shape (4, 2)."""
    hx, hy = 0.5 * geometry.length, 0.5 * geometry.width
    local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    return foot.local_to_world(local)


def convex_hull(points: ArrayLike) -> FloatArray:
    """Convex hull (Andrew's monotone chain), counter-clockwise vertices, shape (m, 2)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    p = p[np.lexsort((p[:, 1], p[:, 0]))]  # by x, then y (as np.unique(axis=0), 10x faster)
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.any(p[1:] != p[:-1], axis=1)
    pts: list[tuple[float, float]] = [(float(x), float(y)) for x, y in p[keep]]
    if len(pts) <= 2:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for q in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], q) <= 0.0:
            lower.pop()
        lower.append(q)
    upper: list[tuple[float, float]] = []
    for q in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], q) <= 0.0:
            upper.pop()
        upper.append(q)
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def support_polygon(phase: GaitPhase, geometry: FootGeometry) -> FloatArray:
    """Support polygon of a gait phase (m, world), counter-clockwise, shape (m, 2)."""
    corners = np.vstack([foot_rectangle(f, geometry) for f in phase.support])
    return corners if len(phase.support) == 1 else convex_hull(corners)


def signed_distance(point: ArrayLike, polygon: ArrayLike) -> float:
    """Signed distance (m) from ``point`` (2,) to a convex CCW ``polygon`` (m, 2).

    Positive inside (the distance to the nearest edge), negative outside (minus the Euclidean
    distance to the polygon), zero on the boundary. Edges shorter than ``MIN_EDGE`` are
    ignored (they carry no direction); a polygon that is a single point gives minus the
    distance to it.
    """
    p = np.asarray(point, dtype=float)
    v = np.asarray(polygon, dtype=float)
    a, b = v, np.roll(v, -1, axis=0)
    edge = b - a
    length = np.linalg.norm(edge, axis=1)
    keep = length > MIN_EDGE
    if not np.any(keep):
        return -float(np.linalg.norm(p - v[0]))
    a, edge, length = a[keep], edge[keep], length[keep]
    inward = np.stack([-edge[:, 1], edge[:, 0]], axis=1) / length[:, None]
    halfplane = np.einsum("ij,ij->i", p - a, inward)
    if np.all(halfplane >= 0.0):
        return float(np.min(halfplane))
    u = np.clip(np.einsum("ij,ij->i", p - a, edge) / length**2, 0.0, 1.0)
    nearest = a + u[:, None] * edge
    return -float(np.min(np.linalg.norm(nearest - p, axis=1)))


def closest_point_on_polygon(point: ArrayLike, polygon: ArrayLike) -> FloatArray:
    """The point of a convex CCW ``polygon`` (m, 2) nearest to ``point`` (2,) (m)."""
    p = np.asarray(point, dtype=float)
    if signed_distance(p, polygon) >= 0.0:
        return p.copy()
    v = np.asarray(polygon, dtype=float)
    a, edge = v, np.roll(v, -1, axis=0) - v
    length2 = np.maximum(np.einsum("ij,ij->i", edge, edge), MIN_EDGE**2)
    u = np.clip(np.einsum("ij,ij->i", p - a, edge) / length2, 0.0, 1.0)
    nearest = a + u[:, None] * edge
    return nearest[int(np.argmin(np.linalg.norm(nearest - p, axis=1)))]
