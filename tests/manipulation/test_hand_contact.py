"""Measured hand contact (plants/mujoco/hand_contact.py): NAO's left hand resting on the table
(tests/manipulation/rig.py)."""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.errors import UnknownChoiceError
from coexistence.plants.mujoco.hand_contact import hand_contact_force, subtree_geoms

from .rig import HAND_OFFSET, TABLE, VIA, contact_settings, make_rig

POINT = np.array([0.15, 0.05, TABLE.height + HAND_OFFSET])


@pytest.fixture(scope="module")
def pressed():
    rig = make_rig(contact_settings())
    free = rig.contact()
    rig.move([VIA, POINT + np.array([0.0, 0.06, 0.02]), POINT])
    for _ in range(100):  # 6 mm into the table: about 2 N
        rig.step(POINT - [0.0, 0.0, 0.006])
    return rig, free


def test_no_contact_reads_zero(pressed):
    _, free = pressed
    assert free.normal_force == 0.0 and not free.in_contact and free.geom is None
    assert np.all(np.isnan(free.point))
    np.testing.assert_array_equal(free.force, np.zeros(3))


def test_pressing_hand_feels_the_table_pushing_up(pressed):
    rig, _ = pressed
    contact = rig.contact()
    assert contact.in_contact and contact.geom == rig.table_geom
    assert 1.0 < contact.normal_force < 5.0
    # the table pushes the hand up; sideways only by friction
    assert contact.force[2] == pytest.approx(contact.normal_force, rel=0.02)
    assert np.linalg.norm(contact.force[:2]) < 0.3 * contact.normal_force
    assert contact.point[2] == pytest.approx(TABLE.height, abs=1e-3)
    assert np.linalg.norm(contact.point[:2] - POINT[:2]) < 0.03


def test_the_feet_carry_the_weight_the_hand_does_not(pressed):
    rig, _ = pressed
    contact = rig.contact()
    state = rig.sim.state()
    feet = state.feet.left_force + state.feet.right_force
    assert feet + contact.force[2] == pytest.approx(rig.sim.weight, rel=0.01)


def test_other_geoms_and_bodies(pressed):
    rig, _ = pressed
    floor = rig.sim.scene.floor_geom
    assert hand_contact_force(rig.sim, "LForeArm", {floor}).normal_force == 0.0
    anything = hand_contact_force(rig.sim, "LForeArm")
    assert anything.normal_force == pytest.approx(rig.contact().normal_force)
    model = rig.sim.model
    assert subtree_geoms(model, model.body("l_wrist").id) < subtree_geoms(
        model, model.body("LForeArm").id
    )
    with pytest.raises(UnknownChoiceError, match="l_wrist"):
        hand_contact_force(rig.sim, "no_such_hand")
