"""Closed loop used by these tests: IK (open loop on its own configuration) + physics."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from coexistence.control import KinematicController, WholeBodyReference
from coexistence.plants.mujoco import FullBodySimulation, RobotState, SceneSpec, build_scene
from coexistence.robots import get_fullbody


@dataclass
class Rig:
    sim: FullBodySimulation
    controller: KinematicController
    q: np.ndarray

    def run(
        self, duration: float, reference: Callable[[float], WholeBodyReference]
    ) -> list[RobotState]:
        """Step for ``duration`` (s) with ``reference(t)``; the states after each period."""
        period = self.controller.robot.control_period
        states = []
        for _ in range(round(duration / period)):
            t = self.sim.time + period
            command = self.controller.step(self.q, reference(t), period)
            self.q = command.q
            self.sim.step(command)
            states.append(self.sim.state())
        return states


def make_rig(name: str, spec: SceneSpec | None = None) -> Rig:
    robot = get_fullbody(name)
    scene = build_scene(robot, spec)
    sim = FullBodySimulation(scene)
    return Rig(sim, KinematicController(robot, scene.model), sim.data.qpos.copy())


def smooth(t: float, t0: float, t1: float) -> float:
    """0 before t0, 1 after t1, a C1 cubic in between."""
    s = min(1.0, max(0.0, (t - t0) / (t1 - t0)))
    return s * s * (3.0 - 2.0 * s)
