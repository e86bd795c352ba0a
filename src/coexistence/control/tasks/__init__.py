"""Task generators of the kinematic controller, one per module (thesis sec. 4.5).

Each wraps one mink task and sets its target from a
:class:`~coexistence.control.references.WholeBodyReference` at every step.
"""

from coexistence.control.tasks.com_task import CenterOfMassTask
from coexistence.control.tasks.coupling_task import JointCouplingTask
from coexistence.control.tasks.foot_task import FootTask
from coexistence.control.tasks.gaze_task import GazeTask
from coexistence.control.tasks.hand_task import HandTask
from coexistence.control.tasks.posture_task import ArmsAndRestPostureTask
from coexistence.control.tasks.torso_task import TorsoUprightTask

__all__ = [
    "ArmsAndRestPostureTask",
    "CenterOfMassTask",
    "FootTask",
    "GazeTask",
    "HandTask",
    "JointCouplingTask",
    "TorsoUprightTask",
]
