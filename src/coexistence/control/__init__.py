"""Kinematic control (thesis sec. 4.5): task generators and whole-body differential IK."""

from coexistence.control.kinematic_controller import ControllerWeights, KinematicController
from coexistence.control.references import (
    ArmPosture,
    HandTarget,
    HandTargets,
    JointCommand,
    WholeBodyReference,
)

__all__ = [
    "ArmPosture",
    "ControllerWeights",
    "HandTarget",
    "HandTargets",
    "JointCommand",
    "KinematicController",
    "WholeBodyReference",
]
