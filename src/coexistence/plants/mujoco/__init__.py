"""MuJoCo full-body simulation: static scene, mutable simulation, state feedback, perception,
offscreen rendering."""

from coexistence.plants.mujoco.perception import UnexpectedContact
from coexistence.plants.mujoco.scene import (
    BoxSpec,
    CylinderSpec,
    FullBodyScene,
    PersonSpec,
    SceneSpec,
    build_scene,
    wall,
)
from coexistence.plants.mujoco.simulation import FullBodySimulation, Push
from coexistence.plants.mujoco.state import FallReason, FootContact, RobotState

__all__ = [
    "BoxSpec",
    "CylinderSpec",
    "FallReason",
    "FootContact",
    "FullBodyScene",
    "FullBodySimulation",
    "PersonSpec",
    "Push",
    "RobotState",
    "SceneSpec",
    "UnexpectedContact",
    "build_scene",
    "wall",
]
