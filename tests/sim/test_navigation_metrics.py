"""Social-navigation metrics against closed-form values."""

import json
import math

import numpy as np
import pytest

from coexistence.data import data_dir
from coexistence.errors import ParameterError
from coexistence.framework.recording import Recording
from coexistence.sim.navigation_metrics import (
    footstep_heading,
    has_navigation,
    navigation_metrics,
    run_navigation,
    scenario_goal,
    scenario_goal_time,
    stance_centre,
)
from coexistence.sim.run_file import run_scenario_file
from coexistence.sim.scenario import parse_scenario

DT = 0.001
T = np.arange(0.0, 10.0 + DT / 2, DT)


def _passing(offset: float, speed: float = 1.0) -> np.ndarray:
    """One person walking along y = offset from x = -5 at ``speed``: (n, 1, 2)."""
    return np.stack([-5.0 + speed * T, np.full_like(T, offset)], axis=1)[:, None, :]


def test_person_passing_a_still_robot():
    m = navigation_metrics(T, np.zeros((T.size, 2)), _passing(1.0), [0.25], robot_radius=0.15)
    assert m.min_distance_to_people_m == pytest.approx(1.0, abs=1e-6)
    assert not m.collision and m.min_time_to_collision_s is None  # 1 m > 0.4 m: never meet
    # |d| < 1.2 while |x| < sqrt(1.2^2 - 1): 2 sqrt(0.44) s at 1 m/s; never within 0.45 m
    assert m.time_in_personal_zone_s == pytest.approx(2 * math.sqrt(0.44), abs=3 * DT)
    assert m.time_in_intimate_zone_s == 0.0
    assert m.time_in_social_zone_s == pytest.approx(
        2 * (math.sqrt(3.6**2 - 1) - math.sqrt(0.44)), abs=3 * DT
    )
    assert m.path_length_m == 0.0 and m.time_not_moving_s == pytest.approx(10.0)
    assert m.success is None and m.timeout is None
    # mean of sqrt(1 + x^2) for x uniform on [-5, 5]
    mean = (5 * math.sqrt(26) + math.asinh(5)) / 10
    assert m.mean_distance_to_people_m == pytest.approx(mean, rel=1e-4)


def test_head_on_time_to_collision_and_contact():
    m = navigation_metrics(T, np.zeros((T.size, 2)), _passing(0.0), [0.25], robot_radius=0.15)
    # at t = 0 the person is 5 m away closing at 1 m/s: contact at 5 - 0.4 = 4.6 s
    assert m.collision
    assert m.min_time_to_collision_s == 0.0  # once in contact the time to collision is 0
    first = navigation_metrics(
        T[:100], np.zeros((100, 2)), _passing(0.0)[:100], [0.25], robot_radius=0.15
    )
    assert first.min_time_to_collision_s == pytest.approx(4.6 - T[99], abs=1e-6)


def test_protective_separation():
    # still robot, person closing at 1 m/s: S_p = 1.0 (T_r + T_s) + S_s + C + Z_d + Z_r with
    # the defaults 0.1 + 1.0, 0.3, 0.1, 0.1, 0.05 = 1.65 m of clearance, i.e. a centre
    # distance of 2.05 m: respected while x <= -2.05; walking away (no closing speed) S_p is
    # 0.55 m, a centre distance of 0.95 m: respected again once x >= 0.95
    m = navigation_metrics(T, np.zeros((T.size, 2)), _passing(0.0), [0.25], robot_radius=0.15)
    expected = (5.0 - 2.05) + (10.0 - 5.0 - 0.95)
    assert m.time_protective_separation_respected_s == pytest.approx(expected, abs=5 * DT)
    assert m.time_with_people_s == pytest.approx(10.0)


def test_goal_and_path():
    robot = np.stack([0.5 * T, np.zeros_like(T)], axis=1)
    heading = np.where(T < 5.0, 0.0, 0.3)
    m = navigation_metrics(T, robot, np.zeros((T.size, 0, 2)), [], robot_radius=0.15,
                           goal=[2.0, 0.0], goal_tolerance=0.1, robot_heading=heading)  # fmt: skip
    assert m.success and not m.timeout
    assert m.time_to_goal_s == pytest.approx(1.9 / 0.5, abs=DT)
    assert m.path_length_m == pytest.approx(1.9, abs=DT)
    assert m.cumulative_heading_change_rad == 0.0  # the turn comes after the goal
    late = navigation_metrics(T, robot, np.zeros((T.size, 0, 2)), [], robot_radius=0.15,
                              goal=[20.0, 0.0], robot_heading=heading)  # fmt: skip
    assert late.timeout and not late.success
    assert late.cumulative_heading_change_rad == pytest.approx(0.3)
    assert late.path_length_m == pytest.approx(5.0)


