"""People as physical bodies on the full body (plants/mujoco/person_bodies.py).

A "line" walker aimed at the standing NAO (StandingGenerator outputs, no supervisor): before
the touch the capsule is where the motion model says; from the touch it is a 70 kg body whose
legs push with at most 0.2 of its weight and which stops after the reaction time. The
stopping distance from the first touch is bounded by walking on for the reaction time and
braking with the bounded force: v t_r + v^2 / (2 F_max / m), plus what the robot pushes it
back (the bound is for the person's forward travel, so a push back only helps). The world's
motion model then holds the person where the body stands, so perception sees it there.
"""

from __future__ import annotations

import dataclasses
import math
from importlib.resources import files

import mujoco
import numpy as np
import pytest

from coexistence.control.loop_settings import default_settings
from coexistence.errors import ParameterError
from coexistence.gait.locomotion import VelocityReference
from coexistence.gait.planned_gait import StandingGenerator
from coexistence.plants.mujoco import fullbody_loop
from coexistence.plants.mujoco.person_bodies import PersonDynamics
from coexistence.robots import get_fullbody, get_robot
from coexistence.safety import Behavior, RobotState
from coexistence.safety.supervisor import SafetySupervisor
from coexistence.sim.build import build_framework_robot
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import Scenario, load_scenario, parse_scenario
from coexistence.sim.world_spec import Crowd

DT = 0.01
SPEED = 0.3  # m/s, a slow walk

SCENE = f"""
[scenario]
name = "walk_into"
robot = "nao"
duration = 3.0

[[humans]]
name = "walker"
motion = "line"
radius = 0.25
start = [0.7, 0.0]
velocity = [-{SPEED}, 0.0]
"""


def _toml(text: str) -> dict[str, object]:
    import tomllib

    return tomllib.loads(text)


def test_dynamics_values_are_checked_and_the_force_bound_is_a_share_of_the_weight() -> None:
    assert PersonDynamics().max_force == pytest.approx(0.2 * 70.0 * 9.81)
    with pytest.raises(ParameterError, match="mass"):
        PersonDynamics(mass=0.0)
    with pytest.raises(ParameterError, match="reaction_time"):
        PersonDynamics(reaction_time=-0.1)
    with pytest.raises(ParameterError, match="drive_force_ratio"):
        PersonDynamics(drive_force_ratio=float("nan"))


def test_a_person_who_walks_into_the_standing_robot_stops_within_the_bound_and_is_held() -> None:
    scenario = parse_scenario(_toml(SCENE), source="<test>")
    crowd = Crowd(scenario.humans)
    robot = build_framework_robot(scenario, get_robot("nao"), settle_time=0.1, crowd=crowd)
    sim = robot.simulation
    mocap = sim.model.body_mocapid[sim.scene.person_bodies["walker"]]
    generator = StandingGenerator(robot.standing_feet(), robot.measure().com)
    dyn = robot.people.dynamics["walker"]
    touched_at = None
    position_at_touch = None
    for k in range(int(3.0 / DT)):
        t = k * DT
        before = sim.data.mocap_pos[mocap, :2].copy()
        robot.apply(generator.step(t, robot.measure(), VelocityReference()), t, DT)
        if touched_at is None and robot.people.contact_forces().get("walker") is not None:
            touched_at, position_at_touch = t, before
        if touched_at is None:  # kinematic until the touch: the motion model's position
            assert sim.data.mocap_pos[mocap, :2] == pytest.approx([0.7 - SPEED * t, 0.0], abs=1e-9)
    assert touched_at is not None and position_at_touch is not None
    final = sim.data.mocap_pos[mocap, :2].copy()
    travel = position_at_touch[0] - final[0]  # forward (-x) travel from the touch
    bound = SPEED * (dyn.reaction_time + 2 * DT) + SPEED**2 / (2.0 * dyn.max_force / dyn.mass)
    assert travel <= bound, (travel, bound)
    # the motion model would have walked the person through the robot; it is held instead
    t_end = 3.0
    assert 0.7 - SPEED * t_end < final[0] - 0.4
    assert crowd.positions(t_end)[0] == pytest.approx(final, abs=1e-6)
    assert crowd.velocities(t_end)[0] == pytest.approx([0.0, 0.0])


def test_the_contact_force_on_a_person_points_away_from_the_robot() -> None:
    """Sign check against the geometry: a capsule overlapping the robot from +x (or +y) is
    pushed towards +x (+y)."""
    scenario = parse_scenario(_toml(SCENE), source="<test>")
    robot = build_framework_robot(scenario, get_robot("nao"), settle_time=0.05)
    sim = robot.simulation
    root = sim.data.xpos[sim.scene.root_body][:2]
    for direction in (np.array([1.0, 0.0]), np.array([0.0, 1.0])):
        sim.set_person_position("walker", root + 0.3 * direction)  # 0.25 m capsule: overlaps
        mujoco.mj_forward(sim.model, sim.data)
        force = robot.people.contact_forces()["walker"]
        assert float(force @ direction) > 0.0
        assert abs(float(force @ np.array([-direction[1], direction[0]]))) < abs(
            float(force @ direction)
        )


