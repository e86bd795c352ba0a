"""Goal reaching acts in the frame of the walking plan: the goal (world) goes into it through
the robot's plan frame. On the full body the frame is the footstep drift estimate, and a goal
compared with the plan-frame CoM as if it were the world's left the robot 0.12 m from its goal
after a 3 m walk (crossing_fullbody, the social-force walker at 90 deg and 1.0 m/s). Here a
reduced-model robot whose plan lies shifted and turned in the world walks to a world goal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coexistence.plants.reduced import ReducedModelRobot
from coexistence.sim.build import build_run
from coexistence.sim.runner import _tick
from coexistence.sim.scenario import parse_scenario, robot_of
from coexistence.world.frames import PlanFrame

FRAME = PlanFrame(0.2, -0.15, 0.1)  # the plan in the world: 0.25 m and 0.1 rad off
GOAL = (1.2, 0.3)

SCENARIO = {
    "scenario": {"name": "goal_in_a_drifted_plan", "robot": "nao", "duration": 25.0},
    "thresholds": {"d_stop": 0.2, "d_evasion": 1.0, "d_footstep": 1.0, "d_track": 2.5},
    "events": [{"time": 0.5, "task": "walking_goal", "goal": list(GOAL)}],
}


class _DriftedRobot(ReducedModelRobot):
    """The reduced model whose plan frame is :data:`FRAME` (its feet drifted)."""

    @property
    def plan_frame(self) -> PlanFrame:
        return FRAME

    @property
    def world_com(self) -> np.ndarray:
        return FRAME.to_world(self.state.com)


def test_the_robot_reaches_its_world_goal_through_the_plan_frame() -> None:
    scenario = parse_scenario(SCENARIO, source="plan frame test")
    setup = build_run(scenario, robot_of(scenario))
    assert isinstance(setup.loop.robot, ReducedModelRobot)
    setup.loop.robot.__class__ = _DriftedRobot
    _tick(setup, scenario, None)
    assert len(setup.loop.stats.goals_reached) == 1
    reached = setup.loop.robot.world_com
    tolerance = setup.loop.walking.goal.tolerance if setup.loop.walking else math.nan
    assert math.dist(reached, GOAL) < tolerance + 0.02  # the CoM sways by about 2 cm
    # the same point in the plan frame is 0.25 m from the goal's world coordinates
    assert math.dist(setup.loop.robot.state.com, GOAL) == pytest.approx(
        math.dist(FRAME.to_plan(reached), GOAL), abs=1e-12
    )
    assert math.dist(setup.loop.robot.state.com, GOAL) > 0.15
