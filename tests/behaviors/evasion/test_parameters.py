"""Tests of the evasion parameter set."""

import dataclasses

import pytest

from coexistence.behaviors.evasion.parameters import EvasionParameters
from coexistence.errors import ParameterError
from coexistence.robots.nao import NAO


def test_thesis_values_on_nao() -> None:
    """Thesis ch. 7.1: v = 0.04 m/s, k = 0.2, Delta = 0.08 m, DS/SS 0.122 s / 0.425 s."""
    p = EvasionParameters.thesis(NAO)
    assert (p.speed, p.k, p.step_size) == (0.04, 0.2, 0.08)
    assert (p.timing.double_support, p.timing.single_support) == (0.122, 0.425)
    assert p.v_bar == -0.04
    assert p.sample_interval == pytest.approx(2.0)
    assert p.turn_per_step == pytest.approx(0.4)
    assert p.path_speed == pytest.approx(0.08 / 0.547)
    assert p.lead_time == 0.3  # opening double support for the rest start (not in the thesis)
    assert p.path_length(0.0) == pytest.approx(0.4)


@pytest.mark.parametrize(
    "change",
    [{"speed": 0.0}, {"k": -1.0}, {"straight_distance": -0.1}, {"side_choice_samples": 1}],
)
def test_invalid_parameters_are_refused(change: dict[str, float]) -> None:
    with pytest.raises(ParameterError):
        dataclasses.replace(EvasionParameters.thesis(NAO), **change)
