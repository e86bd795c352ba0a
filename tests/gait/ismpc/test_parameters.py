"""Parameter sets and their validation."""

from __future__ import annotations

import math

import pytest

from coexistence.errors import ParameterError
from coexistence.gait.ismpc import Formulation, TailKind
from coexistence.gait.timing import FootGeometry, GaitTiming
from coexistence.robots.jvrc1 import HRP4_MPC
from coexistence.robots.nao import NAO_MPC


def test_nao_set_is_the_thesis_set():
    p = NAO_MPC
    assert (p.delta, p.horizon, p.n_samples) == (0.01, 0.6, 60)
    assert (p.timing.single_support, p.timing.double_support) == (0.2, 0.1)
    assert (p.zmp_box_x, p.zmp_box_y, p.lateral_distance) == (0.02, 0.02, 0.125)
    assert (p.feasibility_x, p.feasibility_y, p.k_x, p.k_y) == (0.05, 0.025, 10.0, 10.0)
    assert p.theta_max == pytest.approx(math.pi / 16)
    assert p.tail is TailKind.PERIODIC and p.formulation is Formulation.TWO_STAGE


def test_hrp4_set():
    p = HRP4_MPC
    assert (p.n_samples, p.lip.com_height, p.step_duration) == (100, 0.72, 1.0)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"horizon": 0.605}, "multiple of delta"),
        ({"delta": -0.01}, "delta"),
        ({"horizon": 0.25}, "at least one step"),
        ({"zmp_box_x": 0.3}, "must fit in the sole"),
        ({"foot": FootGeometry(0.16, 0.11)}, "feet would overlap"),
        ({"initial_double_support": 0.45}, "initial_double_support"),
        ({"theta_max": 2.0}, "theta_max"),
        ({"tail": "periodic"}, "TailKind"),
        ({"timing": GaitTiming(0.205, 0.1)}, "single_support"),
        ({"footstep_weight": -1.0}, "footstep_weight"),
    ],
)
def test_bad_parameters_raise_clear_errors(changes, message):
    with pytest.raises(ParameterError, match=message):
        NAO_MPC.replace(**changes)


def test_negative_durations_are_refused():
    with pytest.raises(ParameterError, match="single_support"):
        GaitTiming(single_support=-0.2, double_support=0.1)
