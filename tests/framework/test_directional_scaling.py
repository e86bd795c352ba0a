"""Velocity scaling (sec. 6.3) slows the walk's motion towards the nearest person only: a robot
walking to a goal past a person who stands in its way detours at its speed and arrives. With
the whole reference scaled (the thesis's law) it crept towards the person for 30 s, E1
stopped it at d_stop and, the person never moving, it stayed stopped: a deadlock found by a
sweep outside the shipped cases (docs/evasion.md)."""

from __future__ import annotations

import pytest

from coexistence.framework.loop import FrameworkLoop
from coexistence.gait.locomotion import VelocityReference
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import parse_scenario

from .standing_person import SCENARIO


def _navigation() -> dict:
    metrics = run_scenario(parse_scenario(SCENARIO, source="standing person test"))
    navigation = metrics.metrics_json()["navigation"]
    assert isinstance(navigation, dict)
    return navigation


def test_a_robot_walks_around_a_person_standing_in_its_way_to_its_goal() -> None:
    navigation = _navigation()
    assert navigation["success"] is True
    assert navigation["collision"] is False
    assert navigation["min_distance_to_people_m"] > 0.2  # never within d_stop of the disc


@pytest.mark.slow
def test_with_the_whole_reference_scaled_the_robot_never_gets_past(monkeypatch) -> None:
    def uniform(
        self: FrameworkLoop, reference: VelocityReference, factor: float, heading: float
    ) -> VelocityReference:
        return reference.scaled(factor)

    monkeypatch.setattr(FrameworkLoop, "_scaled_towards_nearest", uniform)
    navigation = _navigation()
    assert navigation["success"] is False
    assert navigation["timeout"] is True
