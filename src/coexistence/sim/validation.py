"""Checks of a scenario that span several tables, run when the file is loaded (before any
simulation), each raising :class:`~coexistence.errors.ScenarioError` with the file, the key and
what was expected. The checks of one table alone live in its dataclass's ``__post_init__``.

- ``[emergency_stop] time`` within the run: 0 <= time < ``scenario.duration``;
- ``[[humans]]`` and ``[[obstacles]]``: unique names (the metrics are keyed by name), nothing
  overlapping the robot at t = 0 (the robot at rest at the origin facing +x, or the pursuer's
  and the evader's start poses in a pursuit-evasion): a person's disc at least the robot's
  disc (``[perception] robot_radius``) away, an obstacle clear of the standing soles;
- ``scenario.control_period``: the IS-MPC's sampling time delta (one MPC iteration per control
  period) whenever the IS-MPC drives the reduced model; the joint-command period of the full
  body on the full body;
- ``[ismpc]``: the robot's IS-MPC set with the overrides must be valid (a horizon that is a
  multiple of delta and covers one step, support durations that are multiples of delta, ...);
- walking references (``[[commands]]``, ``[[events]] velocity``, ``[goal_reaching] v_max``)
  within the robot's gait limit :func:`gait_limits` and, on the full body, within the body's
  measured walking envelope (``FullBodyConstants.walk_envelope``; ``v_max`` and
  ``omega_max`` each alone); steps of ``[zmp_plan]`` and ``[evasion]`` at most the robot's
  ``max_step_length``.
"""

from __future__ import annotations

import dataclasses
import math
from collections import Counter
from dataclasses import dataclass

import numpy as np

from coexistence.errors import ParameterError, ScenarioError
from coexistence.gait.ismpc.parameters import Formulation, MpcParameters, TailKind
from coexistence.robots import get_fullbody, get_robot
from coexistence.robots.constants import RobotConstants
from coexistence.robots.fullbody import WalkEnvelope
from coexistence.robots.jvrc1 import HRP4_MPC
from coexistence.robots.nao import NAO_MPC
from coexistence.sim.scenario_model import IsMpcSection, Scenario

#: Tolerance (s) on time comparisons (periods, multiples).
_TIME_TOL = 1e-9


@dataclass(frozen=True)
class GaitLimits:
    """The fastest walk the robot's IS-MPC set can realise: a step displacement of at most
    ``max_step_length`` forward or back, the kinematic feasibility half-side ``y_f^max``
    sideways and ``theta_max`` of turn (eq. 3.11, 3.14), once per step duration T_s.

    Attributes:
        vx: |vx| limit (m/s) = max_step_length / T_s.
        vy: |vy| limit (m/s) = y_f^max / T_s.
        omega: |omega| limit (rad/s) = theta_max / T_s.
    """

    vx: float
    vy: float
    omega: float


def mpc_set(section: IsMpcSection | None, robot: RobotConstants) -> MpcParameters:
    """The robot's IS-MPC parameter set with the ``[ismpc]`` overrides (ParameterError when
    the result is invalid)."""
    name = (section.parameter_set if section else None) or (
        "hrp4" if robot.name == "jvrc1" else "nao"
    )
    base = HRP4_MPC if name == "hrp4" else NAO_MPC
    if section is None:
        return base
    changes: dict[str, object] = {
        "formulation": Formulation(section.formulation),
        "tail": TailKind(section.tail),
    }
    for key in ("horizon", "k_x", "k_y", "initial_double_support", "theta_max"):
        if getattr(section, key) is not None:
            changes[key] = getattr(section, key)
    if section.single_support is not None or section.double_support is not None:
        changes["timing"] = dataclasses.replace(
            base.timing,
            single_support=section.single_support or base.timing.single_support,
            double_support=section.double_support or base.timing.double_support,
        )
    return base.replace(**changes)


def gait_limits(params: MpcParameters, robot: RobotConstants) -> GaitLimits:
    """The gait limit of ``robot`` walking with the IS-MPC set ``params`` (see GaitLimits)."""
    step = params.timing.step_duration
    return GaitLimits(
        vx=robot.step.max_step_length / step,
        vy=params.feasibility_y / step,
        omega=params.theta_max / step,
    )


