"""Tests of coexistence.world.shapes against brute-force boundary sampling."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.errors import ParameterError
from coexistence.world.frames import PlanFrame
from coexistence.world.shapes import (
    Disc,
    Polygon,
    Segment,
    Shape,
    distances_to_shapes,
    polygon_polygon_distance,
    segments_distance,
)

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
L_SHAPE = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)  # non-convex

coords = st.floats(-3.0, 3.0)


def _boundary(shape: Shape) -> np.ndarray:
    """Dense samples of the shape's boundary (m), shape (n, 2)."""
    if isinstance(shape, Disc):
        a = np.linspace(0.0, 2.0 * math.pi, 4000)
        return shape.center + shape.radius * np.stack([np.cos(a), np.sin(a)], axis=1)
    if isinstance(shape, Segment):
        u = np.linspace(0.0, 1.0, 800)[:, None]
        axis = shape.a + u * (shape.b - shape.a)
        # the ring fine enough (0.5 deg) that a point just outside a cap is sampled within
        # the tolerance: 60 points (6 deg) gave 9 mm at 1.7 mm outside (found by hypothesis)
        a = np.linspace(0.0, 2.0 * math.pi, 720)
        ring = shape.radius * np.stack([np.cos(a), np.sin(a)], axis=1)
        return (axis[:, None, :] + ring[None, :, :]).reshape(-1, 2)
    assert isinstance(shape, Polygon)
    v = shape.vertices
    u = np.linspace(0.0, 1.0, 800)[:, None, None]
    return (v[None] + u * (np.roll(v, -1, axis=0) - v)[None]).reshape(-1, 2)


SHAPES: list[Shape] = [
    Disc((0.5, -0.2), 0.7),
    Segment((-1.0, 0.0), (1.0, 1.0), 0.2),
    Segment((0.3, 0.3), (0.3, 0.3), 0.1),
    Polygon(SQUARE),
    Polygon(L_SHAPE),
]


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: type(s).__name__)
@given(x=coords, y=coords)
def test_distance_matches_boundary_sampling_outside(shape: Shape, x: float, y: float) -> None:
    p = np.array([x, y])
    d = float(shape.distance(p))
    brute = float(np.min(np.linalg.norm(_boundary(shape) - p, axis=1)))
    if d > 0.0:
        assert d == pytest.approx(brute, abs=5e-3)
    else:  # inside: the brute-force distance is to the boundary, not 0
        np.testing.assert_allclose(shape.closest_point(p), p, atol=1e-12)
    assert float(np.linalg.norm(shape.closest_point(p) - p)) == pytest.approx(d, abs=1e-9)


def test_vectorised_queries_match_single_queries() -> None:
    points = np.random.default_rng(0).uniform(-2, 2, size=(50, 2))
    for shape in SHAPES:
        many = shape.distance(points)
        assert many.shape == (50,)
        np.testing.assert_allclose(many, [shape.distance(p) for p in points])
        assert shape.closest_point(points).shape == (50, 2)
    table = distances_to_shapes(points, tuple(SHAPES))
    assert table.shape == (50, len(SHAPES))


def test_polygon_is_stored_counter_clockwise_and_contains() -> None:
    cw = Polygon(SQUARE[::-1])
    ccw = Polygon(SQUARE)
    np.testing.assert_allclose(np.sort(cw.vertices, axis=0), np.sort(ccw.vertices, axis=0))
    x, y = cw.vertices[:, 0], cw.vertices[:, 1]
    assert np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)) > 0.0
    notch = Polygon(L_SHAPE)
    assert bool(notch.contains((0.5, 0.5)))
    assert not bool(notch.contains((1.5, 1.5)))  # the notch of the L
    assert float(notch.distance((1.5, 1.5))) == pytest.approx(0.5)


def test_distance_to_polygon_known_values() -> None:
    sole = np.array([[2.0, 0.0], [3.0, 0.0], [3.0, 1.0], [2.0, 1.0]])
    assert Polygon(SQUARE).distance_to_polygon(sole) == pytest.approx(1.0)
    assert Disc((0.0, 0.5), 0.5).distance_to_polygon(sole) == pytest.approx(1.5)
    assert Segment((0.0, -1.0), (0.0, 2.0), 0.25).distance_to_polygon(sole) == pytest.approx(1.75)
    overlapping = sole - [1.5, 0.0]
    assert Polygon(SQUARE).distance_to_polygon(overlapping) == 0.0
    inside = 0.2 * SQUARE + 0.4  # a small square strictly inside: no edge crossing
    assert Polygon(SQUARE).distance_to_polygon(inside) == 0.0
    assert polygon_polygon_distance(inside, SQUARE) == 0.0
    assert Segment((0.5, -1.0), (0.5, 2.0)).distance_to_polygon(SQUARE) == 0.0  # crossing


def test_segments_distance_crossing_and_parallel() -> None:
    a1, b1 = np.array([[0.0, 0.0]]), np.array([[1.0, 1.0]])
    a2, b2 = np.array([[0.0, 1.0], [0.0, 2.0]]), np.array([[1.0, 0.0], [1.0, 3.0]])
    d = segments_distance(a1, b1, a2, b2)
    assert d.shape == (1, 2)
    assert d[0, 0] == 0.0
    assert d[0, 1] == pytest.approx(math.sqrt(2.0))  # parallel lines y = x and y = x + 2


@pytest.mark.parametrize(
    "build",
    [
        lambda: Disc((0.0, 0.0), 0.0),
        lambda: Disc((0.0, math.nan), 1.0),
        lambda: Segment((0.0, 0.0), (1.0, 0.0), -0.1),
        lambda: Polygon([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]),
        lambda: Polygon([[0.0, 0.0], [1.0, 0.0]]),
    ],
)
def test_invalid_shapes_are_refused(build) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError):
        build()


def test_bad_point_shape_is_refused() -> None:
    with pytest.raises(ParameterError, match="points must have shape"):
        Disc((0.0, 0.0), 1.0).distance(np.zeros((3, 3)))


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: type(s).__name__)
@given(x=coords, y=coords, frame_x=coords, frame_y=coords, yaw=st.floats(-math.pi, math.pi))
def test_a_moved_shape_keeps_every_distance_and_its_boundary(
    shape: Shape, x: float, y: float, frame_x: float, frame_y: float, yaw: float
) -> None:
    """A world shape in a plan frame: the distance from the moved point to the moved shape is
    the world distance, and the moved boundary is the boundary of the moved shape."""
    frame = PlanFrame(frame_x, frame_y, yaw)
    moved = shape.moved(frame.to_plan)
    p = np.array([x, y])
    assert float(moved.distance(frame.to_plan(p))) == pytest.approx(float(shape.distance(p)),
                                                                      abs=1e-9)  # fmt: skip
    boundary = frame.to_plan(_boundary(shape)[::50])
    assert float(np.max(moved.distance(boundary))) < 1e-9  # on (or within) the moved shape
