"""Social-navigation metrics of one run, computed from its arrays.

The metric set of HuNavSim's evaluator (Pérez-Higueras et al. 2023) and of Francis et al.
2023, "Principles and guidelines for evaluating social robot navigation algorithms":
success, collision, timeout, time to goal, path length, cumulative heading change, minimum
and mean distance to people, time in each person's intimate / personal / social zone
(Hall's proxemics, 0.45 / 1.2 / 3.6 m), minimum time to collision, time the ISO/TS 15066
protective separation was respected, time not moving.

Inputs (world frame, SI units), sampled at the times ``t`` (s, shape (n,), increasing):

- ``robot_xy`` (n, 2) m: the robot's ground position (the CoM projection on the reduced
  model); ``robot_velocity`` (n, 2) m/s, by finite differences of ``robot_xy`` if absent;
  ``robot_heading`` (n,) rad, optional (heading change is then None); ``path_xy`` (n, 2) m,
  optional, the position whose length is the path (default ``robot_xy``; a walking robot's
  CoM sways sideways at every step, so :func:`run_navigation` gives the stance centre, the
  midpoint of the two latest touched-down footsteps);
- ``humans_xy`` (n, h, 2) m, NaN rows while a person is absent; ``human_radii`` (h,) m;
- ``robot_radius`` m (the disc perception uses), ``goal`` (2,) m or None, commanded at
  ``goal_since`` (s, on the clock of ``t``): the goal is reached at the first sample at or after
  that time within ``goal_tolerance``, and the time to goal counts from ``t[0]``.

Distances to people are between centres (the proxemic zones are measured so); a collision is
a centre distance at most ``radius + robot_radius``. Times are sums of the sample intervals
``dt_k = t_{k+1} - t_k`` over the samples where a condition holds; zone times are summed over
people (person-seconds). The time to collision at a sample is the smallest tau >= 0 with
|p + v_rel tau| = r_h + r_r for the relative position p and velocity v_rel (constant-velocity
prediction), infinite when they do not meet. The protective separation at a sample is
S_p of :mod:`coexistence.safety.separation` with the person's speed toward the robot and the
robot's speed toward the person; it is respected when the clearance (centre distance minus
both radii) is at least S_p.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError
from coexistence.framework.recording import Recording
from coexistence.safety.separation import SeparationParameters, separation_terms
from coexistence.sim.scenario import EventSpec, GoalSection, Scenario

FloatArray = NDArray[np.float64]

#: Hall's proxemic zone limits (m): intimate, personal, social.
INTIMATE_M = 0.45
PERSONAL_M = 1.2
SOCIAL_M = 3.6


@dataclass(frozen=True)
class NavigationMetrics:
    """The social-navigation metrics of one run (see the module docstring).

    ``success``/``timeout``/``time_to_goal_s`` are None without a goal; distances and zone
    times None/0 without people; ``min_time_to_collision_s`` None if never on a collision
    course.
    """

    success: bool | None
    collision: bool
    timeout: bool | None
    time_to_goal_s: float | None
    path_length_m: float
    cumulative_heading_change_rad: float | None
    min_distance_to_people_m: float | None
    mean_distance_to_people_m: float | None
    time_in_intimate_zone_s: float
    time_in_personal_zone_s: float
    time_in_social_zone_s: float
    min_time_to_collision_s: float | None
    time_with_people_s: float
    time_protective_separation_respected_s: float
    protective_separation_respected_fraction: float | None
    time_not_moving_s: float
    duration_s: float

    def to_json(self) -> dict[str, object]:
        return asdict(self)


def _time_to_collision(p: FloatArray, v: FloatArray, radius: FloatArray) -> FloatArray:
    """Smallest tau >= 0 with |p + v tau| = radius, elementwise over (..., 2); inf if none,
    0 if already within radius."""
    a = np.einsum("...i,...i->...", v, v)
    b = 2.0 * np.einsum("...i,...i->...", p, v)
    c = np.einsum("...i,...i->...", p, p) - radius**2
    disc = b * b - 4.0 * a * c
    with np.errstate(invalid="ignore", divide="ignore"):
        root = (-b - np.sqrt(np.maximum(disc, 0.0))) / (2.0 * a)
    tau = np.where((a > 0.0) & (disc >= 0.0) & (root >= 0.0), root, np.inf)
    return np.where(c <= 0.0, 0.0, tau)


def navigation_metrics(
    t: ArrayLike,
    robot_xy: ArrayLike,
    humans_xy: ArrayLike,
    human_radii: ArrayLike,
    *,
    robot_radius: float,
    goal: ArrayLike | None = None,
    goal_tolerance: float = 0.1,
    goal_since: float | None = None,
    robot_velocity: ArrayLike | None = None,
    robot_heading: ArrayLike | None = None,
    path_xy: ArrayLike | None = None,
    moving_speed: float = 0.01,
    separation: SeparationParameters | None = None,
) -> NavigationMetrics:
    """The metrics of one run from its arrays (shapes and units in the module docstring).

    ``goal_tolerance`` (m): the goal counts as reached within it, from ``goal_since`` (s; None:
    from ``t[0]``) on, so a goal commanded where the robot already was, after it had walked
    away, is reached when it comes back, not at the start; ``moving_speed`` (m/s): the
    robot is not moving below it; ``separation``: the constant terms of S_p (defaults of
    :class:`~coexistence.safety.separation.SeparationParameters`).
    """
    tt = np.asarray(t, dtype=float)
    n = tt.size
    if tt.ndim != 1 or n < 2 or np.any(np.diff(tt) <= 0.0) or not np.isfinite(tt).all():
        raise ParameterError(f"t must be finite and increasing with shape (n,), n >= 2: {tt.shape}")
    r = np.asarray(robot_xy, dtype=float)
    if r.shape != (n, 2) or not np.isfinite(r).all():
        raise ParameterError(f"robot_xy must be finite with shape ({n}, 2), got {r.shape}")
    hx = np.asarray(humans_xy, dtype=float)
    if hx.size == 0:
        hx = np.zeros((n, 0, 2))
    radii = np.asarray(human_radii, dtype=float).reshape(-1)
    if hx.ndim != 3 or hx.shape[0] != n or hx.shape[2] != 2 or hx.shape[1] != radii.size:
        raise ParameterError(
            f"humans_xy must have shape ({n}, h, 2) with h = {radii.size} radii, got {hx.shape}"
        )
    if not (robot_radius > 0.0 and np.all(radii > 0.0)):
        raise ParameterError("robot_radius and human_radii must be > 0 m")
    if robot_velocity is None:
        v = np.gradient(r, tt, axis=0)
    else:
        v = np.asarray(robot_velocity, dtype=float)
        if v.shape != (n, 2) or not np.isfinite(v).all():
            raise ParameterError(f"robot_velocity must be finite with shape ({n}, 2)")
    dt = np.append(np.diff(tt), 0.0)  # the last sample closes the run
    duration = float(tt[-1] - tt[0])
    params = separation if separation is not None else SeparationParameters()

    present = np.all(np.isfinite(hx), axis=2)  # (n, h)
    rel = hx - r[:, None, :]  # person minus robot
    dist = np.where(present, np.linalg.norm(np.nan_to_num(rel), axis=2), np.inf)
    contact = radii[None, :] + robot_radius
    collision = bool(np.any(dist <= contact))
    any_present = present.any(axis=1)
    closest = dist.min(axis=1) if dist.shape[1] else np.full(n, np.inf)

    # goal
    reached_at: float | None = None
    end = n
    if goal is not None:
        g = np.asarray(goal, dtype=float)
        if g.shape != (2,) or not np.isfinite(g).all():
            raise ParameterError(f"goal must be a finite (2,) position, got {goal!r}")
        within = np.linalg.norm(r - g, axis=1) <= goal_tolerance
        if goal_since is not None:
            if not np.isfinite(goal_since):
                raise ParameterError(f"goal_since must be a finite time (s), got {goal_since}")
            within &= tt >= goal_since - 1e-9
        if within.any():
            k = int(np.argmax(within))
            reached_at, end = float(tt[k] - tt[0]), k + 1
    path = r
    if path_xy is not None:
        path = np.asarray(path_xy, dtype=float)
        if path.shape != (n, 2) or not np.isfinite(path).all():
            raise ParameterError(f"path_xy must be finite with shape ({n}, 2), got {path.shape}")
    steps = np.linalg.norm(np.diff(path[:end], axis=0), axis=1)
    heading_change = None
    if robot_heading is not None:
        h = np.asarray(robot_heading, dtype=float)
        if h.shape != (n,) or not np.isfinite(h).all():
            raise ParameterError(f"robot_heading must be finite with shape ({n},)")
        dh = np.angle(np.exp(1j * np.diff(h[:end])))
        heading_change = float(np.sum(np.abs(dh)))

    # proxemics (person-seconds)
    w = dt[:, None] * present
    intimate = float(np.sum(w * (dist < INTIMATE_M)))
    personal = float(np.sum(w * ((dist >= INTIMATE_M) & (dist < PERSONAL_M))))
    social = float(np.sum(w * ((dist >= PERSONAL_M) & (dist < SOCIAL_M))))

    # time to collision (constant relative velocity)
    hv = np.gradient(np.nan_to_num(hx), tt, axis=0) if hx.shape[1] else np.zeros_like(hx)
    # a person appearing or leaving has no velocity at that sample
    valid = present & np.roll(present, 1, axis=0) & np.roll(present, -1, axis=0)
    valid[0] |= present[0] & (present[1] if n > 1 else False)
    valid[-1] |= present[-1] & present[-2]
    v_rel = hv - v[:, None, :]
    ttc = np.where(valid, _time_to_collision(np.nan_to_num(rel), v_rel, contact[None, :]), np.inf)
    min_ttc = float(ttc.min()) if ttc.size and np.isfinite(ttc.min()) else None

    # protective separation, for every present person
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(dist[..., None] > 0.0, np.nan_to_num(rel) / dist[..., None], 0.0)
    toward_robot = np.maximum(0.0, -np.einsum("nhi,nhi->nh", hv, unit))
    robot_toward = np.maximum(0.0, np.einsum("ni,nhi->nh", v, unit))
    t_r, t_s = params.reaction_time, params.default_stopping_time
    const = separation_terms(params, human_speed=0.0, robot_speed=0.0)
    s_p = toward_robot * (t_r + t_s) + robot_toward * t_r + const.total
    clearance = dist - contact[None, :]
    respected_each = ~present | (clearance >= s_p)
    respected = any_present & np.all(respected_each.reshape(n, -1), axis=1)
    time_with_people = float(np.sum(dt * any_present))
    time_respected = float(np.sum(dt * respected))

    speed = np.linalg.norm(v, axis=1)
    return NavigationMetrics(
        success=None if goal is None else (reached_at is not None and not collision),
        collision=collision,
        timeout=None if goal is None else reached_at is None,
        time_to_goal_s=reached_at,
        path_length_m=float(np.sum(steps)),
        cumulative_heading_change_rad=heading_change,
        min_distance_to_people_m=float(closest.min()) if any_present.any() else None,
        mean_distance_to_people_m=(
            float(np.sum(closest[any_present] * dt[any_present]) / time_with_people)
            if time_with_people > 0.0
            else None
        ),
        time_in_intimate_zone_s=intimate,
        time_in_personal_zone_s=personal,
        time_in_social_zone_s=social,
        min_time_to_collision_s=min_ttc,
        time_with_people_s=time_with_people,
        time_protective_separation_respected_s=time_respected,
        protective_separation_respected_fraction=(
            time_respected / time_with_people if time_with_people > 0.0 else None
        ),
        time_not_moving_s=float(np.sum(dt * (speed < moving_speed))),
        duration_s=duration,
    )


def scenario_goal(scenario: Scenario) -> tuple[float, float] | None:
    """The last walking goal of the scenario's events (m, world), None without one."""
    event = _last_goal_event(scenario)
    return (
        None
        if event is None or event.goal is None
        else (float(event.goal[0]), float(event.goal[1]))
    )


