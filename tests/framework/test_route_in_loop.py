"""Goal reaching along the route around standing people, in the framework loop (reduced
model, NAO-class): the robot passes a person standing in its way outside their stop area with
no E1 stop, and waits near a goal a person blocks until they leave (docs/evasion.md, "People
standing in the way"). With the route off (the local law alone), the same robot passes along
the stop area's edge."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import parse_scenario

from .standing_person import D_STOP, SCENARIO


def _run(scenario: dict[str, Any]) -> dict[str, Any]:
    return run_scenario(parse_scenario(scenario, source="route test")).metrics_json()


def _stopped(metrics: dict[str, Any]) -> bool:
    return any(t["to"] == "stopping" for t in metrics["transitions"])


def test_a_person_in_the_way_is_passed_outside_the_stop_area_without_a_stop() -> None:
    metrics = _run(SCENARIO)
    assert metrics["navigation"]["success"] is True
    assert not _stopped(metrics)
    # d_uo (surface to surface) stays above d_stop plus most of the 0.1 m margin
    assert metrics["min_separation_overall_m"] > D_STOP + 0.05
    assert metrics["goals_blocked_s"] == []


def test_a_goal_a_person_stands_on_is_waited_for_then_reached_once_they_leave() -> None:
    scenario = copy.deepcopy(SCENARIO)
    scenario["scenario"]["duration"] = 50.0
    scenario["events"][0]["goal"] = [2.0, 0.0]
    scenario["humans"] = [
        {"name": "p0", "radius": 0.25, "motion": "line", "start": [1.9, 0.1],
         "velocity": [0.0, 0.5], "start_time": 38.0},
    ]  # fmt: skip
    metrics = _run(scenario)
    (blocked,) = metrics["goals_blocked_s"]
    (reached,) = metrics["goals_reached_s"]
    assert blocked < 38.0 < reached  # waited while the person stood there
    assert not _stopped(metrics)
    assert metrics["min_separation_overall_m"] > D_STOP + 0.05
    assert metrics["navigation"]["success"] is True


@pytest.mark.slow
def test_with_the_route_off_the_robot_walks_along_the_stop_areas_edge() -> None:
    scenario = copy.deepcopy(SCENARIO)
    scenario["goal_reaching"]["route"] = False
    metrics = _run(scenario)
    assert metrics["min_separation_overall_m"] < D_STOP + 0.05
