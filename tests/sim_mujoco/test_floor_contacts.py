"""The simulation's robot-floor contacts: computed once per step and shared by the fall check and
the state (``FullBodySimulation.floor_contacts``), against a plain per-contact reference."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from coexistence.plants.mujoco import state
from coexistence.plants.mujoco.scene import build_scene
from coexistence.plants.mujoco.simulation import FullBodySimulation
from coexistence.robots import get_fullbody


def reference_contacts(sim: FullBodySimulation) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """Every robot-floor contact read one ``data.contact[i]`` at a time (the obvious loop)."""
    out = []
    force6 = np.zeros(6)
    floor = sim.scene.floor_geom
    for i in range(sim.data.ncon):
        c = sim.data.contact[i]
        if floor not in (c.geom1, c.geom2):
            continue
        robot, sign = (int(c.geom2), 1.0) if c.geom1 == floor else (int(c.geom1), -1.0)
        mujoco.mj_contactForce(sim.model, sim.data, i, force6)
        out.append((robot, c.pos.copy(), sign * (c.frame.reshape(3, 3).T @ force6[:3])))
    return out


@pytest.fixture(scope="module")
def sim() -> FullBodySimulation:
    return FullBodySimulation(build_scene(get_fullbody("nao")))


def assert_same(contacts, expected) -> None:
    assert len(contacts) == len(expected) > 0
    for (g, p, f), (g0, p0, f0) in zip(contacts, expected, strict=True):
        assert g == g0
        np.testing.assert_array_equal(p, p0)
        np.testing.assert_array_equal(f, f0)


def test_floor_contacts_are_the_reference_ones_and_renewed_every_step(sim) -> None:
    targets = sim.data.ctrl.copy()
    weights = []
    for _ in range(3):
        sim.step(targets)
        contacts = sim.floor_contacts()
        assert_same(contacts, reference_contacts(sim))
        assert_same(state.robot_floor_contacts(sim.scene, sim.data), contacts)
        assert sim.floor_contacts() is contacts  # cached within the period
        s = sim.state()
        zmp = state.measure_zmp(contacts)
        assert zmp is not None and s.zmp is not None
        np.testing.assert_array_equal(s.zmp, zmp)
        weights.append(s.feet.left_force + s.feet.right_force)
    # standing: the soles carry the weight (the cache was renewed, it holds the new forces)
    assert weights[-1] == pytest.approx(sim.weight, rel=0.05)
    sim.reset()
    assert_same(sim.floor_contacts(), reference_contacts(sim))


def test_held_set_points_are_applied_unchanged(sim) -> None:
    sim.reset()
    targets = sim.data.ctrl.copy() + 0.01
    sim.step(targets)
    np.testing.assert_array_equal(sim.data.ctrl, targets)