def _uses_ismpc(scenario: Scenario) -> bool:
    pursuit = scenario.pursuit_evasion
    if pursuit is not None:
        return pursuit.model == "humanoid"
    return scenario.is_framework or scenario.gait.generator == "ismpc"


def _robot_poses(scenario: Scenario) -> list[tuple[str, np.ndarray]]:
    """Where the robot(s) stand at t = 0: (x (m), y (m), theta (rad)), world, with a name."""
    pursuit = scenario.pursuit_evasion
    if pursuit is not None:
        return [
            ("the pursuer", np.array(pursuit.pursuer, dtype=float)),
            ("the evader", np.array(pursuit.evader, dtype=float)),
        ]
    return [("the robot", np.zeros(3))]


def standing_feet(robot: RobotConstants, pose: np.ndarray) -> np.ndarray:
    """The rectangle covering both soles of ``robot`` standing at ``pose`` (x, y, theta):
    foot length along the heading, step width + foot width across; vertices (4, 2) (m, world),
    counter-clockwise."""
    half = np.array([robot.foot.length / 2, (robot.step.step_width + robot.foot.width) / 2])
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return corners @ np.array([[c, s], [-s, c]]) + pose[:2]


def _check_names(scenario: Scenario) -> None:
    for table, specs in (("humans", scenario.humans), ("obstacles", scenario.obstacles)):
        repeated = sorted(n for n, c in Counter(s.name for s in specs).items() if c > 1)
        if repeated:
            raise ScenarioError(
                scenario.source,
                f"{table}.name",
                f"expected unique names (metrics are keyed by name), got {repeated} more than once",
            )


def _check_overlap(scenario: Scenario, robot: RobotConstants) -> None:
    """People: their disc against the robot's disc (the one separation and collisions are
    measured with); obstacles: against the standing soles (a table top may reach over the
    feet)."""
    robot_radius = scenario.perception_section().radius
    for who, pose in _robot_poses(scenario):
        xy = pose[:2]
        for i, human in enumerate(scenario.humans):
            if human.appear_time > 0.0:
                continue
            gap = float(np.linalg.norm(np.array(human.start[:2]) - xy)) - human.radius
            if gap < robot_radius:
                raise ScenarioError(
                    scenario.source,
                    f"humans[{i}].start",
                    f"person {human.name!r} overlaps {who}'s footprint (radius {robot_radius} m "
                    f"at {xy.tolist()}) at t = 0: expected at least {robot_radius} m between "
                    f"them, got {gap:.3f} m",
                )
        feet = standing_feet(robot, pose)
        for i, obstacle in enumerate(scenario.obstacles):
            if obstacle.build_shape().distance_to_polygon(feet) <= 0.0:
                raise ScenarioError(
                    scenario.source,
                    f"obstacles[{i}]",
                    f"obstacle {obstacle.name!r} overlaps {who}'s feet (standing at "
                    f"{pose[:2].tolist()}) at t = 0: expected it clear of the soles",
                )


def _check_envelope(
    source: str,
    key: str,
    robot: str,
    envelope: WalkEnvelope,
    vx: float,
    vy: float,
    omega: float,
) -> None:
    """A walking reference of a full-body scenario must lie in the body's measured
    :class:`WalkEnvelope` (ScenarioError otherwise)."""
    load = envelope.load(vx, vy, omega)
    if load > 1.0 + 1e-9:
        raise ScenarioError(
            source,
            key,
            f"(vx, vy, omega) = ({vx:g} m/s, {vy:g} m/s, {omega:g} rad/s) is outside what "
            f"{robot}'s full body walks without falling: expected {envelope.describe()}, "
            f"got {load:.3g} (FullBodyConstants.walk_envelope, measured by the campaign "
            f"walk_envelope_fullbody_{robot}; docs/fullbody.md)",
        )


