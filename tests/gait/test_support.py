"""Support polygons and signed distance."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, QhullError

from coexistence.gait.footsteps import Footstep, GaitPhase, PhaseKind, Side
from coexistence.gait.support import convex_hull, foot_rectangle, signed_distance, support_polygon
from coexistence.gait.timing import FootGeometry

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


@pytest.mark.parametrize(
    ("point", "expected"),
    [
        ((0.5, 0.5), 0.5),
        ((0.1, 0.5), 0.1),
        ((1.0, 0.3), 0.0),
        ((2.0, 0.5), -1.0),
        ((2.0, 2.0), -math.sqrt(2.0)),
        ((-0.5, 0.5), -0.5),
    ],
)
def test_signed_distance_to_unit_square(point: tuple[float, float], expected: float) -> None:
    assert signed_distance(point, SQUARE) == pytest.approx(expected)


@given(st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=3, max_size=30))
def test_hull_contains_every_point(points: list[tuple[float, float]]) -> None:
    hull = convex_hull(points)
    if len(hull) < 3:
        return
    edges = np.roll(hull, -1, axis=0) - hull
    area = 0.5 * np.sum(hull[:, 0] * np.roll(hull[:, 1], -1) - np.roll(hull[:, 0], -1) * hull[:, 1])
    if area < 1e-9:
        return
    nxt = np.roll(edges, -1, axis=0)
    turn = edges[:, 0] * nxt[:, 1] - edges[:, 1] * nxt[:, 0]
    assert np.all(turn >= -1e-12)  # convex, counter-clockwise
    for p in points:
        assert signed_distance(p, hull) >= -1e-9


def test_rotated_foot_rectangle_and_double_support_hull() -> None:
    foot = FootGeometry(length=0.2, width=0.1)
    left = Footstep(0.0, 0.1, math.pi / 2, Side.LEFT)
    corners = foot_rectangle(left, foot)
    np.testing.assert_allclose(corners.min(axis=0), [-0.05, 0.0], atol=1e-12)
    np.testing.assert_allclose(corners.max(axis=0), [0.05, 0.2], atol=1e-12)
    right = Footstep(0.3, -0.1, 0.0, Side.RIGHT)
    phase = GaitPhase(PhaseKind.DOUBLE_SUPPORT, 1, (left, right), None, None, 0.0, 1.0)
    poly = support_polygon(phase, foot)
    midpoint = 0.5 * (left.position + right.position)
    assert signed_distance(midpoint, poly) > 0.0
    assert signed_distance((0.3, 0.1), poly) < 0.0


def test_regression_tiny_edge_gave_nan() -> None:
    """Hypothesis found a hull with a 1e-174 m edge for which signed_distance returned NaN."""
    points = [(0.0, 1.0), (0.0, 1.44e-174), (1.0, 0.0), (1.44e-174, 0.0)]
    hull = convex_hull(points)
    for p in points:
        d = signed_distance(p, hull)
        assert math.isfinite(d) and d >= -1e-9
    assert signed_distance((0.5, 0.5), np.array([[0.0, 0.0]])) == pytest.approx(-math.sqrt(0.5))


@given(
    st.lists(
        st.tuples(st.floats(-1.0, 1.0, allow_nan=False), st.floats(-1.0, 1.0, allow_nan=False)),
        min_size=3,
        max_size=12,
    )
)
def test_hull_matches_qhull(points: list[tuple[float, float]]) -> None:
    """The monotone chain against an independent implementation (scipy's Qhull): same area,
    counter-clockwise, with duplicates in the input."""
    pts = np.array(points + points[:2], dtype=float)
    try:
        reference = ConvexHull(pts)
    except QhullError:  # degenerate (collinear) input
        return
    hull = convex_hull(pts)
    x, y = hull[:, 0], hull[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    assert area == pytest.approx(reference.volume, rel=1e-9, abs=1e-12)  # > 0: CCW
