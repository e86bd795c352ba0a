"""Goal reaching (thesis ch. 7.4): reference velocities that drive the robot to a goal.

A unicycle-like law on the robot's heading theta (rad) and position p (m, world), goal g:

    e     = wrap(atan2(g - p) - theta)             heading error (rad)
    omega = clip(k_omega * e, -omega_max, omega_max)
    v_x   = v_max * max(0, cos e) * min(1, |g - p| / slow_distance)
    v_y   = 0

so the robot turns on the spot towards a goal behind it, walks forward at v_max and slows down
linearly within ``slow_distance``; the goal is reached within ``tolerance``. The references go
to the IS-MPC (eq. 3.12) after velocity scaling.

Around obstacles (footstep adaptation active, sec. 5.2), aiming straight at a goal behind an
obstacle fights the eq. 5.13 orientation term: the heading settles between the two and the
robot keeps closing on the obstacle (the ``obstacle_layouts`` campaign: no goal reached in
45 s). So while the straight segment to the goal passes within ``clearance`` of an obstacle
the adaptation acts on, the aimed direction passes that obstacle on the side of its tangent
theta_avo, or on the other side when another obstacle closes that one
(:func:`detour_direction`): the robot follows the obstacle's boundary, as a bug algorithm
does, until the goal is in free view. Around the people standing in the way the loop aims at
the point 0.3 m along a route planned outside their stop areas instead of at the goal
(:mod:`coexistence.framework.route`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.behaviors.footstep_adaptation import ObstacleTerm
from coexistence.errors import require_positive
from coexistence.gait.locomotion import VelocityReference
from coexistence.world.frames import wrap_angle
from coexistence.world.shapes import Shape

FloatArray = NDArray[np.float64]

#: Spacing of the points at which the straight path to the goal is checked (m).
PATH_CHECK_STEP = 0.05

#: Closest points of consecutive cycles this close (m) belong to the same obstacle (a detour
#: keeps its side around it).
SAME_OBSTACLE = 0.3


@dataclass(frozen=True)
class GoalReachingParameters:
    """Gains and limits of the goal-reaching law (SI units)."""

    v_max: float = 0.1
    k_omega: float = 0.6
    omega_max: float = 0.3
    slow_distance: float = 0.3
    tolerance: float = 0.08

    def __post_init__(self) -> None:
        for name in ("v_max", "k_omega", "omega_max", "slow_distance", "tolerance"):
            require_positive(name, getattr(self, name))


def goal_reached(position: ArrayLike, goal: ArrayLike, params: GoalReachingParameters) -> bool:
    """Whether ``position`` (m) is within the tolerance of ``goal`` (m)."""
    d = np.asarray(goal, dtype=float) - np.asarray(position, dtype=float)
    return float(np.hypot(d[0], d[1])) < params.tolerance


@dataclass(frozen=True)
class Detour:
    """Where goal reaching aims instead of the goal, and why (world frame).

    Attributes:
        direction: the aimed direction (rad).
        turn: +1 when the aim is counter-clockwise of the obstacle's direction theta_obs
            (the obstacle passed on the robot's right), -1 clockwise.
        obstacle_point: p_obs of the obstacle being passed (m), shape (2,).
    """

    direction: float
    turn: int
    obstacle_point: FloatArray


def detour_direction(
    position: ArrayLike,
    goal: ArrayLike,
    terms: Sequence[ObstacleTerm],
    obstacles: Sequence[Shape],
    clearance: float,
    *,
    previous: Detour | None = None,
    farther: Sequence[Shape] = (),
    horizon: float = 1.5,
) -> Detour | None:
    """The detour around the nearest obstacle term whose shape comes within ``clearance`` (m)
    of the straight path from ``position`` to ``goal`` (m, world; checked every
    :data:`PATH_CHECK_STEP` over its first ``horizon`` m) and closer than the robot is now;
    None when the path is clear.

    The aim passes that obstacle's closest point p_obs at ``clearance``: theta_obs +- asin(
    clearance / d), theta_obs +- pi/2 once d <= clearance. The side is the one of its tangent
    theta_avo (eq. 5.13), or ``previous``'s side while the same obstacle (p_obs within
    :data:`SAME_OBSTACLE` of ``previous``'s) blocks the path (theta_avo's side flips when the
    robot turns, and a robot turning on the spot between two sides would never pass), unless
    the aim on that side is itself blocked by another obstacle (a term's or one of the
    ``farther`` perceived shapes: a gap narrower than 2 ``clearance``) and the other is not,
    while the robot is still farther than 2 ``clearance`` from p_obs and the other aim is
    within 90 deg of the goal (closer, a change of side turns the robot back).
    ``terms`` are the footstep adaptation's terms of this cycle (their ``obstacle`` indexes
    ``obstacles``)."""
    if not terms:
        return None
    p = np.asarray(position, dtype=float)[:2]
    d = np.asarray(goal, dtype=float)[:2] - p
    distance = float(np.hypot(d[0], d[1]))
    if distance <= 0.0:
        return None
    ahead = math.atan2(d[1], d[0])
    reach = min(distance, horizon)
    blocking = [t for t in terms if _closes_on(p, ahead, reach, obstacles[t.obstacle], clearance)]
    if not blocking:
        return None
    nearest = min(blocking, key=lambda t: t.distance)
    offset = math.asin(min(1.0, clearance / max(nearest.distance, 1e-9)))
    if previous is not None and (
        float(np.hypot(*(previous.obstacle_point - nearest.closest_point))) < SAME_OBSTACLE
    ):
        preferred = previous.turn  # the same obstacle: keep the side
    else:
        preferred = -1 if nearest.bearing > 0.0 else 1  # theta_avo's side
    others = [obstacles[t.obstacle] for t in terms if t is not nearest] + list(farther)

    def blocked(side: int) -> bool:
        aim = nearest.theta_obs + side * offset
        return any(_closes_on(p, aim, horizon, shape, clearance) for shape in others)

    turn = preferred
    other = nearest.theta_obs - preferred * offset
    if (
        nearest.distance > 2.0 * clearance  # decided early: a side change close by turns back
        and math.cos(other - ahead) > 0.0
        and blocked(preferred)
        and not blocked(-preferred)
    ):
        turn = -preferred
    return Detour(wrap_angle(nearest.theta_obs + turn * offset), turn, nearest.closest_point)


def _closes_on(
    start: FloatArray, direction: float, length: float, shape: Shape, clearance: float
) -> bool:
    """Whether the segment of ``length`` m from ``start`` along ``direction`` (rad) comes
    closer than ``clearance`` (m) to ``shape``, and closer than the robot is now (an obstacle
    the robot walks beside or away from does not block), sampled every
    :data:`PATH_CHECK_STEP`."""
    n = max(2, math.ceil(length / PATH_CHECK_STEP) + 1)
    unit = np.array([math.cos(direction), math.sin(direction)])
    points = start + np.linspace(0.0, length, n)[:, None] * unit
    nearest = min(float(shape.distance(q)) for q in points)
    return nearest < min(clearance, float(shape.distance(start)) - 0.2 * PATH_CHECK_STEP)


def goal_reference(
    position: ArrayLike,
    heading: float,
    goal: ArrayLike,
    params: GoalReachingParameters,
    *,
    direction: float | None = None,
) -> VelocityReference:
    """The reference velocities towards ``goal`` (see the module docstring); ``direction``
    (rad, world) replaces the bearing of the goal when given (a detour)."""
    d = np.asarray(goal, dtype=float) - np.asarray(position, dtype=float)
    distance = float(np.hypot(d[0], d[1]))
    if distance < params.tolerance:
        return VelocityReference()
    aim = math.atan2(d[1], d[0]) if direction is None else direction
    error = math.remainder(aim - heading, 2.0 * math.pi)
    omega = max(-params.omega_max, min(params.omega_max, params.k_omega * error))
    vx = params.v_max * max(0.0, math.cos(error)) * min(1.0, distance / params.slow_distance)
    return VelocityReference(vx=vx, vy=0.0, omega=omega)
