"""Goal reaching's detour and footstep adaptation pass an obstacle on one side (reduced model,
NAO-class): a robot walking to a goal 3 m ahead past an unmapped cylinder 1.26 m ahead, on
the route around a person standing 2.3 m ahead and 0.55 m to the left. The forward tangent
of eq. 5.13 passes the cylinder on the left; the detour takes the right, as the left aim
closes the gap to the person. Before the eq. 5.13 term followed the detour's side
(``AdaptationHooks.passing``), the two pulled the footstep yaws to opposite tangents and the
robot turned on the spot in front of the cylinder for 50 s (found by a random sweep of a
cylinder and a standing person between start and goal: 3 of 60 runs)."""

from __future__ import annotations

from typing import Any

import pytest

from coexistence.behaviors.footstep_adaptation import AdaptationHooks
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import parse_scenario

SCENARIO: dict[str, Any] = {
    "scenario": {"name": "detour_side", "robot": "nao", "duration": 45.0},
    "thresholds": {"d_stop": 0.2, "d_evasion": 1.0, "d_footstep": 1.0, "d_track": 2.5},
    "goal_reaching": {"v_max": 0.1},
    "perception": {"rate": 30.0, "noise_std": 0.01, "robot_radius": 0.15, "seed": 924414274},
    "events": [{"time": 0.5, "task": "walking_goal", "goal": [3.0, 0.0]}],
    "obstacles": [{"name": "cylinder", "shape": "disc", "center": [1.263, -0.150],
                   "radius": 0.081, "mapped": False}],
    "humans": [{"name": "p0", "radius": 0.25, "motion": "line", "start": [2.281, 0.553],
                "velocity": [0.0, 0.0], "speed": 0.0}],
}  # fmt: skip


def _run() -> dict[str, Any]:
    return run_scenario(parse_scenario(SCENARIO, source="detour side test")).metrics_json()


def test_the_robot_passes_the_cylinder_on_the_detours_side_and_arrives() -> None:
    metrics = _run()
    assert metrics["navigation"]["success"] is True  # at 39.6 s
    assert metrics["contact_while_moving"] is False
    assert metrics["min_footstep_clearance_m"] > 0.05  # lambda: no sole nearer the cylinder


@pytest.mark.slow
def test_with_the_tangent_on_its_own_side_the_robot_turns_on_the_spot(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(AdaptationHooks, "passing", lambda self, point, turn: self)
    metrics = _run()
    assert metrics["navigation"]["success"] is False
    assert metrics["goal_missed"] is True  # walking, neither arrived nor waiting
