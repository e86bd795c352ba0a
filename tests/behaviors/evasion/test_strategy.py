"""Tests of the move-back and move-aside strategies (n_eva, theta_eva)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.behaviors.evasion.direction import estimate_approach
from coexistence.behaviors.evasion.parameters import EvasionParameters
from coexistence.behaviors.evasion.strategy import (
    EvasionStrategy,
    candidate_headings,
    choose_evasion,
    predicted_clearance,
)
from coexistence.errors import UnknownChoiceError
from coexistence.robots.nao import NAO
from coexistence.world.motion import StraightLineMotion, observe

from .helpers import PERCEPTION, aimed_estimate

PARAMS = EvasionParameters.thesis(NAO)


@given(st.floats(-math.pi + 1e-6, math.pi))
def test_move_back_faces_the_obstacle(theta_obs: float) -> None:
    e = aimed_estimate(theta_obs)
    d = choose_evasion(EvasionStrategy.MOVE_BACK, e, PARAMS)
    assert d.theta_eva == pytest.approx(e.theta_obs, abs=1e-12)
    np.testing.assert_allclose(d.n_eva, e.n_obs, atol=1e-12)


@given(st.floats(-math.pi + 1e-6, math.pi))
def test_move_aside_is_perpendicular_and_recedes_behind(theta_obs: float) -> None:
    """For an obstacle aimed at the robot the side with the smaller turn is chosen (it is as
    good or better in predicted clearance), so the receding direction -n_eva is in the
    half-plane behind the robot (x <= 0)."""
    e = aimed_estimate(theta_obs)
    d = choose_evasion(EvasionStrategy.MOVE_ASIDE, e, PARAMS)
    assert float(d.n_eva @ e.n_obs) == pytest.approx(0.0, abs=1e-9)
    assert abs(d.theta_eva) <= math.pi / 2 + 1e-9
    assert float(-d.n_eva[0]) <= 1e-9
    candidates = candidate_headings(EvasionStrategy.MOVE_ASIDE, e.theta_obs)
    assert min(abs(d.theta_eva - c) for c in candidates) < 1e-12


def test_head_on_move_aside_turns_left_and_recedes_right() -> None:
    d = choose_evasion(EvasionStrategy.MOVE_ASIDE, aimed_estimate(0.0), PARAMS)
    assert d.theta_eva == pytest.approx(math.pi / 2)


def test_move_aside_leaves_the_side_the_course_passes_on() -> None:
    """An obstacle from the front passing 0.2 m to the robot's left: the robot recedes to its
    right, away from the course; mirrored, to its left."""
    motion = StraightLineMotion((2.5, 0.2), (-0.6, 0.0))
    e = estimate_approach(observe(motion, PERCEPTION), (0.0, 0.0, 0.0))
    d = choose_evasion(EvasionStrategy.MOVE_ASIDE, e, PARAMS)
    assert d.theta_eva == pytest.approx(math.pi / 2)  # heading +y, receding along -y
    other = predicted_clearance(-math.pi / 2, e, PARAMS)
    assert d.predicted_clearance > other + 0.1
    mirrored = StraightLineMotion((2.5, -0.2), (-0.6, 0.0))
    e = estimate_approach(observe(mirrored, PERCEPTION), (0.0, 0.0, 0.0))
    assert choose_evasion(EvasionStrategy.MOVE_ASIDE, e, PARAMS).theta_eva == pytest.approx(
        -math.pi / 2
    )


def test_clearance_is_finite_for_degenerate_estimates() -> None:
    still = estimate_approach(
        observe(StraightLineMotion((1.0, 0.0), (0.0, 0.0)), PERCEPTION), (0, 0, 0)
    )
    for strategy in EvasionStrategy:
        d = choose_evasion(strategy, still, PARAMS)
        assert math.isfinite(d.theta_eva) and math.isfinite(d.predicted_clearance)


def test_parse() -> None:
    assert EvasionStrategy.parse("move_aside") is EvasionStrategy.MOVE_ASIDE
    with pytest.raises(UnknownChoiceError, match="valid choices: move_aside, move_back"):
        EvasionStrategy.parse("run")
