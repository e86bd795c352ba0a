"""The chapter 6 behaviors on the full body, as shipped scenarios (slow suite): each scenario
meets its own ``[[expect]]`` list, and the behavior is compared with the run without it where
that is the point (A2 compliance, safe fall)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coexistence.framework.head import HeadMode
from coexistence.sim.expectations import check_expectations
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import StopActionsSection
from tests.sim.shipped import run_shipped

pytestmark = pytest.mark.slow


def _meets_expectations(name: str) -> dict[str, object]:
    result = run_shipped(name)
    verdicts = check_expectations(result.scenario.expect, result.metrics_json(), result.timeline)
    failed = [f"{v.expectation}: {v.detail}" for v in verdicts if not v.passed]
    assert not failed, failed
    return result.metrics_json()


def test_tracking_head_meets_its_expectations() -> None:
    metrics = _meets_expectations("tracking_head")
    assert metrics["tracking_error_p90_px"] is not None


def test_tracking_head_centres_the_person_in_the_image_once_she_stands_still() -> None:
    """Independent of the servo's own error signal: while the person stands still (21-25.9 s)
    the head's image error converges to a few pixels (the NAO camera sits 1.2 deg below the
    gaze site, about 2.6 px at 160 x 120), far below the error when tracking starts."""
    result = run_shipped("tracking_head")
    t = result.recording.t
    error = result.recording.extra["head_error_px"]
    mode = result.recording.extra["head_mode"]
    image = mode == list(HeadMode).index(HeadMode.IMAGE)
    still = image & (t > 22.0) & (t < 25.9)
    assert still.sum() > 100
    assert np.median(error[still]) < 5.0
    start = image & (t < 7.0)
    assert np.max(error[start]) > 2.0 * np.median(error[still])


def test_estop_idle_contact_arm_meets_its_expectations() -> None:
    _meets_expectations("estop_idle_contact_arm")


def test_a2_compliance_lowers_the_contact_force_and_keeps_the_robot_up() -> None:
    """The same poke with the arm kept stiff (a2_stiffness = 1): the pole pushes on the arm
    much harder, and the robot is pushed over."""
    compliant = run_shipped("estop_idle_contact_arm").metrics_json()
    scenario = run_shipped("estop_idle_contact_arm").scenario
    stiff = run_scenario(
        dataclasses.replace(scenario, stop_actions=StopActionsSection(a2_stiffness=1.0))
    ).metrics_json()
    assert compliant["max_person_contact_force_n"] < 0.5 * stiff["max_person_contact_force_n"]
    assert compliant["fell"] is False
    assert stiff["max_r_fall"] > compliant["max_r_fall"]
