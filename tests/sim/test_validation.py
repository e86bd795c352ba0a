"""Cross-table checks of a scenario (sim/validation.py): the gait limit, the standing soles,
the IS-MPC set with overrides; every shipped scenario passes them (the refusals are run through
the CLI in tests/cli/test_bad_input.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coexistence.errors import ParameterError
from coexistence.robots.jvrc1 import HRP4_MPC, JVRC1
from coexistence.robots.nao import NAO, NAO_MPC
from coexistence.sim.scenario import IsMpcSection, Scenario, load_scenario_file, shipped_scenarios
from coexistence.sim.validation import gait_limits, mpc_set, standing_feet, validate_scenario
from coexistence.world.shapes import Disc, Polygon


def test_gait_limits_are_one_step_per_step_duration() -> None:
    # NAO-class: T_s = 0.2 + 0.1 s, max step 0.08 m, y_f^max = 0.025 m, theta_max = pi/16
    nao = gait_limits(NAO_MPC, NAO)
    assert nao.vx == pytest.approx(0.08 / 0.3)
    assert nao.vy == pytest.approx(0.025 / 0.3)
    assert nao.omega == pytest.approx(math.pi / 16 / 0.3)
    # HRP-4-class: T_s = 0.7 + 0.3 s, max step 0.3 m
    assert gait_limits(HRP4_MPC, JVRC1).vx == pytest.approx(0.3)


def test_mpc_set_applies_the_overrides_and_refuses_what_the_gait_cannot_use() -> None:
    assert mpc_set(None, NAO) is NAO_MPC
    assert mpc_set(IsMpcSection(), JVRC1).horizon == HRP4_MPC.horizon
    changed = mpc_set(IsMpcSection(horizon=0.9, single_support=0.3), NAO)
    assert (changed.horizon, changed.timing.single_support) == (0.9, 0.3)
    assert changed.timing.double_support == NAO_MPC.timing.double_support
    with pytest.raises(ParameterError, match="multiple of delta"):
        mpc_set(IsMpcSection(horizon=0.605), NAO)
    with pytest.raises(ParameterError, match="at least one step"):
        mpc_set(IsMpcSection(horizon=0.2), NAO)


def test_standing_feet_cover_both_soles() -> None:
    feet = standing_feet(NAO, np.array([1.0, 2.0, math.pi / 2]))
    half_length, half_span = NAO.foot.length / 2, (NAO.step.step_width + NAO.foot.width) / 2
    # facing +y: the soles' length lies along y, the two feet side by side along x
    assert feet[:, 1].min() == pytest.approx(2.0 - half_length)
    assert feet[:, 1].max() == pytest.approx(2.0 + half_length)
    assert feet[:, 0].min() == pytest.approx(1.0 - half_span)
    assert feet[:, 0].max() == pytest.approx(1.0 + half_span)
    assert Polygon(feet).distance(np.array([1.0, 2.0])) == 0.0  # counter-clockwise, valid
    sole_centre = np.array([1.0 + NAO.step.step_width / 2, 2.0])
    assert Disc(sole_centre, 0.01).distance_to_polygon(feet) == 0.0


@pytest.mark.parametrize("path", shipped_scenarios(), ids=lambda p: p.stem)
def test_every_shipped_scenario_passes(path) -> None:
    loaded = load_scenario_file(path)
    if isinstance(loaded, Scenario):
        assert validate_scenario(loaded) is loaded
