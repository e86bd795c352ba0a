"""The head task generator: idle scan, perceived-position fallback, and image-based servoing
whose closed loop (an ideal pan/tilt camera following the commanded axis) centres a static
target with the law's exponential rate."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from coexistence.behaviors.visual_tracking import MJ_TO_VISION, VisualServoParameters
from coexistence.framework.head import HeadMode, HeadSettings, HeadTaskGenerator, _looking_along
from coexistence.safety import Behavior, HeadTarget, RobotState, SupervisorOutput

W, H, FOCAL = 160, 120, 137.0


def _output(state: RobotState, requests=(), behaviors=frozenset()) -> SupervisorOutput:
    return SupervisorOutput(0.0, state, frozenset(behaviors), tuple(requests), (), 0.5, 1.0, ())


@dataclass(frozen=True)
class _Detection:
    centroid: tuple[float, float]
    depth: float


@dataclass(frozen=True)
class _View:
    time: float
    detections: tuple[_Detection, ...]
    position: np.ndarray
    rotation: np.ndarray
    width: int = W
    height: int = H
    focal: float = FOCAL


def _project(point: np.ndarray, position: np.ndarray, rotation: np.ndarray) -> tuple[float, float]:
    """Pinhole projection (u, v) px of a world point by a MuJoCo-frame camera."""
    p = (rotation @ MJ_TO_VISION).T @ (point - position)
    return (W / 2 + FOCAL * p[0] / p[2], H / 2 + FOCAL * p[1] / p[2])


def test_idle_without_behaviors_scans_about_the_heading() -> None:
    head = HeadTaskGenerator(HeadSettings(gaze_distance=2.0, scan_amplitude=0.5, scan_period=8.0))
    step = head.step(2.0, _output(RobotState.IDLE), None, np.zeros(2), 0.3)
    assert step.mode is HeadMode.SCAN
    angle = math.atan2(step.point[1], step.point[0])
    assert angle == pytest.approx(0.3 + 0.5 * math.sin(2 * math.pi * 2.0 / 8.0))
    assert math.hypot(step.point[0], step.point[1]) == pytest.approx(2.0)


def test_tracking_without_an_image_looks_at_the_perceived_position() -> None:
    head = HeadTaskGenerator()
    request = HeadTarget(1.0, (1.0, 2.0, 0.8))
    step = head.step(0.0, _output(RobotState.IDLE, [request], {Behavior.VISUAL_TRACKING}),
                     None, np.zeros(2), 0.0)  # fmt: skip
    assert step.mode is HeadMode.PERCEIVED
    np.testing.assert_allclose(step.point, [1.0, 2.0, 0.8])


def test_locomotion_without_tracking_looks_ahead() -> None:
    step = HeadTaskGenerator().step(0.0, _output(RobotState.LOCOMOTION), None, np.zeros(2), 0.0)
    assert step.mode is HeadMode.AHEAD and step.point is None


@pytest.mark.parametrize("target", [(3.0, 1.0, 0.3), (2.0, -1.5, 1.2), (4.0, 0.2, -0.4)])
def test_image_servoing_centres_a_static_target_at_the_law_rate(target) -> None:
    """The camera turns to the commanded axis exactly at each image (30 Hz); the image error
    then decays like exp(-lambda t) (lambda = 3 /s, rates below the limit after the start)."""
    gain, period = 3.0, 1.0 / 30.0
    head = HeadTaskGenerator(HeadSettings(servo=VisualServoParameters(gain=gain, max_rate=10.0)))
    position = np.array([0.0, 0.0, 0.5])
    rotation = _looking_along(np.array([1.0, 0.0, 0.0]))
    point = np.array(target)
    request = HeadTarget(1.0, tuple(point))
    out = _output(RobotState.IDLE, [request], {Behavior.VISUAL_TRACKING})
    errors = []
    for k in range(61):
        t = k * period
        view = _View(t, (_Detection(_project(point, position, rotation), 3.0),), position, rotation)
        step = head.step(t, out, view, np.zeros(2), 0.0)
        assert step.mode is HeadMode.IMAGE
        errors.append(math.hypot(*step.image_error))
        axis = step.point - position
        rotation = _looking_along(axis)
        # between images the point is held
        assert head.step(t + 0.01, out, view, np.zeros(2), 0.0).point is step.point
    # exponential decay from the second image on (the first one only seeds the axis)
    expected = errors[1] * math.exp(-gain * 59 * period)
    assert errors[60] == pytest.approx(expected, rel=0.25, abs=2e-3)
    assert errors[60] < 0.05 * errors[0]
