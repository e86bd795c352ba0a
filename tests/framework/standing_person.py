"""The scenario of a robot walking to a goal 3 m ahead (reduced model, NAO-class, 0.1 m/s)
past a person standing 1.5 m ahead, 5 cm off its line: the deadlock that directional velocity
scaling fixed and the stop-area edge that the route avoids (docs/evasion.md)."""

from __future__ import annotations

from typing import Any

D_STOP = 0.2

SCENARIO: dict[str, Any] = {
    "scenario": {"name": "standing_person", "robot": "nao", "duration": 45.0},
    "thresholds": {"d_stop": D_STOP, "d_evasion": 1.0, "d_footstep": 1.0, "d_track": 2.5},
    "goal_reaching": {"v_max": 0.1},
    "perception": {"rate": 30.0, "noise_std": 0.01, "robot_radius": 0.15, "seed": 0},
    "events": [{"time": 0.5, "task": "walking_goal", "goal": [3.0, 0.0]}],
    "humans": [{"name": "p0", "radius": 0.25, "motion": "line", "start": [1.5, 0.05],
                "velocity": [0.0, 0.0]}],
}  # fmt: skip
