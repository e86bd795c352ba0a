"""The head task generator (thesis sec. 4.5.1) with visual tracking (sec. 6.2).

Every control period it turns the supervisor's output and the head camera's latest image into a
gaze point (m, world) for the kinematic controller's gaze task, in this order:

1. visual tracking requested (:class:`~coexistence.safety.HeadTarget`) and the camera sees an
   unexpected object: image-based visual servoing on the closest detection (mode ``IMAGE``,
   :mod:`coexistence.behaviors.visual_tracking`): the law's pan/tilt rates, computed at each
   new image from the image error and the camera's orientation, are integrated over the image
   period into the commanded optical axis (seeded with the camera's axis when tracking
   starts: the command is continuous), and the gaze point is put ``gaze_distance`` along it;
   between images the point is held. Integrating the command, rather than turning the
   measured axis, keeps the loop gain lambda despite the head's tracking lag; the command
   restarts from the camera's axis when they are more than :data:`WINDUP_ANGLE` apart (the
   head stopped at a joint limit);
2. visual tracking requested, nothing in the image (the object is outside the field of view, or
   the robot has no camera): look at the object's perceived position (mode ``PERCEIVED``),
   which brings it into the image;
3. idle with no behavior: scan the environment ("be on the lookout", mode ``SCAN``), sweeping
   +-``scan_amplitude`` rad about the feet heading every ``scan_period`` s at ``gaze_distance``;
4. otherwise look ahead (mode ``AHEAD``, no gaze point: the robot's default gaze).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from coexistence.behaviors.visual_tracking import (
    VisualServoParameters,
    gaze_correction,
    gaze_point,
    image_error,
    next_gaze_direction,
)
from coexistence.errors import require_positive
from coexistence.framework.body import CameraView
from coexistence.safety import HeadTarget, RobotState, SupervisorOutput

FloatArray = NDArray[np.float64]

#: Head scan while idle: amplitude (rad) and period (s).
SCAN_AMPLITUDE = math.pi / 4
SCAN_PERIOD = 8.0


WINDUP_ANGLE = 0.35
"""Anti-windup: the commanded optical axis restarts from the camera's when they are this far
apart (rad), e.g. at the neck's yaw limit."""


class HeadMode(Enum):
    """What the head did in a period (module docstring)."""

    IMAGE = "image"
    PERCEIVED = "perceived"
    SCAN = "scan"
    AHEAD = "ahead"


@dataclass(frozen=True)
class HeadStep:
    """One period of the head task generator.

    Attributes:
        point: gaze point (3,) (m, world), None to look ahead.
        mode: which rule of the module docstring produced it.
        image_error: the tracked detection's normalized image error (x, y) (dimensionless,
            image-plane coordinates over the focal length), None outside ``IMAGE``.
        image_error_px: the same in pixels (u - c_u, v - c_v), None outside ``IMAGE``.
    """

    point: FloatArray | None
    mode: HeadMode
    image_error: tuple[float, float] | None = None
    image_error_px: tuple[float, float] | None = None


@dataclass(frozen=True)
class HeadSettings:
    """The head task generator's parameters: the visual-servoing law, the gaze distance (m)
    and the idle scan (amplitude rad, period s)."""

    servo: VisualServoParameters = field(default_factory=VisualServoParameters)
    gaze_distance: float = 2.0
    scan_amplitude: float = SCAN_AMPLITUDE
    scan_period: float = SCAN_PERIOD

    def __post_init__(self) -> None:
        require_positive("gaze_distance (m)", self.gaze_distance)
        require_positive("scan_period (s)", self.scan_period)


class HeadTaskGenerator:
    """The head task generator (module docstring). Mutable: the last image used and the
    gaze point held between images."""

    def __init__(self, settings: HeadSettings | None = None) -> None:
        self.settings = settings or HeadSettings()
        self._image_time: float | None = None
        self._held: HeadStep | None = None
        self._axis: FloatArray | None = None  # the commanded optical axis (world, unit)

    def step(
        self,
        t: float,
        out: SupervisorOutput,
        view: CameraView | None,
        centre: FloatArray,
        heading: float,
    ) -> HeadStep:
        """The gaze of the period at ``t`` (s) from the supervisor output, the camera's latest
        view (None without a camera), the robot's ground position ``centre`` (2,) (m, world)
        and its heading (rad)."""
        s = self.settings
        request = out.request(HeadTarget)
        if request is not None:
            if view is not None and view.detections:
                return self._servo(view)
            self._held, self._axis = None, None
            if request.position is not None:
                return HeadStep(np.array(request.position, dtype=float), HeadMode.PERCEIVED)
        else:
            self._held, self._axis = None, None
        if out.state is RobotState.IDLE and not out.behaviors:
            angle = heading + s.scan_amplitude * math.sin(2.0 * math.pi * t / s.scan_period)
            point = np.array([
                centre[0] + s.gaze_distance * math.cos(angle),
                centre[1] + s.gaze_distance * math.sin(angle),
                0.5,
            ])  # fmt: skip
            return HeadStep(point, HeadMode.SCAN)
        return HeadStep(None, HeadMode.AHEAD)

    def _servo(self, view: CameraView) -> HeadStep:
        """IBVS on the closest detection at a new image; the held point otherwise."""
        if self._held is not None and self._image_time == view.time:
            return self._held
        period = 0.0 if self._image_time is None else view.time - self._image_time
        self._image_time = view.time
        target = view.detections[0]
        u, v = target.centroid
        error = image_error((u, v), view)
        rotation = np.asarray(view.rotation, dtype=float)
        measured = -rotation[:, 2]
        if self._axis is None or period <= 0.0:  # the first image: hold the optical axis
            self._axis = measured
        else:
            if float(self._axis @ measured) < math.cos(WINDUP_ANGLE):
                self._axis = measured  # the head could not follow (a joint limit): no windup
            correction = gaze_correction(error, rotation, self.settings.servo)
            self._axis = next_gaze_direction(_looking_along(self._axis), correction, period)
        point = gaze_point(view.position, self._axis, self.settings.gaze_distance)
        px = (u - 0.5 * view.width, v - 0.5 * view.height)
        self._held = HeadStep(point, HeadMode.IMAGE, (float(error[0]), float(error[1])), px)
        return self._held


def _looking_along(axis: FloatArray) -> FloatArray:
    """The rotation (3, 3) of a level MuJoCo camera (x right, y up, looking along -z) whose
    optical axis is ``axis`` (3,) (world, not vertical)."""
    d = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    right = np.cross(d, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    return np.column_stack([right, np.cross(right, d), -d])
