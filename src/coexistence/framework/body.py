"""What the loop exchanges with the robot beyond locomotion (thesis Fig. 4.5): the sensing the
chapter 6 behaviors read and the command of the head, hands and the stop/fall realisations.

Sensing (robot -> loop), each optional (the reduced model has none of it):

- :class:`ArmSensing`: the shoulders and hands of both arms and the hand contact forces;
- a camera view (:class:`CameraView`, structural): the head camera's detections of unexpected
  objects with the camera pose and intrinsics, for image-based visual tracking (sec. 6.2);
- a balance sample for the r_fall estimate
  (:class:`coexistence.perception.fall_risk.BalanceSample`).

Command (loop -> robot), :class:`BodyCommand`, one per control period: the hand targets of the
manipulation task generator (velocity/force scaling sec. 6.3, add contact sec. 6.4), the stop
action being performed (A1: fold the arms; A2: lower the stiffness of the touched chain while the
rest holds its pose; sec. 4.3.1) and the safe-fall plan once falling (sec. 6.1).

Frames: world positions in m; the full body maps them to its frame of the plan itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from coexistence.behaviors.safe_fall import FallPlan
from coexistence.behaviors.visual_tracking import PinholeIntrinsics
from coexistence.errors import finite_vector
from coexistence.safety import KinematicChain, StopAction

FloatArray = NDArray[np.float64]


class Hand(Enum):
    """Which hand a manipulation or contact task uses."""

    LEFT = "left"
    RIGHT = "right"


@dataclass(frozen=True)
class ArmSensing:
    """The arms now (m, world; N).

    Attributes:
        shoulder: shoulder positions (3,) per hand (the base of the reach).
        hand: hand-frame positions (3,) per hand.
        force: normal force (N) of each hand's contacts with the scene (>= 0).
        reach: the arm's usable reach from the shoulder (m).
        contact_offset: height of the hand frame above a surface the hand touches (m).
        load: the total contact force on each hand (3,) (N, world); its horizontal part is
            what a table contact holds against (friction).
    """

    shoulder: dict[Hand, FloatArray]
    hand: dict[Hand, FloatArray]
    force: dict[Hand, float]
    reach: float
    contact_offset: float = 0.0
    load: dict[Hand, FloatArray] = field(default_factory=dict)


class Detection(Protocol):
    """One detected object in the head camera's image (see sim.mujoco.head_camera)."""

    @property
    def centroid(self) -> tuple[float, float]: ...

    @property
    def depth(self) -> float: ...


class CameraView(PinholeIntrinsics, Protocol):
    """The head camera's latest image as the head task generator reads it: detections of
    unexpected objects, closest first; the camera pose (world; MuJoCo camera frame: looks along
    -z, y up) and intrinsics (px: width, height, focal) at the time of the image."""

    @property
    def time(self) -> float: ...

    @property
    def detections(self) -> Sequence[Detection]: ...

    @property
    def position(self) -> FloatArray: ...

    @property
    def rotation(self) -> FloatArray: ...


@dataclass(frozen=True)
class HandSetPoint:
    """A hand target for the end of the period: ``position`` (3,) (m, world) of ``hand``."""

    hand: Hand
    position: FloatArray

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "position", finite_vector("HandSetPoint.position", self.position, 3)
        )


@dataclass(frozen=True)
class BodyCommand:
    """The non-locomotion commands of one period (module docstring).

    Attributes:
        hands: hand targets (empty: the arms keep their posture).
        stop_action: the stop action being performed (None when not stopping).
        compliant_chain: for A2, the chain whose stiffness is lowered (None: hold the pose).
        safe_fall: the fall plan once the safe fall runs (the robot's fall controller takes
            over from the locomotion output).
    """

    hands: tuple[HandSetPoint, ...] = ()
    stop_action: StopAction | None = None
    compliant_chain: KinematicChain | None = None
    safe_fall: FallPlan | None = None


NO_COMMAND = BodyCommand()
