"""The safe-fall controller on the simulated full body: the adapter between
:class:`~coexistence.control.fall_posture.FallPostureController` (the library's controller) and
the simulation: the actuated joints and ranges from the model, the non-foot floor contacts
(:func:`~coexistence.plants.mujoco.state.robot_floor_contacts`), the servo stiffness applied."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.behaviors.safe_fall import FallPlan
from coexistence.control.fall_posture import (
    ActuatedJoints,
    FallControllerSettings,
    FallPhase,
    FallPostureController,
    posture_targets,
)
from coexistence.errors import ParameterError
from coexistence.plants.mujoco.simulation import FullBodySimulation
from coexistence.plants.mujoco.state import robot_floor_contacts
from coexistence.robots.fullbody import FallPosture, FullBodyConstants

FloatArray = NDArray[np.float64]


def actuated_joints(simulation: FullBodySimulation) -> ActuatedJoints:
    """The model's actuated joints in actuator order, with their ranges (rad)."""
    model = simulation.model
    ids = model.actuator_trnid[:, 0]
    lower, upper = model.jnt_range[ids].T.copy()
    return ActuatedJoints(tuple(model.joint(int(j)).name for j in ids), lower, upper)


class FallController:
    """The fall controller driving ``simulation``'s servos (module docstring).

    Args:
        simulation: the simulation whose servos are commanded (and softened).
        robot: its full-body constants (the posture is ``robot.fall_posture``).
        settings: timing and compliance.
        posture: overrides the robot's posture table.
    """

    def __init__(
        self,
        simulation: FullBodySimulation,
        robot: FullBodyConstants,
        settings: FallControllerSettings | None = None,
        *,
        posture: FallPosture | None = None,
    ) -> None:
        if posture is None:
            if robot.fall_posture is None:
                raise ParameterError(f"robot {robot.name!r} has no fall posture")
            posture = robot.fall_posture
        self.simulation = simulation
        self.joints = actuated_joints(simulation)
        self.controller = FallPostureController(
            posture, self.joints, robot.control_period, settings
        )
        self._feet = set(simulation.scene.foot_geoms)

    @property
    def phase(self) -> FallPhase:
        return self.controller.phase

    @property
    def impact_time(self) -> float | None:
        """Simulated time (s) of the first non-foot floor contact."""
        return self.controller.impact_time

    @property
    def posture(self) -> FallPosture:
        return self.controller.posture

    @property
    def goal(self) -> FloatArray:
        return self.controller.goal

    def posture_targets(self, plan: FallPlan, targets_now: ArrayLike) -> FloatArray:
        """:func:`~coexistence.control.fall_posture.posture_targets` on this robot."""
        return posture_targets(plan, self.controller.posture, self.joints, targets_now)

    def start(self, plan: FallPlan, targets_now: ArrayLike) -> None:
        """Take over now with ``plan`` from the set points in force ``targets_now`` (nu,)."""
        command = self.controller.start(self.simulation.time, plan, targets_now)
        self.simulation.set_stiffness(None, command.stiffness)

    def step(self) -> FloatArray:
        """The actuator set points (nu,) for the next control period (softened at impact)."""
        sim = self.simulation
        contacts = robot_floor_contacts(sim.scene, sim.data)
        on_floor = any(g not in self._feet for g, _, _ in contacts)
        before = self.controller.phase
        command = self.controller.step(sim.time, on_floor)
        if self.controller.phase is not before:
            sim.set_stiffness(None, command.stiffness)
        return command.targets
