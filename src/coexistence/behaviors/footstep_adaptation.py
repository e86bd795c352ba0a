"""Footstep adaptation around obstacles inside the IS-MPC (thesis sec. 5.2, eq. 5.13-5.14).

For the robot at CoM ``c`` (m, world) with heading ``theta`` (rad, world: the walking direction,
the yaw of the support foot) and each obstacle (a convex :class:`~coexistence.world.shapes.Shape`:
disc, thick segment, convex polygon; a moving obstacle is passed as its current shape):

- ``p_obs`` its closest point to ``c``, ``d = |p_obs - c|`` (m);
- ``theta_obs = atan2(p_obs - c)`` the direction from the robot to the obstacle (world) and
  ``phi = wrap(theta_obs - theta)`` its bearing in the robot frame;
- the weight of Fig. 5.8, ``w(phi) = max(0, cos phi)``: 1 straight ahead, falling to 0 at the
  sides and 0 in the whole rear half-plane (only obstacles in front count);
- ``theta_avo = theta_obs -+ pi/2``, the tangent half-line at ``p_obs`` *pointing forwards*
  (cos(theta_avo - theta) >= 0): an obstacle on the left (phi > 0) gives theta_obs - pi/2
  (turn right, away from it), one on the right theta_obs + pi/2; exactly ahead (phi = 0) the
  counter-clockwise tangent theta_obs + pi/2. The choice is self-reinforcing (turning towards
  theta_avo increases |phi|), so no hysteresis is needed;
- the eq. 5.13 term added to the first stage (eq. 3.11) for every decision footstep j of the
  horizon: ``k_obs w(phi) / d^2 (theta_j - theta_avo)^2`` (an
  :class:`~coexistence.gait.ismpc.OrientationCost`, target unwrapped next to ``theta``);
- the forbidden half-plane of eq. 5.14: ``n_obs = (c - p_obs) / d`` (from the obstacle to the
  robot) and ``B = p_obs + (lambda + rho) n_obs``; every decision footstep centre obeys
  ``n_obs^T (p_f - B) >= 0`` (B moved back when the feet on the ground are deeper inside it
  than the horizon's steps can recover, so the QP stays feasible). For a convex obstacle the
  whole obstacle lies in
  ``n_obs^T (x - p_obs) <= 0`` (``p_obs`` is its projection of ``c``), so a sole whose
  circumradius is ``rho`` and whose centre satisfies the constraint keeps a clearance of at
  least ``lambda`` from the obstacle: ``lambda`` is the clearance of the *sole*, the thesis's B
  (on the footstep location) is at ``lambda + rho``.

Several obstacles: every obstacle within ``activation_distance`` of the CoM contributes both its
cost term (the terms add up, each weighted by its own ``w / d^2``) and its half-plane (one
constraint per obstacle and decision footstep); obstacles farther away are ignored. The
constraint is kept for obstacles behind the robot too (never step onto anything); only the cost
term is restricted to the front half-plane. Non-convex polygons: the half-plane through the
closest point does not bound them, so the clearance guarantee does not hold (split them into
convex parts).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError, require_non_negative, require_positive
from coexistence.gait.footsteps import Footstep, Side
from coexistence.gait.ismpc import IsMpc, MpcParameters, OrientationCost
from coexistence.gait.ismpc.footstep_timing import horizon_structure
from coexistence.gait.ismpc.problem import FootstepHalfPlane, half_plane
from coexistence.gait.support import foot_rectangle
from coexistence.gait.timing import FootGeometry
from coexistence.world.frames import wrap_angle
from coexistence.world.shapes import Shape

FloatArray = NDArray[np.float64]

#: Distances below this (m) are treated as contact: d is clipped to it in 1/d^2 and n_obs.
MIN_DISTANCE = 1e-6


def sole_circumradius(foot: FootGeometry) -> float:
    """rho = half the diagonal of the sole rectangle (m): no sole point is farther from its
    centre, whatever the yaw."""
    return 0.5 * math.hypot(foot.length, foot.width)


@dataclass(frozen=True)
class FootstepAdaptationParameters:
    """Parameters of footstep adaptation (sec. 5.2), SI units.

    Attributes:
        k_obs: scale of the obstacle term of eq. 5.13 (rad^-2 s^-2 m^2, so that
            k_obs w / d^2 has the units of eq. 3.11's terms per rad^2); thesis 0.05.
        safety_distance: lambda, the clearance kept between any sole and any obstacle (m).
        sole_radius: rho, circumradius of the sole (m); B is placed at lambda + rho.
        activation_distance: obstacles whose closest point is farther than this from the CoM
            are ignored (m).
        step_reach: how far (m) every step can move away from an obstacle whatever the
            direction: min(x_f^max, y_f^max) of eq. 3.14; B is moved back for a stance inside
            the half-plane only beyond what the steps of the horizon can recover
            (:func:`relaxed_point_b`).
    """

    k_obs: float = 0.05
    safety_distance: float = 0.05
    sole_radius: float = 0.0
    activation_distance: float = 1.0
    step_reach: float = 0.0

    def __post_init__(self) -> None:
        require_non_negative("FootstepAdaptationParameters.k_obs", self.k_obs)
        require_non_negative("FootstepAdaptationParameters.safety_distance", self.safety_distance)
        require_non_negative("FootstepAdaptationParameters.sole_radius", self.sole_radius)
        require_positive(
            "FootstepAdaptationParameters.activation_distance", self.activation_distance
        )
        require_non_negative("FootstepAdaptationParameters.step_reach", self.step_reach)

    @classmethod
    def for_mpc(
        cls,
        parameters: MpcParameters,
        *,
        k_obs: float = 0.05,
        safety_distance: float = 0.05,
        activation_distance: float = 1.0,
    ) -> FootstepAdaptationParameters:
        """The set for a gait generator: ``sole_radius`` from its sole geometry, ``step_reach``
        from its footstep box (eq. 3.14)."""
        return cls(
            k_obs,
            safety_distance,
            sole_circumradius(parameters.foot),
            activation_distance,
            min(parameters.feasibility_x, parameters.feasibility_y),
        )

    @property
    def boundary_offset(self) -> float:
        """lambda + rho (m): distance of B from the closest obstacle point."""
        return self.safety_distance + self.sole_radius


def obstacle_weight(bearing: float) -> float:
    """w of Fig. 5.8 at the bearing phi = theta_obs - theta (rad): max(0, cos phi)."""
    return max(0.0, math.cos(bearing))


def avoidance_heading(theta_obs: float, heading: float) -> float:
    """theta_avo = theta_obs -+ pi/2 (rad, world), the forward tangent (see module docstring),
    unwrapped to within pi of ``heading``."""
    bearing = wrap_angle(theta_obs - heading)
    theta_avo = theta_obs - 0.5 * math.pi if bearing > 0.0 else theta_obs + 0.5 * math.pi
    return heading + wrap_angle(theta_avo - heading)


@dataclass(frozen=True)
class ObstacleTerm:
    """What one obstacle contributes to one MPC cycle (eq. 5.13-5.14), world frame.

    Attributes:
        obstacle: index of the obstacle in the list given.
        closest_point: p_obs (m), shape (2,).
        distance: d = |p_obs - c| (m).
        theta_obs: direction from the CoM to p_obs (rad).
        bearing: phi = wrap(theta_obs - theta) (rad).
        weight: w(phi) (Fig. 5.8).
        theta_avo: the tangent orientation (rad), unwrapped next to the heading.
        cost_weight: k_obs w / d^2, the weight of (theta_j - theta_avo)^2 in eq. 5.13.
        normal: n_obs, unit, from the obstacle towards the robot, shape (2,).
        point_b: B (m), shape (2,).
    """

    obstacle: int
    closest_point: FloatArray
    distance: float
    theta_obs: float
    bearing: float
    weight: float
    theta_avo: float
    cost_weight: float
    normal: FloatArray
    point_b: FloatArray

    def margin(self, footstep_position: ArrayLike) -> float:
        """n_obs^T (p_f - B) (m): >= 0 where eq. 5.14 allows the footstep centre."""
        return float(self.normal @ (np.asarray(footstep_position, dtype=float) - self.point_b))


@dataclass(frozen=True)
class AdaptationHooks:
    """The arguments of :meth:`IsMpc.step` for one cycle, the terms they come from, and the
    number of decision footsteps M each term applies to."""

    orientation_costs: tuple[OrientationCost, ...]
    half_planes: tuple[FootstepHalfPlane, ...]
    terms: tuple[ObstacleTerm, ...]
    n_footsteps: int = 0

    @classmethod
    def empty(cls) -> AdaptationHooks:
        return cls((), (), ())

    def passing(self, point: FloatArray, turn: int) -> AdaptationHooks:
        """These hooks with the obstacle whose p_obs is ``point`` (m, (2,)) passed on the side
        ``turn`` (:class:`~coexistence.framework.goal.Detour`: +1 on the robot's right,
        theta_avo = theta_obs + pi/2; -1 on its left, theta_obs - pi/2) instead of the forward
        tangent's. Goal reaching's detour may choose the other side (the forward side's aim
        closes a gap with another object): the eq. 5.13 term then follows it, or the two pull
        the footstep yaws to opposite tangents and the robot turns on the spot for good."""
        terms = tuple(
            _on_side(t, turn) if np.array_equal(t.closest_point, point) else t for t in self.terms
        )
        if all(a is b for a, b in zip(terms, self.terms, strict=True)):
            return self
        costs = _orientation_costs(terms, self.n_footsteps)
        return dataclasses.replace(self, orientation_costs=costs, terms=terms)


def _on_side(term: ObstacleTerm, turn: int) -> ObstacleTerm:
    """``term`` with its tangent on the side ``turn``; ``term`` itself when it is there
    already (to rounding: the tangent recomputed on its own side may differ by 1e-16 rad)."""
    theta = _side_tangent(term, turn)
    if abs(theta - term.theta_avo) <= 1e-9:
        return term
    return dataclasses.replace(term, theta_avo=theta)


def _side_tangent(term: ObstacleTerm, turn: int) -> float:
    """theta_obs + turn pi/2 (rad), unwrapped next to the heading the term was built with
    (theta_obs - phi up to a turn, and within pi/2 of the term's forward tangent)."""
    heading = term.theta_avo + wrap_angle(term.theta_obs - term.bearing - term.theta_avo)
    return heading + wrap_angle(term.theta_obs + turn * 0.5 * math.pi - heading)


def _orientation_costs(
    terms: Sequence[ObstacleTerm], n_footsteps: int
) -> tuple[OrientationCost, ...]:
    """The eq. 5.13 cost of every weighted term on each of the ``n_footsteps`` decision
    footsteps."""
    return tuple(
        OrientationCost(j, t.cost_weight, t.theta_avo)
        for t in terms
        if t.cost_weight > 0.0
        for j in range(n_footsteps)
    )


def obstacle_term(
    obstacle: Shape,
    com: ArrayLike,
    heading: float,
    parameters: FootstepAdaptationParameters,
    *,
    index: int = 0,
) -> ObstacleTerm:
    """The eq. 5.13/5.14 quantities of one ``obstacle`` for the robot at ``com`` (m, (2,))
    heading ``heading`` (rad, world)."""
    c = np.asarray(com, dtype=float)
    if c.shape != (2,):
        raise ParameterError(f"com must have shape (2,), got {c.shape}")
    p_obs = np.asarray(obstacle.closest_point(c), dtype=float)
    offset = c - p_obs
    distance = float(math.hypot(offset[0], offset[1]))
    d = max(distance, MIN_DISTANCE)
    if distance < MIN_DISTANCE:  # CoM on the obstacle: n_obs undefined, take the heading back
        normal = -np.array([math.cos(heading), math.sin(heading)])
    else:
        normal = offset / d
    theta_obs = math.atan2(-normal[1], -normal[0])
    bearing = wrap_angle(theta_obs - heading)
    weight = obstacle_weight(bearing)
    return ObstacleTerm(
        obstacle=index,
        closest_point=p_obs,
        distance=distance,
        theta_obs=theta_obs,
        bearing=bearing,
        weight=weight,
        theta_avo=avoidance_heading(theta_obs, heading),
        cost_weight=parameters.k_obs * weight / d**2,
        normal=normal,
        point_b=p_obs + parameters.boundary_offset * normal,
    )


class FootstepAdaptation:
    """Builds the footstep-adaptation hooks of :meth:`IsMpc.step` every cycle (sec. 5.2).

    Stateless between cycles: give the obstacles (current shapes) each time.
    """

    def __init__(self, parameters: FootstepAdaptationParameters) -> None:
        self.parameters = parameters

    def terms(
        self, com: ArrayLike, heading: float, obstacles: Sequence[Shape]
    ) -> tuple[ObstacleTerm, ...]:
        """The terms of the obstacles within ``activation_distance`` of ``com``."""
        p = self.parameters
        terms = (obstacle_term(o, com, heading, p, index=i) for i, o in enumerate(obstacles))
        return tuple(t for t in terms if t.distance <= p.activation_distance)

    def hooks(
        self,
        com: ArrayLike,
        heading: float,
        obstacles: Sequence[Shape],
        n_footsteps: int,
        *,
        stance: FloatArray | None = None,
    ) -> AdaptationHooks:
        """``orientation_costs`` and ``half_planes`` for the ``n_footsteps`` (M) decision
        footsteps of a cycle: every term applies to every footstep j = 0..M-1.

        ``stance`` (m, world, shape (k, 2)): the footsteps on the ground. A robot whose stance
        is already deep inside a forbidden half-plane (an object perceived late, or mapped
        next to a stopped robot) cannot leave it in one step, and eq. 5.14 would make the QP
        infeasible; B of decision footstep j is then moved back to where j + 1 steps of
        ``step_reach`` from the stance foot nearest the obstacle get (:func:`relaxed_point_b`)."""
        terms = self.terms(com, heading, obstacles)
        if not terms:
            return AdaptationHooks.empty()
        reach = self.parameters.step_reach
        planes = tuple(
            half_plane(j, t.normal, relaxed_point_b(t, stance, (j + 1) * reach))
            for t in terms
            for j in range(n_footsteps)
        )
        return AdaptationHooks(_orientation_costs(terms, n_footsteps), planes, terms, n_footsteps)

    def hooks_for(
        self, mpc: IsMpc, t: float, com: ArrayLike, heading: float, obstacles: Sequence[Shape]
    ) -> AdaptationHooks:
        """:meth:`hooks` with M taken from ``mpc``'s horizon at time ``t`` (s) and the stance
        from its two latest touched-down footsteps."""
        feet = mpc.fixed_footsteps
        latest = sorted(feet)[-2:]
        stance = np.array([feet[j].position for j in latest], dtype=float).reshape(-1, 2)
        return self.hooks(com, heading, obstacles, decision_footsteps(mpc, t), stance=stance)


def relaxed_point_b(
    term: ObstacleTerm, stance: FloatArray | None, reach: float = 0.0
) -> FloatArray:
    """B of eq. 5.14 for a footstep that can get ``reach`` (m) farther from the obstacle than
    the stance foot nearest it (m, world, shape (2,)): the thesis's B when that is enough
    (margin + reach >= 0), else moved back along n_obs by the shortfall."""
    if stance is None or not len(stance):
        return term.point_b
    shortfall = float(np.min((stance - term.point_b) @ term.normal)) + reach
    if shortfall >= 0.0:
        return term.point_b
    return term.point_b + shortfall * term.normal


def decision_footsteps(mpc: IsMpc, t: float) -> int:
    """M, the number of decision footsteps of ``mpc``'s cycle at time ``t`` (s)."""
    return horizon_structure(mpc.clock, mpc.sample_at(t)).n_free


def sole_clearance(
    footsteps: Sequence[tuple[float, float, float]] | FloatArray,
    foot: FootGeometry,
    obstacles: Sequence[Shape],
) -> float:
    """Smallest distance (m) from any sole (footsteps as rows (x, y, yaw), shape (k, 3)) to any
    obstacle; inf without obstacles or footsteps."""
    best = math.inf
    for x, y, yaw in np.asarray(footsteps, dtype=float).reshape(-1, 3):
        sole = foot_rectangle(Footstep(float(x), float(y), float(yaw), Side.LEFT), foot)
        for o in obstacles:
            best = min(best, float(o.distance_to_polygon(sole)))
    return best
