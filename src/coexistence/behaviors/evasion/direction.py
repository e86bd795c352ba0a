"""Approach direction n_obs of a moving obstacle (thesis sec. 5.1.1, Fig. 5.1).

From a short history of tracked positions (world frame, perception rate) a least-squares fit
p(t) = p_0 + v (t - t_last) gives the obstacle's current position and velocity; relative to the
robot (pose (x, y, theta) in the world, optional velocity) they are expressed in the robot frame.

Convention (docs/evasion.md): n_obs is the unit vector, in the robot frame, pointing from the
robot towards the side the obstacle comes from, n_obs = -v_rel / |v_rel|. Facing n_obs keeps
the obstacle's course in front; receding along -n_obs moves with the obstacle's travel. The
approach angle is theta_obs = atan2(n_obs). The obstacle is *approaching* when its velocity
points at the robot within a cone (angle between v_rel and the line of sight obstacle -> robot
at most ``cone_half_angle``) and its closing speed -d|p_rel|/dt is at least
``min_closing_speed``.

Degenerate inputs have a defined answer (:class:`ApproachStatus`), never NaN:

- one observation: velocity unknown (reported 0), not approaching (INSUFFICIENT_HISTORY);
- zero relative velocity: n_obs is the bearing to the obstacle, not approaching (TOO_SLOW);
- obstacle on the robot (distance <= ``at_robot_distance``): approaching (AT_ROBOT); n_obs from
  the velocity, or the robot's forward axis (1, 0) if the velocity is zero too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError, require_finite, require_positive
from coexistence.world.frames import rotate_to_frame
from coexistence.world.motion import Track

FloatArray = NDArray[np.float64]

#: Relative speeds below this (m/s) count as zero when choosing how to define n_obs.
SPEED_EPSILON = 1e-9


@dataclass(frozen=True)
class ApproachDetection:
    """Parameters of the approach test.

    Attributes:
        cone_half_angle: largest angle between the obstacle's relative velocity and its line of
            sight to the robot for it to count as heading at the robot (rad), in (0, pi].
        min_closing_speed: smallest closing speed for it to count as approaching (m/s), > 0.
        history_window: only observations this recent (s, before the latest) are fitted.
        at_robot_distance: distances at or below this (m) mean the obstacle is on the robot.
    """

    cone_half_angle: float = math.radians(30.0)
    min_closing_speed: float = 0.05
    history_window: float = 0.5
    at_robot_distance: float = 1e-3

    def __post_init__(self) -> None:
        if not 0.0 < self.cone_half_angle <= math.pi:
            raise ParameterError(
                f"cone_half_angle must be in (0, pi] rad, got {self.cone_half_angle}"
            )
        require_positive("min_closing_speed (m/s)", self.min_closing_speed)
        require_positive("history_window (s)", self.history_window)
        require_positive("at_robot_distance (m)", self.at_robot_distance)


class ApproachStatus(Enum):
    """Outcome of the approach test."""

    APPROACHING = "approaching"
    OUTSIDE_CONE = "outside_cone"  # moving, but not heading at the robot
    TOO_SLOW = "too_slow"  # closing speed below the threshold (includes receding, at rest)
    INSUFFICIENT_HISTORY = "insufficient_history"  # one observation: velocity unknown
    AT_ROBOT = "at_robot"  # on the robot: line of sight undefined


@dataclass(frozen=True)
class ApproachEstimate:
    """The estimated motion of an obstacle relative to the robot at ``time``.

    Attributes:
        time: time of the latest observation (s).
        robot_pose: robot pose (x, y, theta) in the world (m, rad), shape (3,).
        position: fitted obstacle position at ``time`` (m, world), shape (2,).
        velocity: fitted obstacle velocity (m/s, world), shape (2,).
        relative_position: obstacle minus robot position (m, robot frame), shape (2,).
        relative_velocity: obstacle minus robot velocity (m/s, robot frame), shape (2,).
        n_obs: approach direction (unit, robot frame), shape (2,) (module docstring).
        distance: |relative_position| (m).
        closing_speed: -d|p_rel|/dt (m/s); positive when closing in, 0 on the robot.
        heading_error: angle between v_rel and the line of sight to the robot (rad, [0, pi]);
            0 when undefined (on the robot or at rest).
        status: why it is (not) approaching.
    """

    time: float
    robot_pose: FloatArray
    position: FloatArray
    velocity: FloatArray
    relative_position: FloatArray
    relative_velocity: FloatArray
    n_obs: FloatArray
    distance: float
    closing_speed: float
    heading_error: float
    status: ApproachStatus

    @property
    def approaching(self) -> bool:
        """Whether the obstacle is a threat to evade (APPROACHING or AT_ROBOT)."""
        return self.status in (ApproachStatus.APPROACHING, ApproachStatus.AT_ROBOT)

    @property
    def theta_obs(self) -> float:
        """Approach angle, the angle of n_obs in the robot frame (rad, (-pi, pi])."""
        return math.atan2(float(self.n_obs[1]), float(self.n_obs[0]))

    @property
    def time_to_contact(self) -> float:
        """distance / closing_speed (s); ``inf`` when not closing in."""
        if self.closing_speed <= 0.0:
            return math.inf if self.distance > 0.0 else 0.0
        return self.distance / self.closing_speed


def fit_velocity(track: Track) -> tuple[FloatArray, FloatArray]:
    """Least-squares line fit of a track: (position at the last timestamp (m), velocity (m/s)),
    each shape (2,); the velocity is zero for a single observation."""
    t, p = track.timestamps, track.positions
    if t.size < 2:
        return p[-1].copy(), np.zeros(2)
    tc = t - t.mean()
    pm = p.mean(axis=0)
    velocity = tc @ (p - pm) / float(tc @ tc)
    return pm + velocity * (t[-1] - t.mean()), velocity


def estimate_approach(
    track: Track,
    robot_pose: ArrayLike,
    *,
    detection: ApproachDetection | None = None,
    robot_velocity: ArrayLike = (0.0, 0.0),
) -> ApproachEstimate:
    """Estimate n_obs and whether the obstacle approaches (module docstring).

    Args:
        track: tracked obstacle positions (world frame); the last ``history_window`` is used.
        robot_pose: robot pose (x, y, theta) at the latest observation (m, rad), shape (3,).
        detection: thresholds; defaults to :class:`ApproachDetection` ().
        robot_velocity: robot velocity (m/s, world), shape (2,); zero when idle.
    """
    params = detection if detection is not None else ApproachDetection()
    pose = np.array(robot_pose, dtype=float)
    robot_v = np.array(robot_velocity, dtype=float)
    if pose.shape != (3,) or robot_v.shape != (2,):
        raise ParameterError(
            f"robot_pose must have shape (3,) and robot_velocity (2,), got {pose.shape}, "
            f"{robot_v.shape}"
        )
    require_finite("robot_pose", pose)
    require_finite("robot_velocity (m/s)", robot_v)
    recent = track.window(params.history_window)
    position, velocity = fit_velocity(recent)
    return approach_from_motion(
        position,
        velocity,
        time=track.last_time,
        robot_pose=pose,
        robot_velocity=robot_v,
        detection=params,
        observations=len(recent),
    )


def approach_from_motion(
    position: ArrayLike,
    velocity: ArrayLike,
    *,
    time: float,
    robot_pose: ArrayLike,
    robot_velocity: ArrayLike = (0.0, 0.0),
    detection: ApproachDetection | None = None,
    observations: int = 2,
) -> ApproachEstimate:
    """The approach estimate of an obstacle whose position (m) and velocity (m/s, world,
    shape (2,)) at ``time`` (s) are already estimated (e.g. by
    :class:`~coexistence.perception.person_velocity.PersonVelocityEstimator`);
    ``observations`` < 2 means the velocity is unknown (INSUFFICIENT_HISTORY)."""
    params = detection if detection is not None else ApproachDetection()
    pose = np.array(robot_pose, dtype=float)
    robot_v = np.array(robot_velocity, dtype=float)
    position = np.array(position, dtype=float)
    velocity = np.array(velocity, dtype=float)
    if pose.shape != (3,) or robot_v.shape != (2,) or position.shape != (2,):
        raise ParameterError(
            f"robot_pose must have shape (3,), robot_velocity and position (2,), got "
            f"{pose.shape}, {robot_v.shape}, {position.shape}"
        )
    if velocity.shape != (2,):
        raise ParameterError(f"velocity must have shape (2,), got {velocity.shape}")
    require_finite("obstacle position (m)", position)
    require_finite("obstacle velocity (m/s)", velocity)
    rel_p = rotate_to_frame(pose, position - pose[:2])
    rel_v = rotate_to_frame(pose, velocity - robot_v)
    distance = float(np.hypot(rel_p[0], rel_p[1]))
    speed = float(np.hypot(rel_v[0], rel_v[1]))
    at_robot = distance <= params.at_robot_distance

    if speed > SPEED_EPSILON:
        n_obs = -rel_v / speed
    elif not at_robot:
        n_obs = rel_p / distance
    else:
        n_obs = np.array([1.0, 0.0])

    if at_robot:
        closing, heading_error = 0.0, 0.0
    else:
        to_robot = -rel_p / distance
        closing = float(rel_v @ to_robot)
        if speed > SPEED_EPSILON:
            cosine = float(np.clip(rel_v @ to_robot / speed, -1.0, 1.0))
            heading_error = math.acos(cosine)
        else:
            heading_error = 0.0

    if observations < 2:
        status = ApproachStatus.INSUFFICIENT_HISTORY
    elif at_robot:
        status = ApproachStatus.AT_ROBOT
    elif closing < params.min_closing_speed:
        status = ApproachStatus.TOO_SLOW
    elif heading_error > params.cone_half_angle:
        status = ApproachStatus.OUTSIDE_CONE
    else:
        status = ApproachStatus.APPROACHING
    for array in (pose, position, velocity, rel_p, rel_v, n_obs):
        array.setflags(write=False)
    return ApproachEstimate(
        time=float(time),
        robot_pose=pose,
        position=position,
        velocity=velocity,
        relative_position=rel_p,
        relative_velocity=rel_v,
        n_obs=n_obs,
        distance=distance,
        closing_speed=closing,
        heading_error=heading_error,
        status=status,
    )