def _walk_into_stopped_robot() -> Scenario:
    """The `encounters_fullbody` base with the thesis trigger (d_uo < d_evasion) and one
    "line" person from 2.5 m ahead at 0.3 m/s: the evasion is infeasible, the robot stops (a
    stop from locomotion, A4) and stands when the person walks into it at about 7.3 s; 10 s.
    (With the base's predicted trigger the robot evades that walker.)"""
    path = files("coexistence.data") / "campaigns" / "bases" / "encounter_fullbody.toml"
    base = load_scenario(str(path))
    person = dataclasses.replace(
        base.humans[0], start=(2.5, 0.0), velocity=(-SPEED, 0.0), goal=(-4.0, 0.0), speed=SPEED
    )
    section = dataclasses.replace(base.scenario, duration=10.0)
    assert base.evasion is not None
    evasion = dataclasses.replace(base.evasion, trigger="distance")
    return dataclasses.replace(base, scenario=section, humans=(person,), evasion=evasion)


def test_a_person_who_walks_into_the_stopped_robot_meets_compliant_arms_and_it_stays_up(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """With the E2 of a standing robot stopped from locomotion turned into A2, both arms yield
    and NAO stays up; with A4 kept (the thesis's rule: A2 only from idle) the stiff arms push
    the person back and r_fall rises higher. (Before the CoM-offset estimate was held during
    disturbances, ``LoopSettings.offset_hold_error``, the stiff robot tipped over: a fall or
    the safe fall; it now stays up, at a peak r_fall of 0.49 against the compliant 0.36.)"""
    scenario = _walk_into_stopped_robot()
    compliant = run_scenario(scenario).metrics_json()
    assert compliant["max_person_contact_force_n"] > 50.0  # the person did walk into it
    assert compliant["fell"] is False
    assert compliant["a2_left_arm_stiffness_min"] <= 0.1
    assert compliant["a2_right_arm_stiffness_min"] <= 0.1
    monkeypatch.setattr(
        SafetySupervisor,
        "_stands_like_idle",
        lambda self, stop, x: stop.previous_state is RobotState.IDLE,
    )
    stiff = run_scenario(scenario)
    metrics = stiff.metrics_json()
    assert "a2_left_arm_stiffness_min" not in metrics
    assert metrics["max_r_fall"] > compliant["max_r_fall"] + 0.05


def _jvrc1_and_a_slow_walker(angle: float, path: str | None, speed: float = 0.1) -> Scenario:
    """JVRC-1 (perception disc 0.4 m, its reach) and one "line" person from 2 m away in the
    direction ``angle`` (rad) at ``speed`` (m/s; at 0.1 m/s the evasion is feasible);
    ``path`` None: the body's default (JVRC-1: the IS-MPC)."""
    base = _walk_into_stopped_robot()
    c, s = math.cos(angle), math.sin(angle)
    person = dataclasses.replace(
        base.humans[0], start=(2.0 * c, 2.0 * s), velocity=(-speed * c, -speed * s),
        speed=speed, goal=(-4.0 * c, -4.0 * s),
    )  # fmt: skip
    section = dataclasses.replace(base.scenario, robot="jvrc1", duration=12.0)
    perception = dataclasses.replace(base.perception, robot_radius=0.4)
    evasion = dataclasses.replace(base.evasion, path=path)
    return dataclasses.replace(
        base, scenario=section, humans=(person,), perception=perception, evasion=evasion
    )


@pytest.mark.slow
def test_jvrc1_walks_its_evasion_with_the_ismpc_and_stays_up() -> None:
    """JVRC-1's default evasion path is the IS-MPC: the 0.1 m/s walker from the side is evaded
    without a fall (with the planned gait, below, it falls at the second step)."""
    result = run_scenario(_jvrc1_and_a_slow_walker(math.pi / 2, None))
    assert any(Behavior.EVASION in t.supervisor.behaviors for t in result.ticks)
    metrics = result.metrics_json()
    assert metrics["fell"] is False
    assert metrics["contact_while_moving"] is False


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="open (docs/evasion.md, walk_into_fullbody): JVRC-1 falls at the second step of "
    "its planned evasion of a 0.1 m/s walker, the measured ZMP left on the old support foot",
)
def test_jvrc1_walks_a_planned_evasion_without_falling() -> None:
    result = run_scenario(_jvrc1_and_a_slow_walker(math.pi / 2, "planning"))
    assert any(Behavior.EVASION in t.supervisor.behaviors for t in result.ticks)  # it evades
    assert result.metrics_json()["fell"] is False


def test_standing_jvrc1_rides_out_a_side_walker_with_the_com_offset_held(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A 0.3 m/s walker from the side walks into the standing JVRC-1 (no maneuver keeps S_p,
    the robot stands): it stays up with the CoM-offset estimate held while its capture point
    is off the plan's; integrating the push as sag (the estimate never held) rocks it from one
    sole edge to the other with a growing amplitude until it falls (walk_into_fullbody, 90
    deg, 0.3 m/s)."""
    scenario = dataclasses.replace(
        _jvrc1_and_a_slow_walker(math.pi / 2, None, speed=0.3),
        scenario=dataclasses.replace(_walk_into_stopped_robot().scenario, robot="jvrc1",
                                     duration=9.0),
    )  # fmt: skip
    held = run_scenario(scenario).metrics_json()
    assert held["max_person_contact_force_n"] > 50.0  # the person did walk into it
    assert held["contact_while_moving"] is False
    assert held["fell"] is False
    never_held = dataclasses.replace(default_settings(get_fullbody("jvrc1")),
                                     offset_hold_error=None)  # fmt: skip
    monkeypatch.setattr(fullbody_loop, "default_settings", lambda body: never_held)
    assert run_scenario(scenario).metrics_json()["fell"] is True
