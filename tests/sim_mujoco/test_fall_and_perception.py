"""Fall detection under pushes; distances and unexpected contacts; the ZMP formula."""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.errors import ParameterError, UnknownChoiceError
from coexistence.plants.mujoco import FallReason, PersonSpec, SceneSpec
from coexistence.plants.mujoco.state import measure_zmp
from coexistence.robots import fullbody_names

from .loop import make_rig

# Impulse of the push (N s per kg of robot): 0.05 is absorbed, 1.5 knocks it over.
GENTLE, HARD = 0.05, 1.5


@pytest.mark.parametrize("name", fullbody_names())
def test_hard_push_is_detected_as_a_fall_and_gentle_one_is_not(name):
    rig = make_rig(name)
    mass = rig.sim.weight / 9.81
    hold = rig.controller.standing_reference(rig.q)
    rig.run(0.2, lambda t: hold)
    rig.sim.push(np.array([0.0, GENTLE * mass / 0.1, 0.0]), 0.1)
    assert not any(s.fell for s in rig.run(1.0, lambda t: hold))
    rig.sim.push(np.array([-HARD * mass / 0.1, 0.0, 0.0]), 0.1)
    states = rig.run(2.0, lambda t: hold)
    assert states[-1].fell
    first = next(s for s in states if s.fell)
    assert first.fall_reason in set(FallReason)
    assert all(s.fell for s in states[states.index(first) :])  # latched


def test_push_is_validated():
    rig = make_rig("nao")
    with pytest.raises(ParameterError):
        rig.sim.push(np.zeros(2), 0.1)
    with pytest.raises(ParameterError):
        rig.sim.push(np.zeros(3), 0.0)


def test_distances_and_unexpected_contact_with_a_person():
    spec = SceneSpec(people=(PersonSpec("walker", (1.0, 0.0), radius=0.2, height=1.0),))
    rig = make_rig("nao", spec)
    hold = rig.controller.standing_reference(rig.q)
    rig.run(0.05, lambda t: hold)
    d = rig.sim.distances()["walker"]
    # the robot's front (toes, about 0.1 m ahead of the CoM) to the capsule's surface
    assert 0.6 < d < 0.75
    assert rig.sim.unexpected_contacts() == ()
    rig.sim.set_person_position("walker", np.array([0.25, 0.0]))  # into the torso
    rig.run(0.03, lambda t: hold)
    contacts = rig.sim.unexpected_contacts()
    assert contacts and any(c.other == "person_walker" for c in contacts)
    assert any(c.upper_body for c in contacts)
    assert rig.sim.distances()["walker"] < 0.0
    with pytest.raises(UnknownChoiceError, match="walker"):
        rig.sim.set_person_position("nobody", np.zeros(2))


def test_zmp_formula_on_synthetic_forces():
    # two vertical forces: 30 N at x = 0, 10 N at x = 0.2 -> CoP at x = 0.05
    contacts = [
        (0, np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.0, 30.0])),
        (0, np.array([0.2, 0.1, 0.0]), np.array([0.0, 0.0, 10.0])),
    ]
    np.testing.assert_allclose(measure_zmp(contacts), [0.05, 0.025])
    # a tangential force applied below the floor plane shifts the CoP: x = -(z fx) / fz
    below = [(0, np.array([0.0, 0.0, -0.01]), np.array([5.0, 0.0, 10.0]))]
    np.testing.assert_allclose(measure_zmp(below), [0.005, 0.0])
    assert measure_zmp([]) is None


@pytest.mark.parametrize("name", fullbody_names())
def test_non_foot_body_on_floor_is_a_fall(name):
    rig = make_rig(name)
    qpos = rig.sim.scene.stand_qpos.copy()
    qpos[2] = 0.3 * rig.controller.robot.standing_com_height  # dropped low
    rig.sim.reset(qpos)
    rig.sim.step(rig.controller.actuator_targets(qpos))
    state = rig.sim.state()
    assert state.fell and state.fall_reason is FallReason.ROOT_TOO_LOW