def scenario_goal_time(scenario: Scenario) -> float | None:
    """When the last walking goal of the scenario's events is commanded (s), None without one."""
    event = _last_goal_event(scenario)
    return None if event is None else event.time


def _last_goal_event(scenario: Scenario) -> EventSpec | None:
    goals = [e for e in scenario.events if e.task == "walking_goal" and e.goal is not None]
    return goals[-1] if goals else None


def has_navigation(scenario: Scenario) -> bool:
    """Whether a run of ``scenario`` gets navigation metrics: it has people or a goal."""
    return bool(scenario.humans) or scenario_goal(scenario) is not None


def footstep_heading(t: FloatArray, footsteps: FloatArray) -> FloatArray | None:
    """Heading (rad) at each time ``t`` (n,): the yaw of the latest footstep touched down
    (``footsteps`` (k, 5): touch-down time, x, y, yaw, side); None without footsteps."""
    if footsteps.ndim != 2 or footsteps.shape[0] == 0:
        return None
    k = np.searchsorted(footsteps[:, 0], t, side="right") - 1
    return np.where(k >= 0, footsteps[np.maximum(k, 0), 3], footsteps[0, 3])


def stance_centre(t: FloatArray, footsteps: FloatArray) -> FloatArray | None:
    """(n, 2) m: at each time ``t`` (n,) the midpoint of the two latest touched-down footsteps
    (``footsteps`` (k, 5): touch-down time, x, y, yaw, side; before the second touch-down the
    first two); None with fewer than two footsteps."""
    if footsteps.ndim != 2 or footsteps.shape[0] < 2:
        return None
    k = np.searchsorted(footsteps[:, 0], t, side="right") - 1
    k = np.clip(k, 1, footsteps.shape[0] - 1)
    return 0.5 * (footsteps[k, 1:3] + footsteps[k - 1, 1:3])


