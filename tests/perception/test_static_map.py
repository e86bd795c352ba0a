"""Static objects holding an E1 stop become mapped (issue #15)."""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.errors import ParameterError
from coexistence.perception.person_velocity import PersonEstimate
from coexistence.perception.static_map import StaticMapParameters, StaticObjectMap
from coexistence.safety.inputs import UnexpectedObject


def track(position, speed=0.0, max_speed=0.0, track_id=0) -> PersonEstimate:
    return PersonEstimate(
        track_id=track_id,
        time=0.0,
        position=np.array(position, dtype=float),
        velocity=np.array([speed, 0.0]),
        position_std=0.01,
        velocity_std=0.01,
        contact_radius=0.15,  # a closest point: the robot's radius only
        observations=50,
        age=2.0,
        max_speed=max_speed,
    )


def test_a_static_object_within_d_stop_is_mapped_after_the_static_time() -> None:
    m = StaticObjectMap(StaticMapParameters(static_time=1.0))
    obj = track([0.3, 0.0])  # clearance 0.15 m < d_stop 0.2 m
    assert m.update(0.0, [obj], np.zeros(2), stopped_by_e1=True, d_stop=0.2) == 0
    assert m.update(0.5, [obj], np.zeros(2), stopped_by_e1=True, d_stop=0.2) == 0
    assert m.update(1.0, [obj], np.zeros(2), stopped_by_e1=True, d_stop=0.2) == 1
    assert m.update(1.5, [obj], np.zeros(2), stopped_by_e1=True, d_stop=0.2) == 0  # once
    (disc,) = m.shapes
    np.testing.assert_allclose(disc.center, [0.3, 0.0])


@pytest.mark.parametrize(
    "obj,stopped",
    [
        (track([0.3, 0.0], max_speed=0.5), True),  # it walked: a person, never mapped
        (track([0.3, 0.0], speed=0.1), True),  # it moves now
        (track([1.0, 0.0]), True),  # too far to hold the stop
        (track([0.3, 0.0]), False),  # no E1 stop at standstill
    ],
)
def test_what_is_never_mapped(obj: PersonEstimate, stopped: bool) -> None:
    m = StaticObjectMap(StaticMapParameters(static_time=0.0))
    for t in (0.0, 1.0, 2.0):
        m.update(t, [obj], np.zeros(2), stopped_by_e1=stopped, d_stop=0.2)
    assert m.points == ()


def test_mapped_objects_leave_d_uo() -> None:
    m = StaticObjectMap(StaticMapParameters(static_time=0.0))
    m.update(0.0, [track([0.3, 0.0])], np.zeros(2), stopped_by_e1=True, d_stop=0.2)
    near = UnexpectedObject(0.15, (0.31, 0.0, 0.0))
    person = UnexpectedObject(0.8, (0.0, 1.2, 0.0))
    kept, d_uo = m.unexpected([near, person], 10.0)
    assert kept == (person,) and d_uo == 0.8
    assert m.unexpected([near], 10.0) == ((), 10.0)


def test_an_inanimate_object_holding_e1_is_mapped_at_once_and_covers_its_surface() -> None:
    m = StaticObjectMap(StaticMapParameters(static_time=10.0))  # no waiting for inanimate ones
    wall = UnexpectedObject(0.15, (0.3, 0.0, 0.0), static=True)
    person = UnexpectedObject(0.15, (0.0, 0.3, 0.0))  # not marked static: never mapped here
    assert m.update_inanimate([wall, person], stopped_by_e1=False, d_stop=0.2) == 0
    assert m.update_inanimate([wall, person], stopped_by_e1=True, d_stop=0.2) == 1
    assert m.update_inanimate([wall], stopped_by_e1=True, d_stop=0.2) == 0  # once
    far = UnexpectedObject(0.35, (0.5, 0.0, 0.0), static=True)  # 0.35 >= d_stop + 0.1
    assert m.update_inanimate([far], stopped_by_e1=True, d_stop=0.2) == 0
    (disc,) = m.shapes
    assert disc.radius < 0.05  # a surface point: footstep adaptation adds lambda + rho
    # its closest point slides 8 cm along the surface: still the mapped object (within the
    # 0.1 m disc_radius); 15 cm: a part of the surface not mapped yet
    slid = UnexpectedObject(0.16, (0.3, 0.08, 0.0), static=True)
    beyond = UnexpectedObject(0.17, (0.3, 0.15, 0.0), static=True)
    assert m.unexpected([slid], 10.0) == ((), 10.0)
    assert m.unexpected([beyond], 10.0) == ((beyond,), 0.17)


def test_bad_parameters() -> None:
    with pytest.raises(ParameterError):
        StaticMapParameters(static_speed=0.0)
    with pytest.raises(ParameterError):
        StaticMapParameters(release_margin=-0.1)
