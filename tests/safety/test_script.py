"""Scripted input streams: validation of the mapping, and the shipped Fig. 4.2 scenario."""

from __future__ import annotations

import json
import math
import tomllib

import pytest

from coexistence.errors import ScenarioError
from coexistence.safety import (
    FIG_4_2_TRANSITIONS,
    TASK_TRANSITIONS,
    EventKind,
    RobotState,
    StopAction,
    StopEvent,
    SupervisorScript,
    TaskKind,
    run_script,
)
from coexistence.sim.scenario import SCENARIO_DIR

SCENARIO = SCENARIO_DIR / "supervisor_script.toml"

MINIMAL = {"script": {"name": "s", "dt": 0.01, "duration": 1.0}}


def with_(**tables: object) -> dict[str, object]:
    return {**MINIMAL, **tables}


@pytest.fixture(scope="module")
def timeline():
    with SCENARIO.open("rb") as f:
        script = SupervisorScript.from_mapping(tomllib.load(f), source=str(SCENARIO))
    return run_script(script)


def test_shipped_scenario_drives_every_fig_4_2_transition(timeline) -> None:
    transitions = timeline.transitions()
    behavior_edges = {(a, b) for a, b, behavior in transitions if behavior is not None}
    task_edges = {(a, b) for a, b, behavior in transitions if behavior is None}
    assert behavior_edges == FIG_4_2_TRANSITIONS
    assert task_edges <= TASK_TRANSITIONS


def test_shipped_scenario_exercises_actions_events_and_faults(timeline) -> None:
    actions = {e.stop_action for e in timeline.events if e.stop_action is not None}
    assert actions == set(StopAction)
    latched = set().union(*(e.stop_events for e in timeline.events))
    assert latched == set(StopEvent)
    kinds = {e.kind for e in timeline.events}
    assert {EventKind.FAULT_DETECTED, EventKind.RELEASE_REFUSED} <= kinds
    assert timeline.samples[-1].state is RobotState.IDLE
    assert len(timeline.samples) == 4101


def test_timeline_is_json_serialisable_without_nan(timeline) -> None:
    data = timeline.to_dict()
    text = json.dumps(data, allow_nan=False)
    assert "NaN" not in text
    assert len(data["state"]) == len(data["time"]) == len(timeline.samples)
    assert data["events"][0]["text"]


def test_inputs_are_piecewise_constant_and_release_momentary() -> None:
    script = SupervisorScript.from_mapping(
        with_(
            initial={"d_uo": 4.0},
            events=[
                {"time": 0.5, "d_uo": 2.0, "task": "walking_goal", "operator_release": "idle"},
            ],
        )
    )
    xs = list(script.inputs())
    assert len(xs) == script.tick_count == 101
    assert xs[49].d_uo == 4.0 and xs[50].d_uo == 2.0 and xs[100].d_uo == 2.0
    assert xs[50].task is TaskKind.WALKING_GOAL
    assert [x.operator_release for x in xs].count(RobotState.IDLE) == 1
    assert xs[50].operator_release is RobotState.IDLE


def test_missing_and_nan_levels() -> None:
    script = SupervisorScript.from_mapping(
        with_(initial={"d_uo": "missing", "r_fall": math.nan, "robot_speed": 0.2})
    )
    x = next(script.inputs())
    assert x.d_uo is None and math.isnan(x.r_fall or 0.0) and x.robot_speed == 0.2


@pytest.mark.parametrize(
    ("mapping", "key", "message"),
    [
        ({"scenario": {}}, "scenario", "unknown key 'scenario'; expected one of: script"),
        (with_(initial={"d_u": 1.0}), "initial.d_u", "expected one of: d_uo, r_fall"),
        (with_(events=[{"time": 0.1, "dUO": 1}]), "events[0].dUO", "unknown key"),
        (with_(thresholds={"d_stopp": 1}), "thresholds.d_stopp", "expected one of: d_stop"),
        (with_(thresholds={"d_stop": 2.0}), "thresholds", "d_stop < d_evasion"),
        (with_(initial={"task": "walk"}), "initial.task", "none, manipulation, walking_goal"),
        (with_(initial={"f_uc": 1}), "initial.f_uc", "expected true or false"),
        (with_(initial={"d_uo": "far"}), "initial.d_uo", "expected a number or 'missing'"),
        (with_(events=[{"d_uo": 1.0}]), "events[0].time", "missing key"),
        (with_(events=[{"time": 2.0}]), "events[0].time", "in [0, 1.0]"),
        (
            with_(events=[{"time": 0.5}, {"time": 0.2}]),
            "events[1].time",
            "in time order",
        ),
        (
            with_(events=[{"time": 0.5, "operator_release": "falling"}]),
            "events[0].operator_release",
            "idle, manipulation, locomotion",
        ),
        ({"script": {"name": "s", "dt": 0.0, "duration": 1.0}}, "script.dt", "> 0"),
        ({"script": {"name": "s", "duration": 1.0}}, "script.dt", "missing key"),
        (with_(supervisor={"scale_floor": 2.0}), "supervisor", "scale_floor"),
        (with_(initial={"object_position": [1, 2]}), "initial.object_position", "[x, y, z]"),
    ],
)
def test_bad_mapping_names_the_key(mapping: dict[str, object], key: str, message: str) -> None:
    with pytest.raises(ScenarioError) as info:
        SupervisorScript.from_mapping(mapping, source="bad.toml")
    assert info.value.path == "bad.toml"
    assert info.value.key == key
    assert message in str(info.value)


def test_separation_table_enables_the_mode() -> None:
    script = SupervisorScript.from_mapping(with_(separation={"reaction_time": 0.2}))
    assert script.config.separation is not None
    assert script.config.separation.reaction_time == 0.2
    assert SupervisorScript.from_mapping(MINIMAL).config.separation is None
