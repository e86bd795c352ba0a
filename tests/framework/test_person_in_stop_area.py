"""A person standing within d_stop of the robot from the start (reduced model, NAO-class,
a goal 2.6 m away past them): the E1 stop holds while they stand there (the robot waits: with
ISO/TS 15066's human speed no motion keeps the protective separation), the robot never walks
closer to them, and the run's end is explained (``goal_missed`` false, no deadlock). Mapping
the standing person as a static object (``StaticMapParameters.map_unclassified``, the default
before) released E1 and walked the robot on past them, from 0.14 m to 0.08 m of d_uo."""

from __future__ import annotations

import copy
import dataclasses
import logging
import math
from typing import Any

import pytest

from coexistence.framework import loop as loop_module
from coexistence.perception.static_map import StaticMapParameters, StaticObjectMap
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import parse_scenario

PERSON = (0.477, -0.252)
#: the person's disc (0.25 m) and the robot's (0.15 m) apart at the start: 0.14 m < d_stop
START_CLEARANCE = math.hypot(*PERSON) - 0.4

SCENARIO: dict[str, Any] = {
    "scenario": {"name": "person_in_stop_area", "robot": "nao", "duration": 30.0},
    "thresholds": {"d_stop": 0.2, "d_evasion": 1.0, "d_footstep": 1.0, "d_track": 2.5},
    "goal_reaching": {"v_max": 0.1},
    "perception": {"rate": 30.0, "noise_std": 0.01, "robot_radius": 0.15, "seed": 1615781351},
    "events": [{"time": 0.5, "task": "walking_goal", "goal": [1.851, -1.810]}],
    "humans": [{"name": "p0", "radius": 0.25, "motion": "line", "start": list(PERSON),
                "velocity": [0.0, 0.0], "speed": 0.0}],
}  # fmt: skip


def _run(caplog: pytest.LogCaptureFixture, duration: float) -> tuple[dict[str, Any], bool]:
    """The run's metrics over ``duration`` (s), and whether an object was mapped."""
    scenario = copy.deepcopy(SCENARIO)
    scenario["scenario"]["duration"] = duration
    with caplog.at_level(logging.INFO, logger="coexistence.framework.loop"):
        metrics = run_scenario(parse_scenario(scenario, source="stop area test")).metrics_json()
    return metrics, "static object(s) mapped" in caplog.text


def test_the_robot_waits_and_never_walks_closer_to_a_person_in_its_stop_area(
    caplog: pytest.LogCaptureFixture,
) -> None:
    assert START_CLEARANCE < 0.2  # the scenario's premise
    metrics, mapped = _run(caplog, 30.0)
    assert not mapped
    assert metrics["min_separation_overall_m"] > START_CLEARANCE - 0.01
    assert metrics["final_stop_events"] == ["E1"]  # held by the person standing there
    assert metrics["ended_stopped_clear"] is False  # not a deadlock: the release does not hold
    assert metrics["goal_missed"] is False  # explained by the person
    assert metrics["contact_while_moving"] is False


@pytest.mark.slow
def test_mapping_the_person_as_an_object_walks_the_robot_closer_to_them(
    caplog: pytest.LogCaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    def mapping_people(params: StaticMapParameters) -> StaticObjectMap:
        return StaticObjectMap(dataclasses.replace(params, map_unclassified=True))

    monkeypatch.setattr(loop_module, "StaticObjectMap", mapping_people)
    metrics, mapped = _run(caplog, 60.0)  # mapped after 25 s of standing still
    assert mapped
    # 0.121 m (0.081 m when the route, too, left the mapped person out)
    assert metrics["min_separation_overall_m"] < START_CLEARANCE - 0.015