def test_a_goal_counts_only_once_it_is_commanded():
    # out at 0.5 m/s for 4 s and back: the goal, the start, is commanded at 3 s, so it is
    # reached on the way back at 8 s (from the start of the run), not at t = 0
    robot = np.stack([np.where(T < 4.0, 0.5 * T, 4.0 - 0.5 * T), np.zeros_like(T)], axis=1)
    robot = np.maximum(robot, 0.0)
    kwargs = {"robot_radius": 0.15, "goal": [0.0, 0.0], "goal_tolerance": 0.1}
    since_start = navigation_metrics(T, robot, np.zeros((T.size, 0, 2)), [], **kwargs)
    assert since_start.time_to_goal_s == 0.0 and since_start.path_length_m == 0.0
    m = navigation_metrics(T, robot, np.zeros((T.size, 0, 2)), [], goal_since=3.0, **kwargs)
    assert m.success
    assert m.time_to_goal_s == pytest.approx(8.0 - 0.1 / 0.5, abs=2 * DT)
    assert m.path_length_m == pytest.approx(2.0 + 1.9, abs=DT)
    with pytest.raises(ParameterError, match="goal_since"):
        navigation_metrics(T, robot, np.zeros((T.size, 0, 2)), [], goal_since=math.nan, **kwargs)


def test_absent_people_are_ignored():
    humans = _passing(0.0)
    humans[:, 0] = np.nan
    m = navigation_metrics(T, np.zeros((T.size, 2)), humans, [0.25], robot_radius=0.15)
    assert m.min_distance_to_people_m is None and not m.collision and m.time_with_people_s == 0


def test_bad_inputs():
    with pytest.raises(ParameterError):
        navigation_metrics(T, np.zeros((T.size, 3)), _passing(1.0), [0.25], robot_radius=0.15)
    with pytest.raises(ParameterError):
        navigation_metrics(T[::-1], np.zeros((T.size, 2)), _passing(1.0), [0.25],
                           robot_radius=0.15)  # fmt: skip
    with pytest.raises(ParameterError):
        navigation_metrics(T, np.zeros((T.size, 2)), _passing(1.0), [0.25, 0.2],
                           robot_radius=0.15)  # fmt: skip


# --- a run's navigation section (metrics.json of every run with people or a goal) ----------

FIELDS = {
    "success", "collision", "timeout", "time_to_goal_s", "path_length_m",
    "cumulative_heading_change_rad", "min_distance_to_people_m", "mean_distance_to_people_m",
    "time_in_intimate_zone_s", "time_in_personal_zone_s", "time_in_social_zone_s",
    "min_time_to_collision_s", "time_protective_separation_respected_s", "time_not_moving_s",
}  # fmt: skip
"""The metric set of issue 16 (HuNavSim, Francis et al. 2023) by field name."""


def _scenario(**tables):
    table = {"scenario": {"name": "nav", "robot": "nao", "duration": 1.0}, **tables}
    return parse_scenario(table, source="<test>")


def _recording(t, com_xy, footsteps, humans=None):
    n = t.size
    vel = np.gradient(com_xy, t, axis=0)
    extra = {} if humans is None else {"humans": humans}
    return Recording(
        t=t, com=np.hstack([com_xy, np.full((n, 1), 0.26)]),
        com_vel=np.hstack([vel, np.zeros((n, 1))]), zmp=com_xy.copy(),
        zmp_margin=np.zeros(n), footsteps=footsteps, extra=extra,
    )  # fmt: skip


def test_the_last_walking_goal_is_the_goal():
    events = [
        {"time": 0.1, "task": "walking_goal", "goal": [1.0, 0.0]},
        {"time": 0.2, "task": "walking_goal", "goal": [2.0, -1.0]},
    ]
    assert scenario_goal(_scenario(thresholds={}, events=events)) == (2.0, -1.0)
    assert scenario_goal_time(_scenario(thresholds={}, events=events)) == 0.2
    assert scenario_goal_time(_scenario()) is None
    assert scenario_goal(_scenario()) is None
    assert not has_navigation(_scenario())


