"""Social-force pedestrians (Helbing & Molnar 1995) that react to the robot, with the robot
behaviors of HuNavSim (Pérez-Higueras et al. 2023).

The law (world frame, SI units). Person a at x_a with velocity v_a and desired speed v0
towards its goal (unit direction e_a) accelerates by

    dv_a/dt = (v0 e_a - v_a) / tau                                  driving term
              + sum_b w(e_a, d_ab) f_ab                             other agents (people, robot)
              + sum_B U0/R exp(-|r_aB|/R) r_aB/|r_aB|               obstacles

with the repulsion of agent b the gradient of V_ab(b) = V0 exp(-b/sigma) over the semi-minor
axis b of the ellipse through x_a with foci x_b and x_b + v_b dt_s:

    2 b = sqrt((|r| + |r - y|)^2 - |y|^2),  r = x_a - x_b,  y = v_b dt_s,
    f_ab = -grad_r V_ab = V0/sigma exp(-b/sigma) (|r| + |r - y|) / (4 b) (r/|r| + (r - y)/|r - y|)

(for y = 0: b = |r| and f_ab = V0/sigma exp(-|r|/sigma) r/|r|). Helbing & Molnar's agents
are points; ours have bodies, so the potential is measured from contact, V0 exp(-(b - r_ab) /
sigma) with r_ab the sum of the two radii (as in Helbing, Farkas & Vicsek 2000): V0 scaled by
exp(r_ab / sigma). Without it two people of 0.25 m pass 0.27 m apart, i.e. overlapping.
w = 1 for an agent within the view half-angle phi of the walking direction, c < 1 behind.
r_aB is x_a minus the closest point of obstacle B. The speed is capped at v_max = 1.3 v0;
integration is semi-implicit Euler (v, then x with the new v).

The robot is one of the agents b, with its position and velocity, for every behavior except
"impassive". Behaviors (per person, once the robot is *noticed*: within ``reaction_distance``
and within the view half-angle):

- ``regular``: the robot is one more agent (the law above);
- ``impassive``: the robot is a static obstacle (its disc, the obstacle term), no anticipation;
- ``surprised``: stops (v0 = 0) and faces the robot for ``behavior_duration``, then walks on;
- ``scared``: while the robot is noticed, walks at ``scared_speed_factor`` v0 with an extra
  repulsion ``scared_strength exp(-clearance / scared_range)`` away from the robot;
- ``curious``: for ``behavior_duration`` its goal is the robot, approached at
  ``curious_speed_factor`` v0 and stopping at ``curious_distance`` (the personal zone);
- ``threatening``: for ``behavior_duration`` its goal is the point ``threatening_distance``
  ahead of the robot (along the robot's heading), to block its path, at
  ``threatening_speed_factor`` v0.

The surprised, curious and threatening reactions happen once; afterwards the person is regular.
Defaults: Helbing & Molnar's tau = 0.5 s, V0 = 2.1 m^2/s^2, sigma = 0.3 m, dt_s = 2 s,
U0 = 10 m^2/s^2, R = 0.2 m, phi = 100 deg, c = 0.5.

:class:`SocialForcePerson` holds one person's static parameters; :meth:`initial_state` builds
the mutable :class:`PedestrianState` that the simulation advances with
``state.step(dt, robot, others_xy, others_v, obstacles)`` (the robot as a :class:`RobotAgent`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import (
    ParameterError,
    SensorInputError,
    finite_vector,
    require_finite,
    require_non_negative,
    require_positive,
)
from coexistence.world.shapes import Shape

FloatArray = NDArray[np.float64]


class PedestrianBehavior(Enum):
    """HuNavSim's reactions to the robot (see the module docstring)."""

    REGULAR = "regular"
    IMPASSIVE = "impassive"
    SURPRISED = "surprised"
    SCARED = "scared"
    CURIOUS = "curious"
    THREATENING = "threatening"


#: The behaviors whose reaction happens once, for ``behavior_duration``.
ONCE = (PedestrianBehavior.SURPRISED, PedestrianBehavior.CURIOUS, PedestrianBehavior.THREATENING)


