"""Footsteps sampled along the evasion unicycle (thesis sec. 5.1.1, Fig. 5.4).

The unicycle path is sampled every Delta t = Delta / |v_bar| (Delta the step size), so that
consecutive samples are one path length Delta apart; sample j becomes the body pose of footstep
f_j, displaced alternately left and right by half the step width
(:func:`coexistence.gait.footsteps.plan_along_poses`). A last footstep beside the final one
brings the feet together. Steps are then timed by the gait timing, not by the unicycle time.

Kinematic feasibility is checked, not clamped: between consecutive footsteps the body
displacement (the chord between samples, at most Delta) must not exceed ``max_step_length``,
the yaw change (at most k Delta t) must not exceed ``max_turn_per_step``, and the swing foot
must land on its own side of the support foot at least ``min_lateral_separation`` away (soles
side by side, legs not crossing). A violation raises :class:`PlanningError` naming the step.
:class:`~coexistence.behaviors.evasion.parameters.EvasionParameters` checks the nominal
Delta and k Delta t against the same limits when it is built, so a violation here means the
path was built with other parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.behaviors.evasion.unicycle import EvasionUnicycle
from coexistence.errors import PlanningError, require_non_negative, require_positive
from coexistence.gait.footsteps import FootstepPlan, Side, plan_along_poses
from coexistence.gait.timing import GaitTiming
from coexistence.world.frames import poses_to_world, wrap_angles

FloatArray = NDArray[np.float64]

#: Rounding slack on the kinematic limits (m or rad).
_SLACK = 1e-9


@dataclass(frozen=True)
class KinematicLimits:
    """Stepping limits between consecutive footsteps f_(j-1) -> f_j.

    Attributes:
        max_step_length: largest body displacement per step (m), > 0.
        max_turn_per_step: largest yaw change per step (rad), > 0.
        min_lateral_separation: smallest lateral offset of f_j from f_(j-1), in the frame of
            f_(j-1) and towards f_j's side (m), >= 0.
    """

    max_step_length: float
    max_turn_per_step: float
    min_lateral_separation: float = 0.0

    def __post_init__(self) -> None:
        require_positive("max_step_length (m)", self.max_step_length)
        require_positive("max_turn_per_step (rad)", self.max_turn_per_step)
        require_non_negative("min_lateral_separation (m)", self.min_lateral_separation)

    @classmethod
    def nao(cls) -> KinematicLimits:
        """NAO: 0.08 m per step and 0.524 rad (30 deg) per step (NAOqi's maxima MaxStepX,
        MaxStepTheta); soles (0.088 m wide) side by side at least 0.06 m apart in y."""
        return cls(max_step_length=0.08, max_turn_per_step=0.524, min_lateral_separation=0.06)


def sample_times(unicycle: EvasionUnicycle, step_size: float, path_length: float) -> FloatArray:
    """Unicycle sample times j Delta t, Delta t = Delta / |v_bar|, j = 0..K, covering
    ``path_length`` (m): K = ceil(path_length / Delta), shape (K + 1,)."""
    require_positive("step_size Delta (m)", step_size)
    require_positive("path_length (m)", path_length)
    n = max(1, math.ceil(path_length / step_size - 1e-9))
    return np.arange(n + 1, dtype=float) * (step_size / abs(unicycle.v_bar))


def evasion_poses(
    unicycle: EvasionUnicycle, step_size: float, path_length: float, origin: ArrayLike
) -> FloatArray:
    """Body poses of the footsteps in the world, shape (K + 2, 3): the samples of
    :func:`sample_times` mapped from the robot frame at ``origin`` (x, y, theta), plus the last
    sample repeated (the final step brings the feet together)."""
    local = unicycle.poses(sample_times(unicycle, step_size, path_length))
    world = poses_to_world(origin, local)
    return np.vstack([world, world[-1:]])


def first_support_side(unicycle: EvasionUnicycle) -> Side:
    """The foot that stays down first: the first swing foot is on the side the path bends to
    (the legs open rather than cross). Left for a straight path."""
    lateral = unicycle.turn_sign * math.copysign(1.0, unicycle.v_bar)  # sign of y(t) on the arc
    return Side.LEFT if lateral <= 0.0 else Side.RIGHT


def check_kinematics(poses: ArrayLike, plan: FootstepPlan, limits: KinematicLimits) -> None:
    """Raise :class:`PlanningError` if a step f_(j-1) -> f_j breaks ``limits``.

    Args:
        poses: the body poses the plan was built from, shape (K + 1, 3).
        plan: footsteps f_-1 ... f_K (f_-1 is checked against f_0 as well).
        limits: the stepping limits.
    """
    p = np.asarray(poses, dtype=float)
    feet = plan.as_array()  # rows f_-1 .. f_K: (time, x, y, yaw, side)
    chord = np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1]))
    turn = np.abs(wrap_angles(np.diff(p[:, 2])))
    prev, nxt = feet[:-1], feet[1:]
    dx, dy = nxt[:, 1] - prev[:, 1], nxt[:, 2] - prev[:, 2]
    c, s = np.cos(prev[:, 3]), np.sin(prev[:, 3])
    lateral = (-s * dx + c * dy) * nxt[:, 4]
    bad_length = np.flatnonzero(chord > limits.max_step_length + _SLACK)
    if bad_length.size:
        j = int(bad_length[0]) + 1
        raise PlanningError(
            f"step {j}: body displacement {chord[j - 1]:.4f} m exceeds max_step_length "
            f"{limits.max_step_length} m (reduce the step size Delta)"
        )
    bad_turn = np.flatnonzero(turn > limits.max_turn_per_step + _SLACK)
    if bad_turn.size:
        j = int(bad_turn[0]) + 1
        raise PlanningError(
            f"step {j}: yaw change {turn[j - 1]:.4f} rad exceeds max_turn_per_step "
            f"{limits.max_turn_per_step} rad (reduce k Delta / |v_bar|)"
        )
    bad_side = np.flatnonzero(lateral < limits.min_lateral_separation - _SLACK)
    if bad_side.size:
        j = int(bad_side[0])
        raise PlanningError(
            f"footstep f_{j}: lateral offset {lateral[j]:.4f} m from f_{j - 1} is below "
            f"min_lateral_separation {limits.min_lateral_separation} m (feet would cross)"
        )


def plan_evasion_footsteps(
    unicycle: EvasionUnicycle,
    *,
    origin: ArrayLike,
    step_size: float,
    path_length: float,
    step_width: float,
    timing: GaitTiming,
    limits: KinematicLimits,
    start_time: float = 0.0,
    initial_double_support: float | None = None,
) -> tuple[FloatArray, FootstepPlan]:
    """Footsteps along the unicycle path (module docstring).

    Args:
        unicycle: the evasion unicycle (robot frame at ``origin``).
        origin: robot pose (x, y, theta) at detection (m, rad, world), shape (3,).
        step_size: Delta (m), path length between consecutive footsteps.
        path_length: path length to cover (m); the plan has ceil(path_length / Delta) + 1 steps.
        step_width: lateral distance between the feet (m).
        timing: single/double support durations.
        limits: stepping limits, checked on every step.
        start_time: plan start (s).
        initial_double_support: opening double support (s); defaults to the timing's.

    Returns:
        (body poses (K + 1, 3) in the world, the footstep plan f_-1 ... f_K).
    """
    poses = evasion_poses(unicycle, step_size, path_length, origin)
    plan = plan_along_poses(
        poses,
        first_support=first_support_side(unicycle),
        step_width=step_width,
        timing=timing,
        start_time=start_time,
        initial_double_support=initial_double_support,
    )
    check_kinematics(poses, plan, limits)
    return poses, plan