def run_navigation(scenario: Scenario, recording: Recording) -> NavigationMetrics | None:
    """The metrics of a finished robot run (None without people and goal, or with fewer than
    two samples): the robot is the CoM projection with the CoM velocity, its path the stance
    centre (:func:`stance_centre`), its heading the latest footstep's yaw, its disc the
    ``[perception] robot_radius``, the goal the last ``walking_goal`` event within
    ``[goal_reaching] tolerance`` from its event's time on; people from the recording's
    ``humans`` (n, h, 2) with their ``radius``."""
    if not has_navigation(scenario):
        return None
    return recording_navigation(scenario, recording)


def recording_navigation(scenario: Scenario, recording: Recording) -> NavigationMetrics | None:
    """:func:`run_navigation` for any robot run, with or without people and goal (a campaign
    records a walk's path length too); None with fewer than two samples."""
    if recording.t.size < 2:
        return None
    t = recording.t
    humans = recording.extra.get("humans")
    radii = [h.radius for h in scenario.humans]
    if humans is None or humans.ndim != 3 or humans.shape[1] != len(radii):
        humans, radii = np.zeros((t.size, 0, 2)), []
    perception = scenario.perception_section()
    goal_reaching = scenario.goal_reaching or GoalSection()
    return navigation_metrics(
        t,
        recording.com[:, :2],
        humans,
        radii,
        robot_radius=perception.radius,
        goal=scenario_goal(scenario),
        goal_tolerance=goal_reaching.tolerance,
        goal_since=scenario_goal_time(scenario),
        robot_velocity=recording.com_vel[:, :2],
        robot_heading=footstep_heading(t, recording.footsteps),
        path_xy=stance_centre(t, recording.footsteps),
    )


__all__ = [
    "INTIMATE_M",
    "PERSONAL_M",
    "SOCIAL_M",
    "NavigationMetrics",
    "footstep_heading",
    "has_navigation",
    "navigation_metrics",
    "recording_navigation",
    "run_navigation",
    "scenario_goal",
    "scenario_goal_time",
    "stance_centre",
]
