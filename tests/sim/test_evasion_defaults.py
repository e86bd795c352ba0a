"""``[evasion]`` timing defaults to the robot's evasion timing (the JVRC-1 full body fell in
every slow encounter it evaded on NAO's 0.425 / 0.122 s steps; on its own 0.7 / 0.3 s it
did not)."""

from __future__ import annotations

import pytest

from coexistence.errors import ParameterError
from coexistence.robots.jvrc1 import JVRC1
from coexistence.robots.nao import NAO
from coexistence.sim.build import evasion_parameters
from coexistence.sim.scenario_model import EvasionSection


@pytest.mark.parametrize("robot", [NAO, JVRC1], ids=["nao", "jvrc1"])
def test_the_evasion_timing_is_the_robots_unless_given(robot) -> None:
    timing = evasion_parameters(EvasionSection(), robot).timing
    assert timing == robot.evasion_timing
    given = evasion_parameters(EvasionSection(single_support=0.5, double_support=0.2), robot)
    assert (given.timing.single_support, given.timing.double_support) == (0.5, 0.2)


def test_nao_keeps_the_thesis_timing_and_jvrc1_its_own() -> None:
    assert (NAO.evasion_timing.single_support, NAO.evasion_timing.double_support) == (
        0.425,
        0.122,
    )  # thesis ch. 7.1
    assert (JVRC1.evasion_timing.single_support, JVRC1.evasion_timing.double_support) == (
        0.7,
        0.3,
    )


def test_a_bad_timing_is_refused() -> None:
    with pytest.raises(ParameterError, match="single_support"):
        EvasionSection(single_support=0.0)