@dataclass(frozen=True)
class SocialForceParameters:
    """Constants of the social-force law and of the behaviors (SI units; see the module
    docstring for the symbols)."""

    relaxation_time: float = 0.5
    max_speed_factor: float = 1.3
    social_strength: float = 2.1
    social_range: float = 0.3
    step_time: float = 2.0
    obstacle_strength: float = 10.0
    obstacle_range: float = 0.2
    view_angle: float = math.radians(100.0)
    out_of_view_weight: float = 0.5
    goal_tolerance: float = 0.2
    reaction_distance: float = 3.6
    behavior_duration: float = 10.0
    scared_strength: float = 5.0
    scared_range: float = 1.0
    scared_speed_factor: float = 0.6
    curious_distance: float = 1.2
    curious_speed_factor: float = 0.5
    threatening_distance: float = 1.0
    threatening_speed_factor: float = 1.3
    right_bias: float = math.radians(10.0)
    """The agents' repulsion is turned this much clockwise (rad, towards the person's right):
    pedestrians' preference for passing on the right (Helbing & Molnar 1995, sec. II). Without
    it two agents meeting exactly head-on -- a person whose goal lies straight behind a standing
    robot -- stop facing each other for good: the law is symmetric about their line."""

    def __post_init__(self) -> None:
        for name in (
            "relaxation_time", "max_speed_factor", "social_range", "step_time",
            "obstacle_range", "view_angle", "goal_tolerance", "reaction_distance",
            "behavior_duration", "scared_range", "curious_speed_factor",
            "threatening_speed_factor",
        ):  # fmt: skip
            require_positive(name, getattr(self, name))
        for name in (
            "social_strength", "obstacle_strength", "scared_strength", "curious_distance",
            "threatening_distance", "scared_speed_factor",
        ):  # fmt: skip
            require_non_negative(name, getattr(self, name))
        if not 0.0 <= self.out_of_view_weight <= 1.0:
            raise ParameterError(
                f"out_of_view_weight must be in [0, 1], got {self.out_of_view_weight}"
            )
        if not abs(self.right_bias) < 0.5 * math.pi:
            raise ParameterError(f"right_bias must be in (-pi/2, pi/2) rad, got {self.right_bias}")
        if self.view_angle > math.pi:
            raise ParameterError(f"view_angle is a half angle in (0, pi], got {self.view_angle}")


