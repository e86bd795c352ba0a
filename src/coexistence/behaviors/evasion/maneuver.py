"""The planning-based evasion maneuver (thesis sec. 5.1.1, Fig. 5.2).

Detection to plan, all in closed form::

    track -> n_obs (direction.py) -> n_eva, theta_eva (strategy.py)
          -> unicycle (eq. 5.6-5.11, unicycle.py) -> footsteps every Delta t (footsteps.py)
          -> ZMP (gait.zmp) -> bounded CoM (eq. 3.9, gait.closed_form)

The same unicycle gives the MPC-based path: its velocities (v, omega) of eq. 5.4-5.5, in unicycle
time from ``start_time``, are the IS-MPC's velocity reference (vx = v, vy = 0, omega), Fig. 3.3.
The two paths run the same geometric path at different speeds: the MPC path at |v_bar|, the
planned footsteps at Delta / T_s (:attr:`EvasionParameters.path_speed`), because the steps are
timed by the gait timing and not by the unicycle sample interval Delta t.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.behaviors.evasion.direction import ApproachEstimate, estimate_approach
from coexistence.behaviors.evasion.footsteps import plan_evasion_footsteps
from coexistence.behaviors.evasion.parameters import EvasionParameters
from coexistence.behaviors.evasion.strategy import (
    EvasionDirection,
    EvasionStrategy,
    choose_evasion,
)
from coexistence.behaviors.evasion.unicycle import EvasionUnicycle
from coexistence.errors import require_finite
from coexistence.gait.closed_form import BoundedComTrajectory, ComSamples, rest_start_zmp
from coexistence.gait.footsteps import FootstepPlan
from coexistence.gait.locomotion import VelocityReference
from coexistence.gait.support import closest_point_on_polygon, signed_distance, support_polygon
from coexistence.gait.zmp import PiecewiseLinearZmp, zmp_from_plan
from coexistence.world.frames import poses_to_world
from coexistence.world.motion import Track

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class EvasionManeuver:
    """A planned evasion maneuver.

    Attributes:
        estimate: the obstacle estimate it answers.
        direction: n_obs, n_eva, theta_eva (robot frame at detection).
        unicycle: the reference unicycle (robot frame at detection, unicycle time).
        origin: robot pose (x, y, theta) at detection (m, rad, world), shape (3,).
        start_time: time the maneuver starts (s), the plan's start and the unicycle's t = 0.
        poses: body poses of the footsteps f_0 ... f_K (m, rad, world), shape (K + 1, 3), K =
            ``plan.n_steps``; the last two are equal (the final step brings the feet together).
        plan: the timed footstep plan (f_-1 is the foot beside f_0 at the start).
        zmp: the reference ZMP through the footsteps.
        com: the bounded CoM trajectory of ``zmp`` (eq. 3.9), starting over the initial stance.
        params: the parameters it was planned with.
        planning_time: wall time from the first step of detection to the CoM (s).
    """

    estimate: ApproachEstimate
    direction: EvasionDirection
    unicycle: EvasionUnicycle
    origin: FloatArray
    start_time: float
    poses: FloatArray
    plan: FootstepPlan
    zmp: PiecewiseLinearZmp
    com: BoundedComTrajectory
    params: EvasionParameters
    planning_time: float

    @property
    def strategy(self) -> EvasionStrategy:
        return self.direction.strategy

    @property
    def theta_eva(self) -> float:
        """Final heading relative to the robot at detection (rad)."""
        return self.direction.theta_eva

    @property
    def t_s(self) -> float:
        """Alignment time |theta_eva| / k (s of unicycle time, from ``start_time``)."""
        return self.unicycle.t_s

    @property
    def unicycle_duration(self) -> float:
        """Unicycle time of the sampled path, K_samples Delta t (s), covering at least
        ``params.path_length(theta_eva)``; the velocity reference is zero after it."""
        return (self.poses.shape[0] - 2) * self.params.sample_interval

    @property
    def end_time(self) -> float:
        """Time the footstep plan ends with the feet together (s)."""
        return self.plan.end_time

    def unicycle_velocities(self, t: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """(v (m/s), omega (rad/s)) of eq. 5.4-5.5 at absolute times ``t`` (s), each of the
        shape of ``t``; zero before ``start_time`` and after the path is covered."""
        tau = np.asarray(t, dtype=float) - self.start_time
        v, omega = self.unicycle.inputs(tau)
        running = tau < self.unicycle_duration
        return np.where(running, v, 0.0), np.where(running, omega, 0.0)

    def velocity_reference(self, t: float) -> VelocityReference:
        """The IS-MPC reference at time ``t`` (s): vx = v, vy = 0, omega (robot frame)."""
        v, omega = self.unicycle_velocities(t)
        return VelocityReference(vx=float(v), vy=0.0, omega=float(omega))

    def unicycle_poses(self, t: ArrayLike) -> FloatArray:
        """Unicycle poses at absolute times ``t`` (s), world frame: shape (3,) or (n, 3)."""
        tau = np.minimum(np.asarray(t, dtype=float) - self.start_time, self.unicycle_duration)
        return poses_to_world(self.origin, self.unicycle.poses(tau))

    def com_samples(self, t: ArrayLike) -> ComSamples:
        """CoM, CoM velocity/acceleration and ZMP at times ``t`` (s); before the first ZMP
        knot the first knot is sampled."""
        tt = np.maximum(np.atleast_1d(np.asarray(t, dtype=float)), self.zmp.times[0])
        return self.com.sample(tt)


def plan_maneuver(
    estimate: ApproachEstimate,
    *,
    strategy: EvasionStrategy,
    params: EvasionParameters,
    start_time: float | None = None,
    direction: EvasionDirection | None = None,
    _clock_start: float | None = None,
) -> EvasionManeuver:
    """Plan the evasion from an obstacle estimate (module docstring).

    Args:
        estimate: from :func:`estimate_approach`; its robot pose is the maneuver's origin. The
            plan is made whatever ``estimate.approaching`` says: deciding to evade is the
            caller's (the supervisor's) job.
        strategy: move back or move aside.
        params: the evasion parameters.
        start_time: plan start (s); defaults to the estimate's time (detection).
        direction: the direction to plan (e.g. a candidate of :mod:`.choice`); None: the
            thesis rule for ``strategy`` (:func:`choose_evasion`).
    """
    clock = time.perf_counter() if _clock_start is None else _clock_start
    t0 = estimate.time if start_time is None else float(start_time)
    require_finite("start_time (s)", t0)
    if direction is None:
        direction = choose_evasion(strategy, estimate, params)
    v_bar = params.speed if direction.forward else params.v_bar
    unicycle = EvasionUnicycle(v_bar, params.k, direction.theta_eva)
    poses, plan = plan_evasion_footsteps(
        unicycle,
        origin=estimate.robot_pose,
        step_size=params.step_size,
        path_length=params.path_length(direction.theta_eva, direction.straight_distance),
        step_width=params.step_width,
        timing=params.timing,
        limits=params.limits,
        start_time=t0,
        initial_double_support=params.lead_time,
    )
    zmp = zmp_from_plan(plan)
    standing_com = zmp.points[0].copy()  # the robot stands with its CoM over the stance midpoint
    if params.rest_start:
        zmp = _rest_start(zmp, plan, params)
    com = BoundedComTrajectory(zmp, params.lip.eta, standing_com)
    poses.setflags(write=False)
    return EvasionManeuver(
        estimate=estimate,
        direction=direction,
        unicycle=unicycle,
        origin=estimate.robot_pose,
        start_time=t0,
        poses=poses,
        plan=plan,
        zmp=zmp,
        com=com,
        params=params,
        planning_time=time.perf_counter() - clock,
    )


def _rest_start(
    zmp: PiecewiseLinearZmp, plan: FootstepPlan, params: EvasionParameters
) -> PiecewiseLinearZmp:
    """The ZMP with its first knot moved so the CoM starts at rest over the initial stance;
    the knot is projected into the initial double-support polygon if it falls outside (the
    CoM then starts with the smallest velocity the stance allows)."""
    shifted, z0 = rest_start_zmp(zmp, params.lip.eta, zmp.points[0])
    polygon = support_polygon(plan.phase_at(plan.start_time), params.foot)
    if signed_distance(z0, polygon) >= 0.0:
        return shifted
    points = shifted.points.copy()
    points[0] = closest_point_on_polygon(z0, polygon)
    return PiecewiseLinearZmp(shifted.times, points)


def plan_evasion(
    track: Track,
    robot_pose: ArrayLike,
    *,
    strategy: EvasionStrategy,
    params: EvasionParameters,
    robot_velocity: ArrayLike = (0.0, 0.0),
    start_time: float | None = None,
) -> EvasionManeuver:
    """Detection to plan: estimate n_obs from ``track`` and plan the maneuver.

    Args:
        track: tracked obstacle positions (world frame).
        robot_pose: robot pose (x, y, theta) at the latest observation (m, rad), shape (3,).
        strategy: move back or move aside.
        params: the evasion parameters (:meth:`EvasionParameters.thesis` for ch. 7.1).
        robot_velocity: robot velocity (m/s, world), zero when idle.
        start_time: plan start (s); defaults to the latest observation's time.

    Returns:
        The maneuver; ``maneuver.planning_time`` is the detection-to-plan wall time (s).
    """
    clock = time.perf_counter()
    estimate = estimate_approach(
        track, robot_pose, detection=params.detection, robot_velocity=robot_velocity
    )
    return plan_maneuver(
        estimate, strategy=strategy, params=params, start_time=start_time, _clock_start=clock
    )
