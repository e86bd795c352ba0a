"""Tests of f_evasion, the maneuver's feasibility against the known map."""

import math

import numpy as np
import pytest

from coexistence.behaviors.evasion.feasibility import (
    Infeasibility,
    MapClearance,
    check_feasibility,
)
from coexistence.behaviors.evasion.maneuver import plan_maneuver
from coexistence.behaviors.evasion.parameters import EvasionParameters
from coexistence.behaviors.evasion.strategy import EvasionStrategy
from coexistence.errors import ParameterError
from coexistence.robots.nao import NAO
from coexistence.world.shapes import Disc, Polygon, Segment

from .helpers import aimed_estimate

PARAMS = EvasionParameters.thesis(NAO)
MOVE_BACK = plan_maneuver(aimed_estimate(0.0), strategy=EvasionStrategy.MOVE_BACK, params=PARAMS)


def test_empty_and_far_maps_are_feasible() -> None:
    report = check_feasibility(MOVE_BACK, [])
    assert report.f_evasion and report.reason is None
    assert report.min_sole_clearance == math.inf and report.min_com_clearance == math.inf
    far = [Segment((-5.0, -5.0), (-5.0, 5.0), 0.05), Disc((3.0, 3.0), 0.3)]
    report = check_feasibility(MOVE_BACK, far)
    assert report.f_evasion and report.min_sole_clearance > 3.5


def test_wall_behind_the_robot_makes_move_back_infeasible() -> None:
    """Move back recedes along -x about 0.4 m: a wall 0.3 m behind cuts the path."""
    wall = Segment((-0.3, -1.0), (-0.3, 1.0), 0.02)
    report = check_feasibility(MOVE_BACK, [Disc((5.0, 5.0), 0.1), wall])
    assert not report.f_evasion
    assert report.reason is Infeasibility.SOLE_CLEARANCE
    assert report.shape_index == 1 and report.footstep_index is not None
    assert report.violation_time is not None and report.violation_time > MOVE_BACK.start_time
    assert "obstacle 1" in report.message


def test_com_clearance_is_checked_separately() -> None:
    """A box 0.3 m to the side of the path (the CoM sways towards it to about 0.27 m): soles
    clear, the CoM closer than a 0.35 m body."""
    box = Polygon([[-0.6, 0.3], [0.2, 0.3], [0.2, 0.6], [-0.6, 0.6]])
    ok = check_feasibility(MOVE_BACK, [box], clearance=MapClearance(sole=0.0, com=0.1))
    assert ok.f_evasion
    bad = check_feasibility(MOVE_BACK, [box], clearance=MapClearance(sole=0.0, com=0.35))
    assert not bad.f_evasion and bad.reason is Infeasibility.COM_CLEARANCE
    assert 0.2 < bad.min_com_clearance < 0.3


def test_recheck_as_the_maneuver_proceeds() -> None:
    """An obstacle next to the first footsteps only: infeasible at the start, feasible once the
    robot has stepped past them."""
    plan = MOVE_BACK.plan
    f1 = plan.foot(1)
    half_width = 0.5 * PARAMS.foot.width
    post = Disc((f1.x, f1.y + (half_width + 0.03) * float(f1.side)), 0.02)  # 1 cm off the sole
    clearance = MapClearance(sole=0.02, com=0.0)
    assert not check_feasibility(MOVE_BACK, [post], clearance=clearance).f_evasion
    later = plan.touchdown_time(3) + 0.01
    report = check_feasibility(MOVE_BACK, [post], clearance=clearance, t=later)
    assert report.f_evasion and report.checked_from == later


def test_invalid_clearances_are_refused() -> None:
    with pytest.raises(ParameterError):
        MapClearance(sole=-0.1)
    with pytest.raises(ParameterError):
        MapClearance(com_sample_period=0.0)
    assert np.isfinite(check_feasibility(MOVE_BACK, [], t=100.0).checked_from)
