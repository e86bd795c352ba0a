"""Kinematic control (thesis sec. 4.5): task generators and whole-body differential IK."""

from coexistence.control.kinematic_controller import ControllerWeights, KinematicController
from coexistence.control.references import ArmPosture, JointCommand, WholeBodyReference

__all__ = [
    "ArmPosture",
    "ControllerWeights",
    "JointCommand",
    "KinematicController",
    "WholeBodyReference",
]
