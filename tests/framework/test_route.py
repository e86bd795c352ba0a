"""Goal reaching's route around standing people (coexistence.framework.route): the shortest
path outside keep-out discs, checked against the analytic shortest path around one disc, by
dense sampling of every segment, and against a brute-force search of the nearest free point
of a blocked goal."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from coexistence.errors import ParameterError
from coexistence.framework.route import (
    KeepOut,
    RouteParameters,
    keep_outs,
    plan_route,
    tracked_keep_outs,
)
from coexistence.perception.person_velocity import PersonEstimate
from coexistence.safety.inputs import UnexpectedObject


def _length(start: np.ndarray, waypoints: np.ndarray) -> float:
    points = np.vstack([start, waypoints])
    return float(np.sum(np.hypot(*np.diff(points, axis=0).T)))


def _min_clearance(start: np.ndarray, waypoints: np.ndarray, discs: list[KeepOut]) -> float:
    """min over 1 mm samples of the route of the distance to a disc's boundary (m; < 0
    inside)."""
    points = np.vstack([start, waypoints])
    worst = math.inf
    for a, b in itertools.pairwise(points):
        n = max(2, int(math.hypot(*(b - a)) / 0.001) + 1)
        samples = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        for d in discs:
            worst = min(worst, float(np.min(np.hypot(*(samples - d.centre).T))) - d.radius)
    return worst


def test_with_nobody_in_the_way_the_route_is_the_straight_line() -> None:
    route = plan_route([0.0, 0.0], [3.0, 0.0], [])
    assert route is not None and not route.blocked
    np.testing.assert_array_equal(route.waypoints, [[3.0, 0.0]])
    clear = plan_route([0.0, 0.0], [3.0, 0.0], [KeepOut(np.array([1.5, 1.0]), 0.5)])
    assert clear is not None
    np.testing.assert_allclose(clear.waypoints, [[3.0, 0.0]])


@pytest.mark.parametrize("offset", [0.0, 0.05, -0.3])
@pytest.mark.parametrize("sides", [16, 64])
def test_around_one_disc_the_route_is_within_the_polygon_bound_of_the_true_shortest_path(
    offset: float, sides: int
) -> None:
    """Tangent - arc - tangent: sqrt(d_s^2 - R^2) + sqrt(d_g^2 - R^2) + R * (angle between
    start and goal seen from the centre less the two tangent angles acos(R / d))."""
    start, goal, centre, radius = np.zeros(2), np.array([3.0, 0.0]), np.array([1.5, offset]), 0.7
    d_s, d_g = math.hypot(*(start - centre)), math.hypot(*(goal - centre))
    u, v = (start - centre) / d_s, (goal - centre) / d_g
    between = math.acos(float(np.clip(u @ v, -1.0, 1.0)))
    arc = between - math.acos(radius / d_s) - math.acos(radius / d_g)
    exact = math.sqrt(d_s**2 - radius**2) + math.sqrt(d_g**2 - radius**2) + radius * arc
    route = plan_route(start, goal, [KeepOut(centre, radius)], sides=sides)
    assert route is not None and not route.blocked
    length = _length(start, route.waypoints)
    assert exact - 1e-9 <= length <= exact / math.cos(math.pi / sides)
    assert _min_clearance(start, route.waypoints, [KeepOut(centre, radius)]) >= -1e-6


def test_a_pair_whose_gap_is_too_narrow_is_passed_around_not_through() -> None:
    pair = [KeepOut(np.array([1.5, 0.6]), 0.7), KeepOut(np.array([1.5, -0.6]), 0.7)]
    route = plan_route([0.0, 0.0], [3.0, 0.0], pair)
    assert route is not None and not route.blocked
    assert np.max(np.abs(route.waypoints[:, 1])) > 1.3 - 1e-6  # beyond the outer edge
    assert _min_clearance(np.zeros(2), route.waypoints, pair) >= -1e-6


def test_a_goal_inside_a_disc_is_blocked_and_the_route_ends_at_its_nearest_free_point() -> None:
    disc = KeepOut(np.array([2.7, 0.1]), 0.7)
    route = plan_route([0.0, 0.0], [3.0, 0.0], [disc])
    assert route is not None and route.blocked
    expected = disc.centre + 0.7 * np.array([0.3, -0.1]) / math.hypot(0.3, 0.1)
    np.testing.assert_allclose(route.target, expected, atol=1e-5)
    np.testing.assert_allclose(route.waypoints[-1], route.target)


def test_a_robot_inside_a_disc_first_walks_straight_out_of_it() -> None:
    disc = KeepOut(np.array([0.5, 0.1]), 0.7)
    route = plan_route([0.0, 0.0], [3.0, 0.0], [disc])
    assert route is not None and not route.blocked
    out = -disc.centre / np.linalg.norm(disc.centre)  # from the centre through the robot
    np.testing.assert_allclose(route.waypoints[0], disc.centre + 0.7 * (1.0 + 1e-3) * out)
    assert _min_clearance(route.waypoints[0], route.waypoints[1:], [disc]) >= -1e-6


def test_the_lookahead_point_is_the_given_arc_length_along_the_route() -> None:
    route = plan_route([0.0, 0.0], [3.0, 0.0], [KeepOut(np.array([1.5, 0.05]), 0.7)])
    assert route is not None
    points = np.vstack([[0.0, 0.0], route.waypoints])
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    for distance in (0.1, 0.3, 1.0, 2.0, float(arc[-1]) + 1.0):
        point = route.lookahead([0.0, 0.0], distance)
        expected = np.array([np.interp(distance, arc, points[:, i]) for i in range(2)])
        np.testing.assert_allclose(point, expected, atol=1e-12)


def test_a_robot_inside_a_disc_is_routed_out_or_along_never_deeper() -> None:
    disc = KeepOut(np.array([0.5, 0.0]), 0.7)
    start = np.zeros(2)
    route = plan_route(start, [3.0, 0.0], [disc])
    assert route is not None
    shrunk = KeepOut(disc.centre, 0.5 * (1.0 - 1e-3))
    assert _min_clearance(start, route.waypoints, [shrunk]) >= -1e-6


_STEP = 0.01  # m, the brute-force grid
_X = np.arange(-1.5, 4.5, _STEP)
_Y = np.arange(-2.5, 2.5, _STEP)


def _free(
    start: np.ndarray, discs: list[KeepOut], margin: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """The grid points at least ``margin`` (m) outside every disc (n, 2), and those of them
    connected to the start (m, 2) (a flood fill)."""
    xx, yy = np.meshgrid(_X, _Y, indexing="ij")
    free = np.ones(xx.shape, dtype=bool)
    for d in discs:
        free &= np.hypot(xx - d.centre[0], yy - d.centre[1]) >= d.radius + margin
    labels, _ = ndimage.label(free)
    i, j = round((start[0] - _X[0]) / _STEP), round((start[1] - _Y[0]) / _STEP)
    mine = labels == labels[i, j]
    return np.stack([xx[free], yy[free]], axis=1), np.stack([xx[mine], yy[mine]], axis=1)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(0.3, 2.7), st.floats(-1.0, 1.0), st.floats(0.2, 0.8)),  # x, y, r
        min_size=1,
        max_size=4,
    ),
    st.floats(1.5, 3.5),
    st.floats(-1.0, 1.0),
)
def test_every_route_stays_outside_every_disc_and_ends_at_the_nearest_reachable_free_point(
    specs: list[tuple[float, float, float]], goal_x: float, goal_y: float
) -> None:
    start, goal = np.array([-1.0, 0.0]), np.array([goal_x, goal_y])
    discs = [KeepOut(np.array([x, y]), r) for x, y, r in specs]
    discs = [d for d in discs if math.hypot(*(start - d.centre)) > d.radius + 1e-3]
    route = plan_route(start, goal, discs)
    assert route is not None  # the start (x = -1 m) is never enclosed by these discs
    assert _min_clearance(start, route.waypoints, discs) >= -1e-6
    np.testing.assert_allclose(route.waypoints[-1], route.target)
    free, reachable = _free(start, discs)
    nearest_free = float(np.min(np.hypot(*(free - goal).T)))
    nearest = float(np.min(np.hypot(*(reachable - goal).T)))  # within a grid diagonal
    distance = math.hypot(*(route.target - goal))
    assert route.blocked == (distance > 0.0)
    if not route.blocked:
        assert nearest <= _STEP  # the goal is free and reached
        return
    # blocked: the goal is in a disc, or no route leads there with 2.5 cm of clearance (the
    # polygon corners do not see into a gap narrower than 5 cm between two discs, where two
    # touching discs leave one of width 0; the discs already hold the robot's margin)
    free, reachable = _free(start, discs, margin=0.025)
    nearest_free = float(np.min(np.hypot(*(free - goal).T)))
    nearest = float(np.min(np.hypot(*(reachable - goal).T)))
    inside = any(math.hypot(*(goal - d.centre)) < d.radius for d in discs)
    assert inside or nearest > _STEP
    if nearest <= nearest_free + 1.5 * _STEP:  # the nearest free point can be reached
        assert distance <= nearest + 1e-6


def test_keep_outs_are_the_standing_peoples_stop_areas_plus_the_margin() -> None:
    robot = np.array([0.0, 0.0])
    objects = [
        UnexpectedObject(distance=1.1, position=(1.5, 0.0, 0.0)),  # radii 0.4
        UnexpectedObject(distance=0.5, position=(0.0, 1.0, 0.0), velocity=(0.5, 0.0, 0.0)),
        UnexpectedObject(distance=0.3, position=(0.3, 0.0, 0.0), static=True),
    ]
    discs = keep_outs(objects, robot, 0.2, RouteParameters(margin=0.1))
    assert len(discs) == 1  # the walker and the inanimate object are not planned around
    np.testing.assert_array_equal(discs[0].centre, [1.5, 0.0])
    assert discs[0].radius == pytest.approx(0.4 + 0.2 + 0.1)


def _track(
    position: tuple[float, float], mean_velocity: tuple[float, float], **kw
) -> PersonEstimate:
    fields = {"mean_velocity_std": 0.007, "static": False} | kw
    return PersonEstimate(
        track_id=0, time=0.0, position=np.array(position), velocity=np.array([0.5, 0.0]),
        position_std=0.01, velocity_std=0.1, contact_radius=0.4, observations=30, age=1.0,
        mean_velocity=np.array(mean_velocity), **fields,
    )  # fmt: skip


def test_tracked_keep_outs_read_the_tracks_least_squares_velocity() -> None:
    params = RouteParameters(margin=0.1, standing_speed=0.1)
    tracks = [
        _track((1.5, 0.0), (0.05, 0.0)),  # standing (its filter velocity says 0.5 m/s)
        _track((0.0, 1.0), (0.3, 0.0)),  # walking
        _track((0.3, 0.0), (0.0, 0.0), static=True),  # inanimate
        _track((2.0, 2.0), (0.0, 0.0), mean_velocity_std=math.inf),  # under 3 samples
    ]
    discs = tracked_keep_outs(tracks, 0.2, params)
    assert len(discs) == 1
    np.testing.assert_array_equal(discs[0].centre, [1.5, 0.0])
    assert discs[0].radius == pytest.approx(0.4 + 0.2 + 0.1)


@pytest.mark.parametrize(
    "kwargs", [{"margin": 0.0}, {"standing_speed": -0.1}, {"sides": 2}, {"margin": math.nan}]
)
def test_bad_route_parameters_are_refused(kwargs: dict[str, float]) -> None:
    with pytest.raises(ParameterError):
        RouteParameters(**kwargs)  # type: ignore[arg-type]
