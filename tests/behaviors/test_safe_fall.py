"""The safe-fall plan (behaviors/safe_fall.py): the fall direction bent away from hazards within
the reachable cone, the protective posture from the direction relative to the heading."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.behaviors.safe_fall import (
    PostureKind,
    SafeFallParameters,
    choose_fall_direction,
    clearance,
    plan_fall,
    posture_kind,
)
from coexistence.errors import ParameterError
from coexistence.perception.fall_risk import BalanceSample, FallRiskParameters, fall_risk
from coexistence.world.frames import wrap_angle

P = SafeFallParameters(fall_length=0.6, body_half_width=0.1, hazard_radius=0.25)
SOLES = np.array([[-0.08, -0.094], [0.08, -0.094], [0.08, 0.094], [-0.08, 0.094]])


def risk_falling(direction: float, *, heading: float = 0.0):
    """An r_fall estimate whose capture point is 0.2 m from the support centre (the origin)
    towards ``direction``."""
    eta = math.sqrt(9.81 / 0.26)
    v = 0.2 * eta * np.array([math.cos(direction), math.sin(direction), 0.0])
    sample = BalanceSample(np.array([0.0, 0.0, 0.26]), v, None, SOLES, None, np.zeros((0, 2)),
                           0.0, 0.26, heading=heading)  # fmt: skip
    return fall_risk(sample, FallRiskParameters())


def test_no_hazard_keeps_the_natural_direction() -> None:
    plan = plan_fall(risk_falling(0.3), np.zeros((0, 2)), P)
    assert plan.direction == pytest.approx(0.3, abs=1e-9)
    assert plan.deviation == pytest.approx(0.0, abs=1e-9)
    assert math.isinf(plan.clearance)


def test_a_hazard_far_from_the_path_does_not_bend_it() -> None:
    plan = plan_fall(risk_falling(0.0), [(0.0, 2.0)], P)
    assert plan.deviation == pytest.approx(0.0, abs=1e-9)


def test_direction_turns_away_from_a_hazard_within_the_cone() -> None:
    # a person 0.5 m ahead, slightly to the left of the natural (forward) fall
    hazard = np.array([[0.5 * math.cos(0.2), 0.5 * math.sin(0.2)]])
    plan = plan_fall(risk_falling(0.0), hazard, P)
    assert plan.direction < 0.0  # to the right, away from the person
    assert abs(plan.deviation) <= P.influence + 1e-9
    assert plan.clearance > plan.natural_clearance
    assert plan.natural_clearance < 0.0  # falling straight would hit the person
    assert plan.clearance == pytest.approx(clearance(plan.direction, plan.origin, hazard, None, P))


@given(side=st.floats(-1.0, 1.0), distance=st.floats(0.3, 1.0), natural=st.floats(-3.0, 3.0))
def test_chosen_direction_is_never_worse_and_stays_in_the_cone(side, distance, natural) -> None:
    a = natural + side
    hazard = [(distance * math.cos(a), distance * math.sin(a))]
    direction, c, c_natural = choose_fall_direction(natural, (0.0, 0.0), hazard, 0.25, P)
    assert c >= min(c_natural, P.safe_clearance) - 1e-9
    assert abs(wrap_angle(direction - natural)) <= P.influence + 1e-9


def test_the_least_deviation_among_equally_safe_directions() -> None:
    # a hazard of 0.05 m on the path 0.5 m ahead: the segment must pass 0.05 + 0.05 + 0.1 m
    # from its centre, first reached at a bend of asin(0.2 / 0.5) = 23.6 deg
    wide = SafeFallParameters(influence=math.pi / 2, safe_clearance=0.05, fall_length=0.6,
                              body_half_width=0.1, samples=181)  # fmt: skip
    direction, c, c_natural = choose_fall_direction(0.0, (0.0, 0.0), [(0.5, 0.0)], 0.05, wide)
    assert c_natural < 0.0 <= c
    step = 2.0 * wide.influence / (wide.samples - 1)
    assert abs(direction) == pytest.approx(math.asin(0.2 / 0.5), abs=step)
    # within a +-45 deg cone the safe clearance is out of reach: the edge of the cone is best
    d45, _, _ = choose_fall_direction(0.0, (0.0, 0.0), [(0.5, 0.0)], 0.05, P)
    assert abs(d45) == pytest.approx(P.influence)


@pytest.mark.parametrize(
    ("relative", "kind"),
    [
        (0.0, PostureKind.FORWARD),
        (0.5, PostureKind.FORWARD),
        (-0.7, PostureKind.FORWARD),
        (math.pi, PostureKind.BACKWARD),
        (-2.6, PostureKind.BACKWARD),
        (math.pi / 2, PostureKind.SIDEWAYS),
        (-math.pi / 2, PostureKind.SIDEWAYS),
        (2.0, PostureKind.SIDEWAYS),
    ],
)
def test_posture_kind_from_the_direction_relative_to_the_heading(relative, kind) -> None:
    assert posture_kind(relative, P) is kind


def test_plan_posture_follows_the_heading() -> None:
    # falling towards +y: forward for a robot facing +y, backward facing -y, sideways facing +x
    assert plan_fall(risk_falling(math.pi / 2, heading=math.pi / 2)).kind is PostureKind.FORWARD
    back = plan_fall(risk_falling(math.pi / 2, heading=-math.pi / 2))
    assert back.kind is PostureKind.BACKWARD and back.sagittal == pytest.approx(-1.0)
    side = plan_fall(risk_falling(math.pi / 2, heading=0.0))
    assert side.kind is PostureKind.SIDEWAYS and side.lateral == pytest.approx(1.0)


def test_plan_needs_a_heading() -> None:
    r = risk_falling(0.0)
    r = type(r)(**{**r.__dict__, "heading": None})
    with pytest.raises(ParameterError, match="heading"):
        plan_fall(r)
    assert plan_fall(r, heading=1.0).heading == pytest.approx(1.0)


def test_parameters_and_hazards_are_validated() -> None:
    with pytest.raises(ParameterError, match="influence"):
        SafeFallParameters(influence=4.0)
    with pytest.raises(ParameterError, match="samples"):
        SafeFallParameters(samples=10)
    with pytest.raises(ParameterError, match="hazards"):
        choose_fall_direction(0.0, (0.0, 0.0), [(math.nan, 0.0)])
    with pytest.raises(ParameterError, match="origin"):
        choose_fall_direction(0.0, (0.0, math.inf))


def test_for_robot_scales_with_the_height() -> None:
    assert SafeFallParameters.for_robot("nao").fall_length == pytest.approx(2.2 * 0.26)
    assert SafeFallParameters.for_robot("jvrc1").fall_length == pytest.approx(2.2 * 0.8)
