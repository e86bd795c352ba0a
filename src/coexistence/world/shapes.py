"""Obstacle shapes in the plane (world frame, metres).

Every shape is a closed solid region with

- ``closest_point(p)``: the point of the region nearest to ``p`` (``p`` itself when inside),
- ``distance(p)``: the Euclidean distance from ``p`` to the region (0 inside),
- ``distance_to_polygon(vertices)``: the distance from the region to a simple polygon (0 when
  they overlap), used for foot soles (:func:`coexistence.gait.support.foot_rectangle`);
- ``moved(motion)``: the shape under a rigid motion of the plane, e.g. a world shape in the
  frame of a walking plan (:meth:`coexistence.world.frames.PlanFrame.to_plan`).

Points are arrays of shape (2,) or (n, 2); the queries are vectorised over n and return shape
() or (n,) accordingly. Shapes are frozen and validated on construction.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError, require_finite, require_non_negative

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

_EPS = 1e-12


@runtime_checkable
class Shape(Protocol):
    """A solid planar region (see the module docstring)."""

    def closest_point(self, points: ArrayLike) -> FloatArray: ...

    def distance(self, points: ArrayLike) -> FloatArray: ...

    def distance_to_polygon(self, vertices: ArrayLike) -> float: ...

    def moved(self, motion: Callable[[FloatArray], FloatArray]) -> Shape: ...


def _points(points: ArrayLike) -> tuple[FloatArray, bool]:
    """Points as (n, 2) and whether the input was a single point (2,)."""
    p = np.asarray(points, dtype=float)
    if p.shape == (2,):
        return p[None, :], True
    if p.ndim != 2 or p.shape[1] != 2:
        raise ParameterError(f"points must have shape (2,) or (n, 2), got {p.shape}")
    return p, False


def _vector2(name: str, value: ArrayLike) -> FloatArray:
    v = np.array(value, dtype=float)
    if v.shape != (2,):
        raise ParameterError(f"{name} must have shape (2,), got {v.shape}")
    require_finite(name, v)
    v.setflags(write=False)
    return v


def _polygon_vertices(name: str, value: ArrayLike) -> FloatArray:
    v = np.array(value, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
        raise ParameterError(f"{name} must have shape (m, 2) with m >= 3, got {v.shape}")
    require_finite(name, v)
    return v


def signed_area(vertices: ArrayLike) -> float:
    """Signed area of a polygon (m^2): positive when counter-clockwise (shoelace formula)."""
    v = np.asarray(vertices, dtype=float)
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def closest_on_segments(points: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Closest points of segments [a_j, b_j] to points p_i: shape (n, m, 2) for p (n, 2),
    a, b (m, 2)."""
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    u = np.einsum("nmk,mk->nm", points[:, None, :] - a[None, :, :], ab)
    u = np.clip(u / np.maximum(length2, _EPS), 0.0, 1.0)
    return a[None, :, :] + u[..., None] * ab[None, :, :]


def points_in_polygon(points: FloatArray, vertices: FloatArray) -> BoolArray:
    """Crossing-number test of points (n, 2) against a simple polygon (m, 2): shape (n,).
    Points exactly on the boundary may go either way (callers also test the distance)."""
    a, b = vertices, np.roll(vertices, -1, axis=0)
    px, py = points[:, 0:1], points[:, 1:2]
    straddle = (a[:, 1] > py) != (b[:, 1] > py)
    dy = b[:, 1] - a[:, 1]
    safe_dy = np.where(dy == 0.0, 1.0, dy)
    x_cross = a[:, 0] + (py - a[:, 1]) * (b[:, 0] - a[:, 0]) / safe_dy
    crossings = np.count_nonzero(straddle & (px < x_cross), axis=1)
    return np.asarray(crossings % 2 == 1)


