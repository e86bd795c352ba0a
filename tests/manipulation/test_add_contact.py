"""Add contact (manipulation/add_contact.py): reachable points on a table and a wall
(analytic cases), and ContactReach on a spring surface (the hand follows its target)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.errors import ParameterError
from coexistence.manipulation.add_contact import (
    ContactPhase,
    ContactReach,
    ContactReachParameters,
    TableTop,
    Wall,
    contact_surface,
    reachable_contact_point,
)

DT = 0.01
TABLE = TableTop(centre=(0.5, 0.0), size=(0.4, 0.6), height=0.8)  # x in [0.3, 0.7]
SHOULDER = np.array([0.0, 0.0, 1.2])


def test_first_point_along_the_preferred_direction():
    # straight ahead: the near edge, margin inside, at the shoulder's y
    p = reachable_contact_point(TABLE, SHOULDER, 0.6, (1.0, 0.0), margin=0.02)
    np.testing.assert_allclose(p, [0.32, 0.0, 0.8])
    # 45 degrees to the left: the ray enters through the near edge at y = x
    p = reachable_contact_point(TABLE, SHOULDER, 0.6, (1.0, 1.0), margin=0.0)
    np.testing.assert_allclose(p, [0.3, 0.3, 0.8])


def test_out_of_reach_is_none():
    # the near edge is sqrt(0.32^2 + 0.4^2) = 0.512 m away
    assert reachable_contact_point(TABLE, SHOULDER, 0.51, (1.0, 0.0)) is None
    assert reachable_contact_point(TABLE, SHOULDER, 0.513, (1.0, 0.0)) is not None
    # too high above the table, and below it (the hand must come from the normal's side)
    assert reachable_contact_point(TABLE, SHOULDER + np.array([0, 0, 1.0]), 0.9, (1.0, 0.0)) is None
    assert reachable_contact_point(TABLE, [0.5, 0.0, 0.7], 0.5, (1.0, 0.0)) is None


def test_a_ray_missing_the_table_takes_the_point_closest_to_it():
    # ray backwards: the reachable points closest to it are the near edge's, the nearest of
    # them to the shoulder is straight ahead
    p = reachable_contact_point(TABLE, SHOULDER, 0.6, (-1.0, 0.0), margin=0.0)
    np.testing.assert_allclose(p, [0.3, 0.0, 0.8])
    # the shoulder beside the table (y = 0.4 > 0.3), ahead: every point of the edge y = 0.3
    # is 0.1 m from the ray, the corner is the closest to the shoulder
    p = reachable_contact_point(TABLE, [0.0, 0.4, 1.2], 0.6, (1.0, 0.0), margin=0.0)
    np.testing.assert_allclose(p, [0.3, 0.3, 0.8], atol=1e-12)
    # ... and None once the corner (0.316 m from the shoulder's projection) and the whole
    # reachable part are out of reach: r = sqrt(reach^2 - 0.4^2) = 0.31 m
    assert reachable_contact_point(TABLE, [0.0, 0.4, 1.2], 0.506, (1.0, 0.0), margin=0.0) is None
    # no preference: the point closest to the shoulder
    p = reachable_contact_point(TABLE, SHOULDER, 0.6, (0.0, 0.0), margin=0.0)
    np.testing.assert_allclose(p, [0.3, 0.0, 0.8])


def test_shoulder_over_the_table_contacts_straight_below():
    p = reachable_contact_point(TABLE, [0.5, 0.1, 1.0], 0.3, (1.0, 0.0))
    np.testing.assert_allclose(p, [0.5, 0.1, 0.8])


def test_yawed_table():
    table = TableTop(centre=(0.0, 0.5), size=(0.6, 0.4), height=0.8, yaw=math.pi / 2)
    p = reachable_contact_point(table, SHOULDER, 0.6, (0.0, 1.0), margin=0.02)
    np.testing.assert_allclose(p, [0.0, 0.22, 0.8], atol=1e-12)  # y in [0.2, 0.8]


@given(
    x=st.floats(-1.0, 1.0), y=st.floats(-1.0, 1.0), z=st.floats(0.85, 1.5),
    reach=st.floats(0.1, 1.0), angle=st.floats(-math.pi, math.pi),
)  # fmt: skip
def test_the_point_is_on_the_table_and_within_reach(x, y, z, reach, angle):
    shoulder = np.array([x, y, z])
    p = reachable_contact_point(TABLE, shoulder, reach, (math.cos(angle), math.sin(angle)))
    if p is None:
        return
    assert np.linalg.norm(p - shoulder) <= reach + 1e-9
    assert p[2] == pytest.approx(0.8)
    assert 0.32 - 1e-9 <= p[0] <= 0.68 + 1e-9 and abs(p[1]) <= 0.28 + 1e-9


def test_wall():
    # a wall ahead, the robot on its -x side: listed counter-clockwise from the robot
    wall = Wall(start=(0.4, -1.0), end=(0.4, 1.0), z_range=(0.0, 2.0))
    np.testing.assert_allclose(wall.rectangle.normal, [-1.0, 0.0, 0.0])
    p = reachable_contact_point(wall, SHOULDER, 0.5, (1.0, 0.0))
    np.testing.assert_allclose(p, [0.4, 0.0, 1.2])  # the point closest to the shoulder
    assert reachable_contact_point(wall, SHOULDER, 0.39, (1.0, 0.0)) is None
    behind = Wall(start=(0.4, 1.0), end=(0.4, -1.0), z_range=(0.0, 2.0))
    assert reachable_contact_point(behind, SHOULDER, 0.5, (1.0, 0.0)) is None
    surface = contact_surface(wall, p)
    assert surface.normal == (-1.0, 0.0, 0.0) and surface.point == pytest.approx((0.4, 0, 1.2))


def test_surface_validation():
    with pytest.raises(ParameterError, match="size"):
        TableTop(centre=(0.0, 0.0), size=(0.0, 1.0), height=0.7)
    with pytest.raises(ParameterError, match="z_range"):
        Wall(start=(0.0, 0.0), end=(1.0, 0.0), z_range=(1.0, 0.5))
    with pytest.raises(ParameterError, match="preferred_direction"):
        reachable_contact_point(TABLE, SHOULDER, 0.6, (1.0, 0.0, 0.0))


# ----------------------------------------------------------------- ContactReach
POINT = np.array([0.4, 0.0, 0.8])
UP = np.array([0.0, 0.0, 1.0])
REACH = ContactReachParameters(hand_offset=0.02)
TOUCH = POINT + 0.02 * UP


def spring_force(target: np.ndarray, stiffness: float = 400.0) -> float:
    """The hand follows its target; over the table top (|x - 0.4|, |y| < 0.1) the surface
    pushes back with k times the penetration."""
    if abs(target[0] - 0.4) > 0.1 or abs(target[1]) > 0.1:
        return 0.0
    return stiffness * max(0.0, float((TOUCH - target) @ UP))


def run_reach(reach: ContactReach, duration: float, **spring):
    out, target = [], reach.step(0.0, DT, 0.0).target
    for k in range(1, round(duration / DT)):
        command = reach.step(k * DT, DT, spring_force(target, **spring))
        target = command.target
        out.append((k * DT, reach.phase, command, spring_force(target, **spring)))
    return out


def test_phases_in_order_and_contact_established_after_n_periods():
    reach = ContactReach(POINT, UP, [0.2, 0.2, 0.6], REACH)
    log = run_reach(reach, 4.0)
    phases = [phase for _, phase, _, _ in log]
    order = [p for i, p in enumerate(phases) if i == 0 or phases[i - 1] != p]
    assert order == [ContactPhase.APPROACH, ContactPhase.DESCEND, ContactPhase.PRESS,
                     ContactPhase.HOLD]  # fmt: skip
    assert log[-1][2].established
    # established exactly N periods after the force first exceeded the threshold
    first = next(i for i, (_, _, _, f) in enumerate(log) if f > REACH.contact_force)
    held = next(i for i, (_, p, _, _) in enumerate(log) if p is ContactPhase.HOLD)
    assert held - first == REACH.contact_periods
    # hold: the limiter settles on the desired force
    assert log[-1][3] == pytest.approx(REACH.force.desired_force, rel=1e-3)


def test_approach_lifts_first_and_never_goes_below_the_approach_height_over_the_point():
    start = np.array([0.2, 0.2, 0.6])  # below the table top
    reach = ContactReach(POINT, UP, start, REACH)
    log = run_reach(reach, 4.0)
    approach = [c.target for _, p, c, _ in log if p is ContactPhase.APPROACH]
    height = TOUCH[2] + REACH.approach_height
    lifted = next(i for i, t in enumerate(approach) if t[2] >= height - 1e-9)
    np.testing.assert_allclose([t[:2] for t in approach[:lifted]], [start[:2]] * lifted, atol=1e-9)
    for t in approach[lifted:]:
        assert t[2] == pytest.approx(height)


def test_via_points_and_scale():
    via = [[0.3, 0.3, 0.9]]
    reach = ContactReach(POINT, UP, [0.2, 0.2, 0.6], REACH, via=via)
    targets = []
    for k in range(300):
        targets.append(reach.step(k * DT, DT, 0.0, scale=0.5).target)
    assert min(np.linalg.norm(t - via[0]) for t in targets) < 1e-6
    speeds = np.linalg.norm(np.diff(targets, axis=0), axis=1) / DT
    assert speeds.max() <= 0.5 * REACH.approach.max_speed + 1e-9


def test_early_contact_starts_pressing_where_the_hand_is():
    reach = ContactReach(POINT, UP, POINT + np.array([0.0, 0.0, 0.2]), REACH)
    reach.step(0.0, DT, 0.0)
    command = reach.step(DT, DT, 5.0)  # touching something on the way down
    assert reach.phase is ContactPhase.PRESS
    assert not command.established


def test_lost_contact_goes_back_to_pressing():
    reach = ContactReach(POINT, UP, POINT + np.array([0.0, 0.0, 0.1]), REACH)
    run_reach(reach, 3.0)
    assert reach.established
    for k in range(REACH.contact_periods):
        reach.step(3.0 + k * DT, DT, 0.0)
    assert reach.phase is ContactPhase.PRESS and not reach.established


def test_reach_validation():
    with pytest.raises(ParameterError, match="contact_force"):
        ContactReachParameters(contact_force=5.0)
    with pytest.raises(ParameterError, match="unit"):
        ContactReach(POINT, [0.0, 0.0, 2.0], POINT)
    with pytest.raises(ParameterError, match="via"):
        ContactReach(POINT, UP, POINT, via=[0.0, 0.0, 1.0])