def test_footstep_heading_is_the_latest_touched_down_yaw():
    steps = np.array([[0.5, 0, 0, 0.1, 1], [1.0, 0, 0, 0.3, -1]])
    heading = footstep_heading(np.array([0.0, 0.5, 0.7, 1.2]), steps)
    np.testing.assert_allclose(heading, [0.1, 0.1, 0.1, 0.3])
    assert footstep_heading(np.zeros(3), np.zeros((0, 5))) is None


def test_run_navigation_walking_past_a_person_to_a_goal():
    # the robot walks along x at 0.1 m/s to a goal 0.5 m ahead (tolerance 0.08 m: reached at
    # 4.2 s); a person stands at (0.25, 0.6), radius 0.3, so the centre distance is at least 0.6
    t = np.arange(0.0, 6.0 + 1e-9, 0.01)
    x = np.minimum(0.1 * t, 0.5)
    com = np.stack([x, np.zeros_like(t)], axis=1)
    person = np.broadcast_to([0.25, 0.6], (t.size, 1, 2)).copy()
    scenario = _scenario(
        thresholds={}, perception={"robot_radius": 0.1},
        humans=[{"name": "p", "radius": 0.3, "motion": "still", "start": [0.25, 0.6]}],
        events=[{"time": 0.0, "task": "walking_goal", "goal": [0.5, 0.0]}],
    )  # fmt: skip
    m = run_navigation(scenario, _recording(t, com, np.array([[0.0, 0, 0, 0.2, 1]]), person))
    assert m is not None
    assert m.success and not m.timeout and not m.collision
    assert m.time_to_goal_s == pytest.approx(4.2, abs=0.011)
    assert m.path_length_m == pytest.approx(0.42, abs=1.1e-3)
    assert m.min_distance_to_people_m == pytest.approx(0.6, abs=1e-9)
    assert m.time_in_intimate_zone_s == 0.0 and m.time_in_personal_zone_s > 0.0
    assert m.cumulative_heading_change_rad == 0.0
    # standing still after 5 s at the goal: 1 s not moving (the last sample closes the run)
    assert m.time_not_moving_s == pytest.approx(1.0, abs=0.011)


def test_every_run_with_people_writes_the_metric_set(tmp_path):
    path = data_dir("campaigns") / "bases" / "encounter.toml"
    summary = run_scenario_file(path, tmp_path, duration=2.0)
    written = json.loads((tmp_path / "metrics.json").read_text())
    assert set(written["navigation"]) >= FIELDS
    assert written["navigation"] == summary.metrics["navigation"]
    # centre distance = the world metrics' clearance + person radius 0.25 + robot disc 0.15 m
    assert written["navigation"]["min_distance_to_people_m"] == pytest.approx(
        min(written["min_separation_m"].values()) + 0.4, abs=1e-9
    )


def test_the_path_is_the_stance_centre_not_the_swaying_com():
    # feet 0.1 m apart; steps of 0.1 m every 0.5 s: the stance centre moves 0.05, 0.1, 0.1 m
    steps = np.array(
        [[0.0, 0.0, 0.05, 0, 1], [0.0, 0.0, -0.05, 0, -1], [0.5, 0.1, 0.05, 0, 1],
         [1.0, 0.2, -0.05, 0, -1], [1.5, 0.3, 0.05, 0, 1]]
    )  # fmt: skip
    t = np.arange(0.0, 2.0 + 1e-9, 0.01)
    centre = stance_centre(t, steps)
    np.testing.assert_allclose(centre[t < 0.5], 0.0)
    np.testing.assert_allclose(centre[-1], [0.25, 0.0])
    # a CoM swaying +-0.03 m sideways at the step rate while advancing 0.125 m/s
    com = np.stack([0.125 * t, 0.03 * np.sin(2 * np.pi * t)], axis=1)
    scenario = _scenario(thresholds={}, events=[{"time": 0.0, "task": "walking_goal",
                                                  "goal": [5.0, 0.0]}])  # fmt: skip
    m = run_navigation(scenario, _recording(t, com, steps))
    assert m.path_length_m == pytest.approx(0.25, abs=1e-12)
    assert navigation_metrics(t, com, [], [], robot_radius=0.1).path_length_m > 0.3
    assert stance_centre(t, steps[:1]) is None
