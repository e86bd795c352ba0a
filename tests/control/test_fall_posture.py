"""The library's fall controller (control/fall_posture.py), without a simulator: the posture
geometry, the joint-range clipping, the C1 time profile and the stiffness phases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coexistence.behaviors.safe_fall import FallPlan, PostureKind
from coexistence.control.fall_posture import (
    ActuatedJoints,
    FallControllerSettings,
    FallPhase,
    FallPostureController,
    posture_targets,
)
from coexistence.errors import LifecycleError, ParameterError
from coexistence.robots.fullbody import FallPosture

NAMES = ("lk", "rk", "la", "ra", "lhp", "rhp", "lhr", "rhr", "neck", "arm")
JOINTS = ActuatedJoints(NAMES, np.full(10, -2.0), np.full(10, 2.0))
POSTURE = FallPosture(
    knees=("lk", "rk"), ankles=("la", "ra"), hip_pitches=("lhp", "rhp"), hip_rolls=("lhr", "rhr"),
    crouch_forward=(1.0, -0.5, 0.3), crouch_backward=(1.5, -0.2, 0.1),
    crouch_sideways=(1.2, -0.4, 0.2), lateral_lean=0.25, knee_asymmetry=0.3,
    head_pitch="neck", head_up=-0.3, chin_tucked=0.4, brace={"arm": -1.0}, folded={"arm": 1.5},
)  # fmt: skip


def plan(kind: PostureKind, relative: float) -> FallPlan:
    return FallPlan(relative, relative, 0.0, 0.0, relative, kind, np.zeros(2), math.inf,
                    math.inf)  # fmt: skip


def test_the_trunk_pitch_is_minus_the_sum_of_the_leg_pitches() -> None:
    goal = posture_targets(plan(PostureKind.FORWARD, 0.0), POSTURE, JOINTS, np.zeros(10))
    index = {n: i for i, n in enumerate(NAMES)}
    for knee, ankle, hip in (("lk", "la", "lhp"), ("rk", "ra", "rhp")):
        assert goal[index[knee]] == pytest.approx(1.0)
        assert goal[index[ankle]] == pytest.approx(-0.5)
        # lean 0.3 forwards: -(hip + knee + ankle) = 0.3
        assert -(goal[index[hip]] + goal[index[knee]] + goal[index[ankle]]) == pytest.approx(0.3)
    assert goal[index["neck"]] == pytest.approx(-0.3) and goal[index["arm"]] == -1.0


def test_a_fall_to_the_left_bends_the_left_knee_deeper_and_rolls_the_hips_left() -> None:
    goal = posture_targets(plan(PostureKind.SIDEWAYS, math.pi / 2), POSTURE, JOINTS, np.zeros(10))
    assert goal[0] == pytest.approx(1.2 + 0.3) and goal[1] == pytest.approx(1.2 - 0.3)
    assert goal[6] == pytest.approx(0.25) and goal[7] == pytest.approx(0.25)
    assert goal[9] == 1.5  # arms folded


def test_targets_are_clipped_to_the_joint_ranges() -> None:
    narrow = ActuatedJoints(NAMES, np.full(10, -0.5), np.full(10, 0.5))
    goal = posture_targets(plan(PostureKind.BACKWARD, math.pi), POSTURE, narrow, np.zeros(10))
    assert np.all(goal <= 0.5) and np.all(goal >= -0.5)


def test_the_profile_reaches_the_posture_in_posture_time_and_softens_at_impact() -> None:
    settings = FallControllerSettings(posture_time=0.2, posture_stiffness=0.6,
                                      impact_stiffness=0.1)  # fmt: skip
    c = FallPostureController(POSTURE, JOINTS, 0.01, settings)
    with pytest.raises(LifecycleError):
        c.step(0.0, False)
    start = np.zeros(10)
    first = c.start(1.0, plan(PostureKind.FORWARD, 0.0), start)
    assert first.stiffness == 0.6 and np.array_equal(first.targets, start)
    half = c.step(1.09, False)  # end of this period: 0.1 s = half way, s = 0.5 of the cubic
    np.testing.assert_allclose(half.targets, 0.5 * c.goal, atol=1e-12)
    assert c.phase is FallPhase.POSTURE and half.stiffness == 0.6
    done = c.step(1.3, True)
    np.testing.assert_allclose(done.targets, c.goal, atol=1e-12)
    assert c.phase is FallPhase.IMPACT and done.stiffness == 0.1 and c.impact_time == 1.3
    with pytest.raises(LifecycleError):
        c.start(1.4, plan(PostureKind.FORWARD, 0.0), start)


def test_bad_inputs_are_refused() -> None:
    with pytest.raises(ParameterError, match="shape"):
        posture_targets(plan(PostureKind.FORWARD, 0.0), POSTURE, JOINTS, np.zeros(3))
    with pytest.raises(ParameterError, match="lower <= upper"):
        ActuatedJoints(("a",), np.array([1.0]), np.array([0.0]))
