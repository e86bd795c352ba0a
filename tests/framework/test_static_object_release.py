"""No E1 deadlock at a static unmapped object (issue #15): the object that stops the robot is
mapped, E1 releases by the thesis rule (d_uo > d_stop, the object no longer unexpected) and the
walk resumes around it."""

from __future__ import annotations

import pytest

from coexistence.safety import RobotState
from coexistence.sim.build import build_run
from coexistence.sim.runner import _tick
from coexistence.sim.scenario import parse_scenario, robot_of

SCENARIO = {
    "scenario": {"name": "static_cylinder", "description": "a goal behind an unmapped cylinder",
                 "robot": "nao", "duration": 14.0},
    "thresholds": {"d_stop": 0.2, "d_evasion": 1.0, "d_footstep": 1.0, "d_track": 2.5},
    "supervisor": {"scale_floor": 0.4},
    "footstep_adaptation": {"k_obs": 0.05, "safety_distance": 0.05},
    "goal_reaching": {"v_max": 0.1},
    "perception": {"robot_radius": 0.15, "noise_std": 0.01},
    "obstacles": [{"name": "cylinder", "shape": "disc", "center": [1.0, 0.1], "radius": 0.12,
                   "mapped": False}],
    "events": [{"time": 1.0, "task": "walking_goal", "goal": [2.0, 0.0]}],
}  # fmt: skip


def _states(*, mapping: bool) -> list[RobotState]:
    scenario = parse_scenario(SCENARIO, source="static cylinder test")
    setup = build_run(scenario, robot_of(scenario))
    if not mapping:
        setup.loop._map_static = lambda *args: None  # type: ignore[method-assign]  # before #15
    ticks, *_ = _tick(setup, scenario, None)
    return [k.supervisor.state for k in ticks]


def _released_after_stop(states: list[RobotState]) -> bool:
    first = states.index(RobotState.STOPPING)
    return RobotState.LOCOMOTION in states[first:]


def test_the_e1_stop_at_a_static_object_is_released() -> None:
    states = _states(mapping=True)
    assert RobotState.STOPPING in states  # the robot did come within d_stop
    assert _released_after_stop(states)


@pytest.mark.slow
def test_without_the_mapping_the_stop_holds_for_good() -> None:
    states = _states(mapping=False)
    assert RobotState.STOPPING in states
    assert not _released_after_stop(states)
