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
from coexistence.sim.scenario import SafeFallSection, StopActionsSection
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
    much harder. With the motors' torque limits (issue 14) the stiff arm's force is capped by
    its motors: measured 16.5 N compliant against 27.0 N stiff (12.2 against 40.4 N without
    the limits), so the bound is 0.7 of the stiff force."""
    compliant = run_shipped("estop_idle_contact_arm").metrics_json()
    scenario = run_shipped("estop_idle_contact_arm").scenario
    stiff = run_scenario(
        dataclasses.replace(scenario, stop_actions=StopActionsSection(a2_stiffness=1.0))
    ).metrics_json()
    assert compliant["max_person_contact_force_n"] < 0.7 * stiff["max_person_contact_force_n"]
    assert compliant["fell"] is False
    assert stiff["max_r_fall"] > compliant["max_r_fall"]


def test_scaling_manipulation_meets_its_expectations() -> None:
    _meets_expectations("scaling_manipulation")


def test_scaling_slows_the_hand_and_lowers_its_force_while_the_person_is_near() -> None:
    """Measured, not commanded: the hand's mean speed over the periods with s < 1 is below
    its mean at s = 1, and its force is lowest where the scale factor is lowest (the person
    closest), against the run's own force at s = 1."""
    result = run_shipped("scaling_manipulation")
    m = result.metrics_json()
    assert m["mean_hand_speed_scaled_mps"] < 0.75 * m["mean_hand_speed_unscaled_mps"]
    extra, t = result.recording.extra, result.recording.t
    scale, force = extra["scale_factor"], extra["hand_force"]
    pressing = t > 6.0
    low = pressing & (scale < 0.2)
    full = pressing & (scale >= 1.0)
    assert low.sum() > 50 and full.sum() > 100
    assert np.mean(force[low]) < 0.5 * np.mean(force[full])
    assert np.max(force[low]) <= 0.2 * 4.0 + 0.75  # s * max_force + the documented lag


def test_add_contact_table_meets_its_expectations() -> None:
    _meets_expectations("add_contact_table")


def test_the_hand_contact_lowers_r_fall_and_is_withdrawn_after_the_lean() -> None:
    result = run_shipped("add_contact_table")
    m = result.metrics_json()
    assert m["r_fall_with_contact"] < 0.5 * m["r_fall_before_contact"]
    # the arm is back to its posture (no hand target) at the end, the robot idle, upright
    t = result.recording.t
    force = result.recording.extra["hand_force"]
    assert np.max(force[t > 16.0]) < 0.1


def test_safe_fall_push_meets_its_expectations() -> None:
    _meets_expectations("safe_fall_push")


def test_safe_fall_lowers_the_head_impact_and_keeps_clear_of_the_person() -> None:
    """The same push without the behavior (the standing task keeps commanding until the fall
    is detected, then the set points are held): the head hits the floor faster and the body
    lands closer to the bystander."""
    result = run_shipped("safe_fall_push")
    with_behavior = result.metrics_json()
    without = run_scenario(
        dataclasses.replace(result.scenario, safe_fall=SafeFallSection(enabled=False))
    ).metrics_json()
    assert with_behavior["safe_fall_started_s"] is not None
    assert without["safe_fall_started_s"] is None
    assert with_behavior["head_impact_speed_mps"] < without["head_impact_speed_mps"]
    assert (
        with_behavior["min_person_clearance_after_fall_m"]
        > without["min_person_clearance_after_fall_m"]
    )
    assert with_behavior["fall_time_s"] is not None  # the fall was real, not a false alarm
    assert with_behavior["safe_fall_started_s"] < with_behavior["fall_time_s"]


A1_SCENARIO = """
[scenario]
name = "a1_person_too_close"
robot = "nao"
duration = 6.0
model = "fullbody"

[thresholds]
d_stop = 0.5
d_evasion = 0.6
d_footstep = 0.6
d_track = 2.0

[supervisor]
approach_rate = 5.0

[visual_tracking]
camera = false

[perception]
noise_std = 0.0

[[humans]]
name = "visitor"
motion = "waypoints"
start = [1.5, 0.0]
waypoints = [[0.7, 0.0]]
speed = 0.4
start_time = 0.5
"""


def test_a1_from_idle_folds_the_arms() -> None:
    """A person inside d_stop while idle (E1): stop action A1, the arms fold (the folded
    posture of the robot constants is reached within a few hundredths of a radian)."""
    import tomllib

    from coexistence.sim.scenario import parse_scenario

    scenario = parse_scenario(tomllib.loads(A1_SCENARIO), source="<a1>")
    result = run_scenario(scenario)
    m = result.metrics_json()
    assert "stopping" in m["states_visited"]
    assert m["a1_fold_error_rad"] is not None and m["a1_fold_error_rad"] < 0.05
    assert m["fell"] is False


def test_tracking_head_on_jvrc1_meets_the_same_expectations() -> None:
    """JVRC-1's neck turns +-70 deg only: the gaze is kept within it (beyond, the IK twisted
    the waist and legs and the robot fell), so the person at 90 deg is off-centre at the end."""
    scenario = run_shipped("tracking_head").scenario
    jvrc1 = dataclasses.replace(
        scenario, scenario=dataclasses.replace(scenario.scenario, robot="jvrc1")
    )
    result = run_scenario(jvrc1)
    verdicts = check_expectations(jvrc1.expect, result.metrics_json(), result.timeline)
    failed = [f"{v.expectation}: {v.detail}" for v in verdicts if not v.passed]
    assert not failed, failed