@dataclass(frozen=True)
class RobotAgent:
    """The robot as the people see it: ``position`` (m, (2,)), ``velocity`` (m/s, (2,)),
    ``heading`` (rad, world) and the ``radius`` of its disc (m)."""

    position: FloatArray
    velocity: FloatArray
    heading: float = 0.0
    radius: float = 0.15

    def __post_init__(self) -> None:
        for name in ("position", "velocity"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (2,) or not np.isfinite(value).all():
                raise SensorInputError(f"robot {name} must be a finite (2,) vector, got {value!r}")
            object.__setattr__(self, name, value)
        if not math.isfinite(self.heading):
            raise SensorInputError(f"robot heading must be finite, got {self.heading}")
        require_positive("robot radius (m)", self.radius)


def elliptical_repulsion(
    r: ArrayLike, step: ArrayLike, strength: float, sigma: float, contact: ArrayLike = 0.0
) -> FloatArray:
    """f_ab = -grad_r V0 exp(-(b(r) - r_ab)/sigma) for relative positions ``r`` = x_a - x_b
    (m, (k, 2)), the other agents' steps ``step`` = v_b dt_s (m, (k, 2)) and the contact
    distances ``contact`` r_ab (m, scalar or (k,)); returns (k, 2) m/s^2."""
    rr = np.atleast_2d(np.asarray(r, dtype=float))
    y = np.atleast_2d(np.asarray(step, dtype=float))
    n1 = np.maximum(np.linalg.norm(rr, axis=1), 1e-9)
    ry = rr - y
    n2 = np.maximum(np.linalg.norm(ry, axis=1), 1e-9)
    s = n1 + n2
    b = 0.5 * np.sqrt(np.maximum(s * s - np.einsum("ki,ki->k", y, y), 0.0))
    b = np.maximum(b, 1e-9)
    r_ab = np.asarray(contact, dtype=float)
    scale = strength / sigma * np.exp(-(b - r_ab) / sigma) * s / (4.0 * b)
    return scale[:, None] * (rr / n1[:, None] + ry / n2[:, None])


def obstacle_repulsion(r: ArrayLike, strength: float, range_: float) -> FloatArray:
    """U0/R exp(-|r|/R) r/|r| for ``r`` = x_a minus obstacle closest points (m, (m, 2));
    returns the (m, 2) accelerations (m/s^2)."""
    rr = np.atleast_2d(np.asarray(r, dtype=float))
    d = np.maximum(np.linalg.norm(rr, axis=1), 1e-9)
    return (strength / range_ * np.exp(-d / range_) / d)[:, None] * rr


def view_weights(direction: FloatArray, to_others: FloatArray, phi: float, c: float) -> FloatArray:
    """w = 1 for the others within half-angle ``phi`` of unit ``direction`` (their offsets
    ``to_others``, (k, 2)), else ``c``; 1 for everyone when ``direction`` is zero."""
    if not np.any(direction):
        return np.ones(len(to_others))
    d = np.maximum(np.linalg.norm(to_others, axis=1), 1e-9)
    return np.where(to_others @ direction >= d * math.cos(phi), 1.0, c)


@dataclass(frozen=True)
class SocialForcePerson:
    """Static parameters of a social-force pedestrian.

    Attributes:
        start: initial position (m, (2,)); goal: destination (m, (2,)).
        speed: desired speed v0 (m/s), > 0.
        behavior: its reaction to the robot.
        radius: its body radius (m).
        start_time: it stands at ``start`` before (s).
        parameters: the law's constants.
    """

    start: FloatArray
    goal: FloatArray
    speed: float
    behavior: PedestrianBehavior = PedestrianBehavior.REGULAR
    start_time: float = 0.0
    parameters: SocialForceParameters = field(default_factory=SocialForceParameters)
    radius: float = 0.25

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", finite_vector("start (m)", self.start, 2))
        object.__setattr__(self, "goal", finite_vector("goal (m)", self.goal, 2))
        require_positive("speed (m/s)", self.speed)
        require_positive("radius (m)", self.radius)
        require_finite("start_time (s)", self.start_time)
        if not isinstance(self.behavior, PedestrianBehavior):
            raise ParameterError(f"behavior must be a PedestrianBehavior, got {self.behavior!r}")

    def initial_state(self) -> PedestrianState:
        """The mutable state at ``start_time``: at rest at ``start``, facing the goal."""
        d = self.goal - self.start
        heading = math.atan2(d[1], d[0]) if np.any(d) else 0.0
        return PedestrianState(self, self.start.copy(), np.zeros(2), self.start_time, heading)


@dataclass
class PedestrianState:
    """Mutable state of a :class:`SocialForcePerson`: position (m, (2,)), velocity (m/s,
    (2,)), time (s), heading (rad: where it looks), and its reaction (``reacting_since``, s,
    or None; ``reacted`` once a one-off reaction ended)."""

    person: SocialForcePerson
    position: FloatArray
    velocity: FloatArray
    time: float
    heading: float
    reacting_since: float | None = None
    reacted: bool = False

    def notices(self, robot: RobotAgent) -> bool:
        """Whether the robot is within the reaction distance and the view half-angle."""
        p = self.person.parameters
        offset = robot.position - self.position
        d = float(np.hypot(*offset))
        if d > p.reaction_distance:
            return False
        if d == 0.0:
            return True
        facing = np.array([math.cos(self.heading), math.sin(self.heading)])
        return float(offset @ facing) >= d * math.cos(p.view_angle)

    def acceleration(
        self,
        robot: RobotAgent,
        others_xy: FloatArray,
        others_v: FloatArray,
        obstacles: Sequence[Shape],
        others_radius: FloatArray | None = None,
    ) -> tuple[FloatArray, float]:
        """(dv/dt (m/s^2, (2,)), the speed cap (m/s)) at the current state."""
        person, p = self.person, self.person.parameters
        behavior = person.behavior
        goal, v0 = person.goal, person.speed
        to_robot = robot.position - self.position
        d_robot = float(np.hypot(*to_robot))
        reacting = self.reacting_since is not None
        extra = np.zeros(2)
        robot_is_agent = behavior is not PedestrianBehavior.IMPASSIVE
        if behavior is PedestrianBehavior.SURPRISED and reacting:
            v0 = 0.0
        elif behavior is PedestrianBehavior.CURIOUS and reacting:
            goal = robot.position
            v0 = 0.0 if d_robot <= p.curious_distance else p.curious_speed_factor * v0
        elif behavior is PedestrianBehavior.THREATENING and reacting:
            ahead = np.array([math.cos(robot.heading), math.sin(robot.heading)])
            goal = robot.position + p.threatening_distance * ahead
            v0 = p.threatening_speed_factor * v0
        elif behavior is PedestrianBehavior.SCARED and self.notices(robot):
            v0 = p.scared_speed_factor * v0
            clearance = max(d_robot - robot.radius, 0.0)
            away = -to_robot / max(d_robot, 1e-9)
            extra = p.scared_strength * math.exp(-clearance / p.scared_range) * away
        to_goal = goal - self.position
        dist_goal = float(np.hypot(*to_goal))
        tolerance = 0.05 if goal is not person.goal else p.goal_tolerance
        e = to_goal / dist_goal if dist_goal > tolerance else np.zeros(2)
        accel = (v0 * e - self.velocity) / p.relaxation_time + extra
        agents_xy, agents_v = others_xy, others_v
        radii = np.full(len(others_xy), person.radius) if others_radius is None else others_radius
        if robot_is_agent:
            agents_xy = np.vstack([others_xy.reshape(-1, 2), robot.position])
            agents_v = np.vstack([others_v.reshape(-1, 2), robot.velocity])
            radii = np.append(radii, robot.radius)
        if len(agents_xy):
            f = elliptical_repulsion(
                self.position - agents_xy, agents_v * p.step_time, p.social_strength,
                p.social_range, person.radius + radii,
            )  # fmt: skip
            speed = float(np.hypot(*self.velocity))
            walking = self.velocity / speed if speed > 1e-6 else e
            w = view_weights(walking, agents_xy - self.position, p.view_angle,
                             p.out_of_view_weight)  # fmt: skip
            push = (w[:, None] * f).sum(axis=0)
            if p.right_bias:
                c, s = math.cos(p.right_bias), math.sin(p.right_bias)
                push = np.array([c * push[0] + s * push[1], -s * push[0] + c * push[1]])
            accel = accel + push
        points = [np.asarray(s.closest_point(self.position), dtype=float) for s in obstacles]
        if not robot_is_agent:
            points.append(robot.position - robot.radius * to_robot / max(d_robot, 1e-9))
        if points:
            accel = accel + obstacle_repulsion(
                self.position - np.array(points), p.obstacle_strength, p.obstacle_range
            ).sum(axis=0)
        return accel, p.max_speed_factor * max(v0, person.speed)

    def step(
        self,
        dt: float,
        robot: RobotAgent,
        others_xy: ArrayLike = (),
        others_v: ArrayLike = (),
        obstacles: Sequence[Shape] = (),
        others_radius: ArrayLike | None = None,
    ) -> None:
        """Advance by ``dt`` (s) among the other people (positions (k, 2) m, velocities
        (k, 2) m/s, NaN rows ignored, radii (k,) m, default this person's), the robot and the
        static obstacles."""
        require_positive("dt (s)", dt)
        if self.time + dt <= self.person.start_time:
            self.time += dt
            return
        xy = np.asarray(others_xy, dtype=float).reshape(-1, 2)
        v = np.asarray(others_v, dtype=float).reshape(-1, 2)
        keep = np.all(np.isfinite(xy), axis=1) & np.all(np.isfinite(v), axis=1)
        p = self.person.parameters
        if self.person.behavior in ONCE:
            if self.reacting_since is None and not self.reacted and self.notices(robot):
                self.reacting_since = self.time
            elif (
                self.reacting_since is not None
                and self.time - self.reacting_since >= p.behavior_duration
            ):
                self.reacting_since, self.reacted = None, True
        radii = None
        if others_radius is not None:
            radii = np.asarray(others_radius, dtype=float).reshape(-1)[keep]
        accel, cap = self.acceleration(robot, xy[keep], v[keep], obstacles, radii)
        velocity = self.velocity + accel * dt
        speed = float(np.hypot(*velocity))
        if speed > cap:
            velocity = velocity * (cap / speed)
            speed = cap
        self.velocity = velocity
        self.position = self.position + velocity * dt
        self.time += dt
        if self.person.behavior is PedestrianBehavior.SURPRISED and self.reacting_since is not None:
            offset = robot.position - self.position
            self.heading = math.atan2(offset[1], offset[0])
        elif speed > 0.05:
            self.heading = math.atan2(velocity[1], velocity[0])
