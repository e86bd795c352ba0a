"""Where the safe fall (sec. 6.1) takes the perceived objects to be: a person's disc about the
centre perception reports for them, an inanimate object's disc just behind its closest point.
The person's disc used to be put behind their centre as if it were a closest point, 0.25 m
too far: on ``safe_fall_push`` the plan then took the natural backward fall for 0.22 m clear
of the bystander when it would hit them, turned it by 0.19 rad instead of 0.56 rad, and the
fallen body ended 0.09 m from the person instead of 0.16 m."""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.framework.loop import HAZARD_RADIUS
from coexistence.safety.inputs import UnexpectedObject
from coexistence.sim.build import build_run
from coexistence.sim.scenario import parse_scenario, robot_of

SCENARIO = {"scenario": {"name": "hazards", "robot": "nao", "duration": 1.0},
            "thresholds": {"d_stop": 0.2}}  # fmt: skip


def test_a_person_is_a_disc_about_their_centre_an_obstacle_one_behind_its_closest_point() -> None:
    scenario = parse_scenario(SCENARIO, source="hazards test")
    loop = build_run(scenario, robot_of(scenario)).loop
    robot = np.asarray(loop.robot.world_com[:2], dtype=float)
    person = UnexpectedObject(0.3, (robot[0] + 0.7, robot[1], 0.0))
    wall = UnexpectedObject(0.3, (robot[0], robot[1] - 0.5, 0.0), static=True)
    hazards = loop._hazards((person, wall))
    assert hazards[0] == pytest.approx([robot[0] + 0.7, robot[1]])
    assert hazards[1] == pytest.approx([robot[0], robot[1] - 0.5 - HAZARD_RADIUS])