def _check_gait(
    scenario: Scenario, robot: RobotConstants, *, check_period: bool, fullbody: bool
) -> None:
    source = scenario.source
    try:
        params = mpc_set(scenario.ismpc, robot)
    except ParameterError as error:
        raise ScenarioError(source, "ismpc", f"the IS-MPC cannot use it: {error}") from error
    period = scenario.scenario.control_period
    if check_period and abs(period - params.delta) > _TIME_TOL:
        raise ScenarioError(
            source,
            "scenario.control_period",
            f"the IS-MPC of {robot.name} runs one iteration per control period: expected its "
            f"sampling time {params.delta} s, got {period} s",
        )
    limits = gait_limits(params, robot)
    references: list[tuple[str, float, float, float]] = [
        (f"commands[{i}]", c.vx, c.vy, c.omega) for i, c in enumerate(scenario.commands)
    ]
    references += [
        (f"events[{i}].velocity", e.velocity[0], e.velocity[1], e.velocity[2])
        for i, e in enumerate(scenario.events)
        if e.velocity is not None
    ]
    envelope = get_fullbody(robot.name).walk_envelope if fullbody else None
    if envelope is not None:
        commanded = list(references)
        if scenario.goal_reaching is not None:  # each alone: the loop scales a combination
            g = scenario.goal_reaching
            commanded += [
                ("goal_reaching.v_max", g.v_max, 0.0, 0.0),
                ("goal_reaching.omega_max", 0.0, 0.0, g.omega_max),
            ]
        for key, vx, vy, omega in commanded:
            _check_envelope(source, key, robot.name, envelope, vx, vy, omega)
    if scenario.goal_reaching is not None:
        g = scenario.goal_reaching
        references.append(("goal_reaching.v_max", g.v_max, 0.0, g.omega_max))
    for key, vx, vy, omega in references:
        for axis, value, limit, unit in (
            ("vx", vx, limits.vx, "m/s"),
            ("vy", vy, limits.vy, "m/s"),
            ("omega", omega, limits.omega, "rad/s"),
        ):
            if abs(value) > limit + 1e-9:
                raise ScenarioError(
                    source,
                    key,
                    f"{axis} = {value} {unit} is beyond what {robot.name}'s gait can do: expected "
                    f"|{axis}| <= {limit:.3g} {unit} (one step of T_s = "
                    f"{params.timing.step_duration:g} s)",
                )


def _check_steps(scenario: Scenario, robot: RobotConstants) -> None:
    longest = robot.step.max_step_length
    steps = []
    if scenario.zmp_plan is not None and scenario.gait.generator == "zmp_plan":
        plan = scenario.zmp_plan
        steps.append(("zmp_plan.step_length", math.hypot(plan.step_length, plan.lateral_step)))
    if scenario.evasion is not None:
        steps.append(("evasion.step_size", scenario.evasion.step_size))
    for key, length in steps:
        if length > longest + 1e-9:
            raise ScenarioError(
                scenario.source,
                key,
                f"a step of {length:g} m is beyond {robot.name}'s gait: expected at most its "
                f"max_step_length {longest:g} m",
            )


def validate_scenario(scenario: Scenario) -> Scenario:
    """Run the cross-table checks of the module docstring; returns ``scenario`` unchanged."""
    section = scenario.scenario
    robot = get_robot(section.robot)
    stop = scenario.emergency_stop
    if stop is not None and not stop.time < section.duration:
        raise ScenarioError(
            scenario.source,
            "emergency_stop.time",
            f"expected a time within the run, in [0, scenario.duration = {section.duration:g}) "
            f"s, got {stop.time:g} s",
        )
    _check_names(scenario)
    _check_overlap(scenario, robot)
    fullbody = section.model == "fullbody"
    if fullbody:
        body_period = get_fullbody(robot.name).control_period
        if abs(section.control_period - body_period) > _TIME_TOL:
            raise ScenarioError(
                scenario.source,
                "scenario.control_period",
                f"the full body of {robot.name} takes joint commands every {body_period} s: "
                f"expected {body_period} s, got {section.control_period} s",
            )
    if _uses_ismpc(scenario):  # the full body's IS-MPC runs at the body's period (above)
        _check_gait(scenario, robot, check_period=not fullbody, fullbody=fullbody)
    _check_steps(scenario, robot)
    return scenario


__all__ = ["GaitLimits", "gait_limits", "mpc_set", "validate_scenario"]