def _cross(o: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (
        b[..., 0] - o[..., 0]
    )


def segments_distance(a1: FloatArray, b1: FloatArray, a2: FloatArray, b2: FloatArray) -> FloatArray:
    """Distances between segments [a1_i, b1_i] (n) and [a2_j, b2_j] (m): shape (n, m), 0 where
    they intersect."""
    p1, q1 = a1[:, None, :], b1[:, None, :]
    p2, q2 = a2[None, :, :], b2[None, :, :]
    d1, d2 = _cross(p2, q2, p1), _cross(p2, q2, q1)
    d3, d4 = _cross(p1, q1, p2), _cross(p1, q1, q2)
    crossing = (d1 * d2 < 0.0) & (d3 * d4 < 0.0)
    ends = np.stack(
        [
            np.linalg.norm(closest_on_segments(a1, a2, b2) - a1[:, None, :], axis=-1),
            np.linalg.norm(closest_on_segments(b1, a2, b2) - b1[:, None, :], axis=-1),
            np.linalg.norm(closest_on_segments(a2, a1, b1) - a2[:, None, :], axis=-1).T,
            np.linalg.norm(closest_on_segments(b2, a1, b1) - b2[:, None, :], axis=-1).T,
        ]
    )
    return np.where(crossing, 0.0, ends.min(axis=0))


def polygon_edges(vertices: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Edge start and end points of a polygon (m, 2), each (m, 2)."""
    return vertices, np.roll(vertices, -1, axis=0)


def point_polygon_distance(points: FloatArray, vertices: FloatArray) -> FloatArray:
    """Distance (n,) from points (n, 2) to the solid polygon (m, 2), 0 inside."""
    a, b = polygon_edges(vertices)
    nearest = closest_on_segments(points, a, b)
    d = np.linalg.norm(nearest - points[:, None, :], axis=-1).min(axis=1)
    return np.where(points_in_polygon(points, vertices), 0.0, d)


def segment_polygon_distance(a: FloatArray, b: FloatArray, vertices: FloatArray) -> float:
    """Distance from the segment [a, b] (each (2,)) to the solid polygon (m, 2), 0 on overlap."""
    ends = np.stack([a, b])
    if np.any(points_in_polygon(ends, vertices)):
        return 0.0
    ea, eb = polygon_edges(vertices)
    return float(segments_distance(a[None, :], b[None, :], ea, eb).min())


def polygon_polygon_distance(first: FloatArray, second: FloatArray) -> float:
    """Distance between two solid simple polygons (m, 2) and (l, 2), 0 when they overlap."""
    if np.any(points_in_polygon(first, second)) or np.any(points_in_polygon(second, first)):
        return 0.0
    a1, b1 = polygon_edges(first)
    a2, b2 = polygon_edges(second)
    return float(segments_distance(a1, b1, a2, b2).min())


def _shape_result(values: FloatArray, single: bool) -> FloatArray:
    return values[0] if single else values


@dataclass(frozen=True)
class Disc:
    """A solid disc (e.g. a person's footprint).

    Attributes:
        center: centre (m, world), shape (2,).
        radius: radius (m), > 0.
    """

    center: FloatArray
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vector2("Disc.center (m)", self.center))
        if not self.radius > 0.0 or not np.isfinite(self.radius):
            raise ParameterError(f"Disc.radius must be a finite number > 0 m, got {self.radius}")

    def closest_point(self, points: ArrayLike) -> FloatArray:
        p, single = _points(points)
        offset = p - self.center
        norm = np.linalg.norm(offset, axis=1)
        scale = np.where(norm > self.radius, self.radius / np.maximum(norm, _EPS), 1.0)
        return _shape_result(self.center + offset * scale[:, None], single)

    def distance(self, points: ArrayLike) -> FloatArray:
        p, single = _points(points)
        d = np.maximum(np.linalg.norm(p - self.center, axis=1) - self.radius, 0.0)
        return _shape_result(d, single)

    def distance_to_polygon(self, vertices: ArrayLike) -> float:
        v = _polygon_vertices("polygon vertices", vertices)
        d = point_polygon_distance(self.center[None, :], v)[0]
        return float(max(d - self.radius, 0.0))

    def moved(self, motion: Callable[[FloatArray], FloatArray]) -> Disc:
        """The disc under a rigid motion of the plane (``motion`` maps points (..., 2))."""
        return Disc(motion(self.center), self.radius)


@dataclass(frozen=True)
class Segment:
    """A thick segment (capsule): the points within ``radius`` of the segment [a, b]; a wall.

    Attributes:
        a, b: end points (m, world), shape (2,) each; may coincide (then a disc, or a point).
        radius: half thickness (m), >= 0.
    """

    a: FloatArray
    b: FloatArray
    radius: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "a", _vector2("Segment.a (m)", self.a))
        object.__setattr__(self, "b", _vector2("Segment.b (m)", self.b))
        require_non_negative("Segment.radius (m)", float(self.radius))

    def _axis_point(self, p: FloatArray) -> FloatArray:
        return closest_on_segments(p, self.a[None, :], self.b[None, :])[:, 0, :]

    def closest_point(self, points: ArrayLike) -> FloatArray:
        p, single = _points(points)
        axis = self._axis_point(p)
        offset = p - axis
        norm = np.linalg.norm(offset, axis=1)
        scale = np.where(norm > self.radius, self.radius / np.maximum(norm, _EPS), 1.0)
        return _shape_result(axis + offset * scale[:, None], single)

    def distance(self, points: ArrayLike) -> FloatArray:
        p, single = _points(points)
        d = np.maximum(np.linalg.norm(p - self._axis_point(p), axis=1) - self.radius, 0.0)
        return _shape_result(d, single)

    def distance_to_polygon(self, vertices: ArrayLike) -> float:
        v = _polygon_vertices("polygon vertices", vertices)
        return float(max(segment_polygon_distance(self.a, self.b, v) - self.radius, 0.0))

    def moved(self, motion: Callable[[FloatArray], FloatArray]) -> Segment:
        """The segment under a rigid motion of the plane (``motion`` maps points (..., 2))."""
        return Segment(motion(self.a), motion(self.b), self.radius)


@dataclass(frozen=True)
class Polygon:
    """A solid simple polygon (convex or not); vertices are stored counter-clockwise.

    Attributes:
        vertices: corners (m, world), shape (m, 2), m >= 3, non-zero area, either orientation.
    """

    vertices: FloatArray

    def __post_init__(self) -> None:
        v = _polygon_vertices("Polygon.vertices (m)", self.vertices)
        area = signed_area(v)
        if abs(area) < _EPS:
            raise ParameterError(f"Polygon has zero area (collinear vertices): {v.tolist()}")
        if area < 0.0:
            v = v[::-1].copy()
        v.setflags(write=False)
        object.__setattr__(self, "vertices", v)

    def contains(self, points: ArrayLike) -> BoolArray:
        """Whether each point is inside (boundary included up to rounding), shape () or (n,)."""
        p, single = _points(points)
        inside = points_in_polygon(p, self.vertices)
        return np.asarray(inside[0]) if single else inside

    def closest_point(self, points: ArrayLike) -> FloatArray:
        p, single = _points(points)
        a, b = polygon_edges(self.vertices)
        nearest = closest_on_segments(p, a, b)
        idx = np.argmin(np.linalg.norm(nearest - p[:, None, :], axis=-1), axis=1)
        boundary = nearest[np.arange(p.shape[0]), idx]
        inside = points_in_polygon(p, self.vertices)
        return _shape_result(np.where(inside[:, None], p, boundary), single)

    def distance(self, points: ArrayLike) -> FloatArray:
        p, single = _points(points)
        return _shape_result(point_polygon_distance(p, self.vertices), single)

    def distance_to_polygon(self, vertices: ArrayLike) -> float:
        v = _polygon_vertices("polygon vertices", vertices)
        return polygon_polygon_distance(self.vertices, v)

    def moved(self, motion: Callable[[FloatArray], FloatArray]) -> Polygon:
        """The polygon under a rigid motion of the plane (``motion`` maps points (..., 2))."""
        return Polygon(motion(self.vertices))


def distances_to_shapes(points: ArrayLike, shapes: tuple[Shape, ...]) -> FloatArray:
    """Distance from each point to each shape, shape (n, len(shapes)) (m)."""
    p, _ = _points(points)
    if not shapes:
        return np.zeros((p.shape[0], 0))
    return np.stack([np.atleast_1d(shape.distance(p)) for shape in shapes], axis=1)
