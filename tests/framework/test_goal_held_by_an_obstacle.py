"""A goal an obstacle holds, and the obstacles of the robot's map (reduced model, NAO-class).

Found by probing goals next to and inside obstacles (2026-12-18): with the goal inside a
cylinder, or 5 cm from one, footstep adaptation kept every sole lambda from it and goal
reaching circled it until the end of the run (45 s, 149 footsteps); and an obstacle of the
robot's map (``mapped = true``, the default) was ignored by footstep adaptation in framework
runs, so the robot walked into it (its CoM 7.5 cm from the centre of a 0.3 m cylinder, soles
inside it) with ``collision`` false. Now mapped obstacles are planned around on every walk, and
a goal an obstacle holds is blocked: the robot stops clear of it and reports the goal blocked
(``goals_blocked_s``, ``goal_waiting``), as at a goal a standing person blocks."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest

from coexistence.framework.loop import FrameworkLoop
from coexistence.framework.route import standing_point
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import parse_scenario
from coexistence.world.shapes import Disc, Segment

LAMBDA = 0.15

BASE: dict[str, Any] = {
    "scenario": {"name": "goal_held", "robot": "nao", "duration": 40.0},
    "thresholds": {"d_stop": 0.2, "d_evasion": 1.0, "d_footstep": 1.0, "d_track": 2.5},
    "footstep_adaptation": {"k_obs": 0.05, "safety_distance": LAMBDA},
    "goal_reaching": {"v_max": 0.1},
    "perception": {"robot_radius": 0.12},
    "events": [{"time": 0.5, "task": "walking_goal", "goal": [3.0, 0.0]}],
}


def _run(center: tuple[float, float], radius: float, mapped: bool) -> tuple[dict, np.ndarray]:
    table = copy.deepcopy(BASE)
    table["obstacles"] = [
        {"name": "c", "shape": "disc", "center": list(center), "radius": radius, "mapped": mapped}
    ]
    result = run_scenario(parse_scenario(table, source="goal held test"))
    return result.metrics_json(), result.recording.com[:, :2]


@pytest.mark.parametrize("mapped", [True, False])
@pytest.mark.parametrize("center", [(3.0, 0.0), (3.25, 0.0)], ids=["inside", "beside"])
def test_a_goal_an_obstacle_holds_is_blocked_and_the_robot_stops_clear(center, mapped) -> None:
    metrics, com = _run(center, 0.2 if center[0] > 3.0 else 0.3, mapped)
    assert metrics["goals_blocked_s"] and metrics["goal_waiting"] is True
    assert metrics["goals_reached_s"] == []
    assert metrics["goal_missed"] is False
    assert metrics["min_footstep_clearance_m"] > LAMBDA - 0.01  # lambda (1 cm of sway)
    last = com[-1000:]  # the last 10 s: standing, not circling
    assert float(np.ptp(last[:, 0]) + np.ptp(last[:, 1])) < 0.05
    assert float(np.hypot(*(com[-1] - np.array(center)))) > 0.3  # clear of the obstacle


def test_a_mapped_obstacle_in_the_way_is_walked_around() -> None:
    metrics, com = _run((1.5, 0.0), 0.15, mapped=True)
    assert metrics["goals_reached_s"]  # a detour, then the goal
    assert metrics["min_footstep_clearance_m"] > LAMBDA - 0.01
    assert float(np.min(np.hypot(*(com - np.array([1.5, 0.0])).T))) > 0.15 + 0.1


@pytest.mark.slow
def test_without_the_blocked_goal_the_robot_circles_the_obstacle(monkeypatch) -> None:
    monkeypatch.setattr(FrameworkLoop, "_standing_point", lambda self, goal, com: None)
    metrics, com = _run((3.0, 0.0), 0.3, mapped=True)
    assert metrics["goals_blocked_s"] == [] and metrics["goal_missed"] is True
    last = com[-1000:]
    assert float(np.ptp(last[:, 0]) + np.ptp(last[:, 1])) > 0.3  # still walking round


def test_the_standing_point_is_the_nearest_clear_point_back_towards_the_robot() -> None:
    disc = Disc(np.array([3.0, 0.0]), 0.3)
    point = standing_point((3.0, 0.0), (0.0, 0.0), [disc], 0.25)
    assert point is not None
    assert 0.25 <= float(disc.distance(point)) < 0.25 + 0.011  # within one 1 cm step
    assert point[1] == pytest.approx(0.0) and point[0] < 3.0
    assert standing_point((3.0, 0.0), (0.0, 0.0), [Disc(np.array([4.0, 0.0]), 0.3)], 0.25) is None
    wall = Segment(np.array([-1.0, -1.0]), np.array([-1.0, 1.0]), 0.05)  # the robot walled in
    start = np.array([-1.02, 0.0])
    assert np.allclose(standing_point((-0.9, 0.0), start, [wall], 0.5), start)
