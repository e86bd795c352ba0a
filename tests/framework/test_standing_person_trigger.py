"""The thesis's evasion trigger (idle, d_stop < d_uo < d_evasion, d_uo_rate < 0) next to a
person who stands still within d_evasion of an idle robot, with 1 cm of perception noise: the
finite difference of d_uo over 0.1 s spreads by about 0.14 m/s, so it fired evasions at noise
(the ``standing_people`` campaign: 96 of 120 runs after the robot reached its goal, some of
them walking it into another person's stop area). The loop now gives the supervisor the rate
at which the tracked nearest person's own motion closes in (least squares over 1 s, less
three standard deviations); a person who starts walking at the robot still triggers the
evasion."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from coexistence.framework.loop import FrameworkLoop
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import parse_scenario

SCENARIO: dict[str, Any] = {
    "scenario": {"name": "idle_next_to_a_person", "robot": "nao", "duration": 20.0},
    "thresholds": {"d_stop": 0.2, "d_evasion": 1.0, "d_footstep": 1.0, "d_track": 2.5},
    "perception": {"rate": 30.0, "noise_std": 0.01, "robot_radius": 0.15, "seed": 0},
    # d_uo = 1.3 - 0.15 - 0.25 = 0.9 m, inside d_evasion
    "humans": [{"name": "p0", "radius": 0.25, "motion": "line", "start": [1.3, 0.0],
                "velocity": [0.0, 0.0]}],
}  # fmt: skip


def _evasion_starts(scenario: dict[str, Any]) -> list[float]:
    metrics = run_scenario(parse_scenario(scenario, source="trigger test")).metrics_json()
    return [t["time"] for t in metrics["transitions"] if t["behavior"] == "evasion"
            and t["to"] == "locomotion"]  # fmt: skip


def _spurious(seeds: range) -> int:
    """Runs (10 s, one per perception seed) in which the idle robot starts an evasion."""
    count = 0
    for seed in seeds:
        scenario = copy.deepcopy(SCENARIO)
        scenario["scenario"]["duration"] = 10.0
        scenario["perception"]["seed"] = seed
        count += bool(_evasion_starts(scenario))
    return count


def test_an_idle_robot_next_to_a_standing_person_does_not_evade() -> None:
    assert _evasion_starts(SCENARIO) == []  # 20 s
    assert _spurious(range(10)) == 0  # and 0 of 40 seeds when this was written


def test_without_the_estimate_the_noise_fires_the_evasion(monkeypatch) -> None:
    monkeypatch.setattr(FrameworkLoop, "_tracked_d_uo_rate", lambda self, t: None)
    assert _spurious(range(5)) == 5  # 20 of 20 seeds


@pytest.mark.parametrize(("speed", "within"), [(0.1, 1.0), (0.3, 0.4), (1.0, 0.3)])
def test_a_person_who_starts_walking_at_the_robot_still_triggers_it(
    speed: float, within: float
) -> None:
    """The least-squares slope over 1 s shows a walker of v within about 0.6 s at 0.1 m/s."""
    scenario = copy.deepcopy(SCENARIO)
    scenario["humans"][0].update(velocity=[-speed, 0.0], start_time=10.0)
    starts = _evasion_starts(scenario)
    assert starts and 10.0 < starts[0] < 10.0 + within


def test_a_robot_that_walked_to_a_goal_next_to_a_standing_person_does_not_evade() -> None:
    """d_uo also falls while the robot settles at its goal (idle from the goal on)."""
    scenario = copy.deepcopy(SCENARIO)
    scenario["events"] = [{"time": 0.5, "task": "walking_goal", "goal": [0.6, 0.0]}]
    scenario["humans"][0]["start"] = [1.6, 0.3]  # d_uo = 0.64 m at the goal
    metrics = run_scenario(parse_scenario(scenario, source="trigger test")).metrics_json()
    assert len(metrics["goals_reached_s"]) == 1
    assert not any(t["behavior"] == "evasion" for t in metrics["transitions"])
