"""The simulation's pushes: a force held over its duration, ramped in over its rise time."""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.plants.mujoco.scene import build_scene
from coexistence.plants.mujoco.simulation import FullBodySimulation
from coexistence.robots import get_fullbody


def test_the_push_force_ramps_in_then_holds_then_stops() -> None:
    sim = FullBodySimulation(build_scene(get_fullbody("nao")))
    torso = sim.scene.torso_body
    sim.push(np.array([8.0, 0.0, 0.0]), 0.1, start=0.0, rise_time=0.04)
    applied = []
    targets = sim.data.ctrl.copy()
    for _ in range(12):  # 12 periods of 10 ms, the force read after each
        sim.step(targets)
        applied.append(sim.data.xfrc_applied[torso, 0])
    # the last physics step of period k starts at t = 10k + 9 ms
    expected = [8.0 * min(1.0, (0.01 * k + 0.009) / 0.04) if k < 10 else 0.0 for k in range(12)]
    np.testing.assert_allclose(applied[:9], expected[:9], atol=1e-9)
    assert applied[10] == pytest.approx(0.0) and applied[11] == pytest.approx(0.0)
