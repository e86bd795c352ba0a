"""The evasion maneuver chosen from the predicted closest approach, and its feasibility against
the protective separation distance of ISO/TS 15066 (issue #15; docs/evasion.md).

Inputs: every tracked person within d_track (:class:`~coexistence.perception.person_velocity.
PersonEstimate`: position, velocity, contact radius), the robot's pose and velocity. Each person
is predicted at constant velocity; a maneuver's robot path is its planned CoM (planning-based
path) or its unicycle (MPC path), standing at the end. On samples every ``sample_period`` over
``horizon`` (:func:`forecast`):

    c_i(t) = |p_i(t) - r(t)| - R_i                      clearance to person i (m)
    S_p,i(t) = v_h (T_r + T_s) + v_r T_r + S_s + C + Z_d + Z_r     (ISO/TS 15066, 5.5.4)

with v_h = max(0, v_i . u_i) + ``speed_sigmas`` sigma_v the person's speed toward the robot
(u_i the unit vector from the person to the robot; 1.6 m/s while the track has fewer than
``min_observations`` samples), v_r = max(0, -v_robot . u_i) the robot's speed toward the person,
S_s = v_r T_s its stopping distance toward the person, T_s the gait's stopping time, T_r the
perception latency plus the perception and control periods. A maneuver *keeps the protective
separation* when c_i(t) >= max(S_p,i(t), d_stop) at every sample at which the robot still moves:
if the robot must stop at any of them it is at standstill before person i, at its current speed,
reaches it, and no E1 interrupts the maneuver. After the robot stands, contact is allowed (it
happens at standstill). The choice requires it over the whole maneuver, the recheck during the
maneuver over the next ``check_window`` s.

Choice (:func:`choose_maneuver`):

1. the *standing* forecast (no maneuver) gives the separation the evasion is meant to increase;
2. the candidates: ``headings`` retreat directions evenly spread in the robot frame, each
   walked backwards (final heading opposite to the retreat, the thesis' way) when the retreat
   lies in the back half-plane and forwards when it lies in front (a person from behind is not
   approached by stepping back towards it), each with every ``straight_distances``; the best is
   the one with the largest minimum clearance that keeps the protective separation and
   increases the standing clearance (ties: the smaller turn);
3. the thesis maneuver (n_obs rule of the configured strategy, :func:`.strategy.choose_evasion`,
   against the most threatening person: the smallest standing clearance) is kept, as the
   default, when it keeps the protective separation, its minimum clearance is no lower than
   standing still's and it never steps towards anybody: the robot's distance to every person's
   current position never shrinks by more than ``approach_tolerance`` while it moves (the
   thesis' backward start towards a person behind, or a move back towards a second person, is
   not safe);
4. otherwise the best candidate; none: the evasion is infeasible (f_evasion = FALSE at once,
   the robot stops where it stands).

During the maneuver :func:`recheck` forecasts its remainder with the new estimates; a remainder
that no longer keeps the protective separation makes f_evasion FALSE (an early stop).

The candidates depend only on the stance, not on the people: :class:`CandidatePlans` keeps
them per stance for later choices, and :func:`prepare_candidates` plans them a few at a time
ahead of a choice (the control loop does it while the robot stands with a person tracked).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from coexistence.behaviors.evasion.direction import ApproachEstimate, approach_from_motion
from coexistence.behaviors.evasion.maneuver import EvasionManeuver, plan_maneuver
from coexistence.behaviors.evasion.parameters import EvasionParameters
from coexistence.behaviors.evasion.strategy import EvasionDirection, EvasionStrategy
from coexistence.errors import (
    CoexistenceError,
    ParameterError,
    require_non_negative,
    require_positive,
)
from coexistence.perception.person_velocity import PersonEstimate
from coexistence.safety.separation import SeparationParameters, protective_separation_distances
from coexistence.world.frames import wrap_angle

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

Path = Literal["planning", "mpc"]


@dataclass(frozen=True)
class EvasionSafety:
    """Settings of the predicted choice and of the feasibility test (module docstring).

    Attributes:
        separation: T_r (``reaction_time``), C, Z_d, Z_r and the default human speed of S_p.
        stopping_time: T_s, the gait's time from a stop request to standstill (s), >= 0.
        d_stop: the supervisor's stop distance (m): a floor of the clearance while moving.
        horizon: prediction horizon (s), > 0.
        sample_period: prediction sample period (s), > 0.
        headings: retreat directions of the candidates, >= 4.
        straight_distances: straight path lengths of the candidates (m), each >= 0.
        min_observations: below this many samples a track's speed is unknown (ISO default).
        speed_sigmas: standard deviations of the velocity estimate added to v_h, >= 0.
        check_window: during the maneuver (:func:`recheck`) the protective separation is
            required over this much of the forecast (s), > 0: a constant-velocity prediction
            is not credible for long (a walker who turns or stops is not predicted through the
            robot seconds ahead), and a violation is caught at least ``check_window`` before
            it (keep it above T_r + T_s). The choice requires it over the whole maneuver, so a
            maneuver is not started only to be stopped when a violation comes in sight.
        approach_tolerance: how much the thesis maneuver may shrink the distance to a
            person's current position (m, the CoM's sway) and still count as not stepping
            towards it, >= 0.
        trigger_clearance: the early trigger (:func:`predicts_approach`): a person whose
            velocity is known and whose predicted clearance to the robot standing where it
            is falls below this (m) within the horizon is a predicted approach, which starts
            the evasion inside d_track when a maneuver is feasible (``SafetyInputs.
            approach_predicted``); None: off, the evasion starts at d_evasion (the thesis).
        trigger_hysteresis: while the evasion is active a predicted approach lasts until the
            predicted clearance reaches ``trigger_clearance`` plus this (m), >= 0.
        trigger_retry: after the early trigger found no feasible maneuver, the time (s)
            before it chooses again (a choice costs tens of milliseconds), >= 0.
    """

    separation: SeparationParameters
    stopping_time: float
    d_stop: float = 0.0
    horizon: float = 12.0
    sample_period: float = 0.1
    headings: int = 16
    straight_distances: tuple[float, ...] = (0.4, 1.0)
    min_observations: int = 5
    speed_sigmas: float = 1.0
    check_window: float = 3.0
    approach_tolerance: float = 0.03
    trigger_clearance: float | None = None
    trigger_hysteresis: float = 0.1
    trigger_retry: float = 0.2

    def __post_init__(self) -> None:
        require_non_negative("stopping_time (s)", self.stopping_time)
        require_non_negative("d_stop (m)", self.d_stop)
        require_positive("horizon (s)", self.horizon)
        require_positive("sample_period (s)", self.sample_period)
        require_non_negative("speed_sigmas", self.speed_sigmas)
        require_positive("check_window (s)", self.check_window)
        require_non_negative("approach_tolerance (m)", self.approach_tolerance)
        require_non_negative("trigger_retry (s)", self.trigger_retry)
        require_non_negative("trigger_hysteresis (m)", self.trigger_hysteresis)
        if self.trigger_clearance is not None and not self.trigger_clearance > self.d_stop:
            raise ParameterError(
                f"trigger_clearance must exceed d_stop = {self.d_stop} m (a predicted approach "
                f"that stops short of the stop area is none), got {self.trigger_clearance}"
            )
        if self.headings < 4:
            raise ParameterError(f"headings must be >= 4, got {self.headings}")
        if not self.straight_distances or min(self.straight_distances) < 0.0:
            raise ParameterError(
                f"straight_distances must be non-empty and >= 0 m, got {self.straight_distances}"
            )


@dataclass(frozen=True)
class ClearanceForecast:
    """Predicted clearances of a robot path against the people (module docstring).

    Attributes:
        times: sample times (s), shape (n,).
        clearance: c_i(t) (m), shape (n, m) for m people.
        protective: max(S_p,i(t), d_stop) (m), shape (n, m).
        moving: whether the robot still moves at each sample and the sample is within the
            check window, shape (n,) (the samples the protective separation is required on).
    """

    times: FloatArray
    clearance: FloatArray
    protective: FloatArray
    moving: BoolArray

    @property
    def min_clearance(self) -> float:
        """Smallest clearance over the horizon (m; inf without people)."""
        return float(self.clearance.min()) if self.clearance.size else math.inf

    @property
    def protective_margin(self) -> float:
        """Smallest c_i - max(S_p,i, d_stop) over the samples where the robot moves (m; inf
        when it never moves or there is nobody)."""
        moving = self.clearance[self.moving]
        if not moving.size:
            return math.inf
        return float((moving - self.protective[self.moving]).min())

    @property
    def keeps_protective_separation(self) -> bool:
        """Whether the clearance stays above the protective separation while moving."""
        return self.protective_margin >= 0.0


class ChoiceOutcome(Enum):
    """How the maneuver was chosen."""

    THESIS = "thesis"  # the n_obs rule, safe and no worse than standing
    PREDICTED = "predicted"  # the best candidate of the predicted closest approach
    INFEASIBLE = "infeasible"  # nothing keeps S_p and improves on standing still
    NOBODY = "nobody"  # no tracked person


@dataclass(frozen=True)
class EvasionChoice:
    """The outcome of :func:`choose_maneuver`.

    Attributes:
        outcome: how it was chosen.
        maneuver: the maneuver to execute (None when infeasible).
        forecast: the chosen maneuver's forecast (None when infeasible).
        standing: the forecast of standing still.
        threat: the person the maneuver's n_obs refers to (None: nobody).
        candidates: (direction, min clearance m, protective margin m) of every maneuver tried.
    """

    outcome: ChoiceOutcome
    maneuver: EvasionManeuver | None
    forecast: ClearanceForecast | None
    standing: ClearanceForecast
    threat: PersonEstimate | None
    candidates: tuple[tuple[EvasionDirection, float, float], ...] = ()

    @property
    def f_evasion(self) -> bool:
        """Whether an evasion is executed."""
        return self.maneuver is not None


def separations(
    times: FloatArray,
    robot_xy: FloatArray,
    robot_velocity: FloatArray,
    people: Sequence[PersonEstimate],
    safety: EvasionSafety,
) -> tuple[FloatArray, FloatArray]:
    """(c_i, max(S_p,i, d_stop)) (m) of robot paths, positions and velocities (..., n, 2) (m,
    m/s, world) at ``times`` (n,) (s): each of shape (..., n, m) for m people (module
    docstring; leading dimensions are paths forecast together)."""
    shape = (*robot_xy.shape[:-1], len(people))
    clearance = np.empty(shape)
    protective = np.empty(shape)
    sep = safety.separation
    for i, person in enumerate(people):
        d = robot_xy - person.predict(times)  # person -> robot
        dist = np.hypot(d[..., 0], d[..., 1])
        u = d / np.maximum(dist, 1e-9)[..., None]
        clearance[..., i] = dist - person.contact_radius
        if person.observations < safety.min_observations:
            v_h = np.full(dist.shape, sep.human_speed)
        else:
            v_h = np.maximum(0.0, u @ person.velocity) + safety.speed_sigmas * person.velocity_std
        v_r = np.maximum(0.0, -np.einsum("...j,...j->...", robot_velocity, u))
        s_p = protective_separation_distances(
            sep,
            human_speed=v_h,
            robot_speed=v_r,
            stopping_time=safety.stopping_time,
            stopping_distance=v_r * safety.stopping_time,
        )
        protective[..., i] = np.maximum(s_p, safety.d_stop)
    return clearance, protective


def forecast(
    times: FloatArray,
    robot_xy: FloatArray,
    robot_velocity: FloatArray,
    moving: BoolArray,
    people: Sequence[PersonEstimate],
    safety: EvasionSafety,
    *,
    window: float | None = None,
) -> ClearanceForecast:
    """:class:`ClearanceForecast` of a robot path: positions and velocities (n, 2) (m, m/s,
    world) at ``times`` (n,) (s), ``moving`` (n,); the protective separation is required on
    the moving samples within ``window`` (s) of the first (None: on all of them)."""
    n = times.size
    if robot_xy.shape != (n, 2) or robot_velocity.shape != (n, 2) or moving.shape != (n,):
        raise ParameterError(
            f"robot path must be (n, 2), (n, 2), (n,) for n = {n} times, got "
            f"{robot_xy.shape}, {robot_velocity.shape}, {moving.shape}"
        )
    clearance, protective = separations(times, robot_xy, robot_velocity, people, safety)
    checked = moving & (times <= times[0] + window) if n and window is not None else moving
    return ClearanceForecast(times, clearance, protective, checked)


def horizon_times(t: float, safety: EvasionSafety) -> FloatArray:
    """Sample times from ``t`` over the horizon (s), shape (n,)."""
    n = math.ceil(safety.horizon / safety.sample_period) + 1
    return t + safety.sample_period * np.arange(n, dtype=np.float64)


def maneuver_path(
    maneuver: EvasionManeuver, times: FloatArray, path: Path
) -> tuple[FloatArray, FloatArray, BoolArray]:
    """The robot's positions, velocities (n, 2) (m, m/s, world) and moving flags (n,) along
    ``maneuver`` at ``times``: the bounded CoM of the footstep plan, or the unicycle (MPC)."""
    if path == "planning":
        samples = maneuver.com_samples(times)
        return samples.com, samples.com_velocity, times < maneuver.end_time
    end = maneuver.start_time + maneuver.unicycle_duration
    poses = maneuver.unicycle_poses(times)[:, :2]
    v, _ = maneuver.unicycle_velocities(times)
    heading = maneuver.unicycle_poses(times)[:, 2]
    velocity = np.column_stack([v * np.cos(heading), v * np.sin(heading)])
    return poses, velocity, times < end


def standing_forecast(
    t: float, robot_xy: FloatArray, people: Sequence[PersonEstimate], safety: EvasionSafety
) -> ClearanceForecast:
    """The forecast of the robot standing at ``robot_xy`` (m, world) from ``t`` (s)."""
    times = horizon_times(t, safety)
    xy = np.tile(np.asarray(robot_xy, dtype=float)[:2], (times.size, 1))
    return forecast(times, xy, np.zeros_like(xy), np.zeros(times.size, dtype=bool), people, safety)


def predicts_approach(
    standing: ClearanceForecast,
    people: Sequence[PersonEstimate],
    safety: EvasionSafety,
    *,
    active: bool = False,
) -> bool:
    """The early trigger (``trigger_clearance``): whether ``standing`` (the robot standing
    where it is, :func:`standing_forecast`) brings a person whose velocity is known (at
    least ``min_observations`` samples) within ``trigger_clearance`` (m) over the horizon;
    within ``trigger_clearance + trigger_hysteresis`` while the evasion is ``active``."""
    if safety.trigger_clearance is None:
        return False
    limit = safety.trigger_clearance + (safety.trigger_hysteresis if active else 0.0)
    for i, person in enumerate(people):
        known = person.observations >= safety.min_observations
        if known and standing.clearance[:, i].min() < limit:
            return True
    return False


def maneuver_forecast(
    maneuver: EvasionManeuver,
    t: float,
    people: Sequence[PersonEstimate],
    safety: EvasionSafety,
    path: Path = "planning",
) -> ClearanceForecast:
    """The forecast of ``maneuver`` from ``t`` (s) on: what remains of it, then standing."""
    times = horizon_times(t, safety)
    xy, v, moving = maneuver_path(maneuver, times, path)
    return forecast(times, xy, v, moving, people, safety)


#: A candidate's plan key: (theta_eva (rad), straight distance (m; None: the parameters'),
#: walked forwards).
CandidateKey = tuple[float, float | None, bool]


def _candidate_key(direction: EvasionDirection) -> CandidateKey:
    return (direction.theta_eva, direction.straight_distance, direction.forward)


@dataclass
class CandidatePlans:
    """The candidate maneuvers of :func:`choose_maneuver` planned from one stance, reused by
    later choices while the robot stands on it (the early trigger chooses again every
    ``trigger_retry`` s while nothing is feasible).

    A candidate's plan depends only on the stance (the maneuver's origin), the strategy, the
    parameters, the path and its direction (theta_eva, straight distance, forwards); started
    later it is the same plan later in time. A later choice therefore forecasts the cached
    plan's robot path, sampled once, against the people from its own time on
    (:meth:`scores`) instead of planning it again; the candidate it picks is planned afresh
    at its start. Mutable state of one control loop: :meth:`use` with another stance,
    strategy, parameters, horizon or path empties it.

    Attributes:
        key: (origin (x, y, theta) as bytes, strategy, id of the parameters, path, horizon
            (s), sample period (s)) of the cached plans and paths.
        estimate: the estimate the plans are made from (its robot pose is the stance).
        strategy, params, safety, path: the settings they are planned and sampled with.
        start_time: the start time the cached plans were planned with (s).
        maneuvers: per candidate key, its plan (None: the stepping limits refused it).
        paths: per candidate key, its robot path (:func:`maneuver_path`) on the horizon
            samples from ``start_time``, sampled when it is planned: a later choice's
            samples, shifted back by the delay, are these same times.
        stacked: (keys, positions (k, n, 2), velocities (k, n, 2), moving (k, n)): the
            paths of the last :meth:`scores`, stacked.
    """

    key: tuple[object, ...] = ()
    estimate: ApproachEstimate | None = None
    strategy: EvasionStrategy | None = None
    params: EvasionParameters | None = None
    safety: EvasionSafety | None = None
    path: Path = "planning"
    start_time: float = 0.0
    maneuvers: dict[CandidateKey, EvasionManeuver | None] = field(default_factory=dict)
    paths: dict[CandidateKey, tuple[FloatArray, FloatArray, BoolArray]] = field(
        default_factory=dict
    )
    stacked: tuple[tuple[CandidateKey, ...], FloatArray, FloatArray, BoolArray] | None = None

    def use(
        self,
        estimate: ApproachEstimate,
        *,
        strategy: EvasionStrategy,
        params: EvasionParameters,
        safety: EvasionSafety,
        path: Path,
        start_time: float,
    ) -> None:
        """Plan from the stance ``estimate.robot_pose`` with these settings: the plans held
        are kept when they were made for the same ones, else dropped and the next planned
        at ``start_time`` (s)."""
        origin = np.asarray(estimate.robot_pose, dtype=float).tobytes()
        key = (origin, strategy, id(params), path, safety.horizon, safety.sample_period)
        if key == self.key:
            return
        self.key, self.estimate, self.start_time = key, estimate, start_time
        self.strategy, self.params, self.safety, self.path = strategy, params, safety, path
        self.maneuvers, self.paths, self.stacked = {}, {}, None

    def holds(self, direction: EvasionDirection) -> bool:
        """Whether the plan of ``direction`` is held."""
        return _candidate_key(direction) in self.maneuvers

    def candidate(self, direction: EvasionDirection) -> EvasionManeuver | None:
        """The plan of ``direction`` (None: refused by the stepping limits), planned at
        :attr:`start_time` unless held (after :meth:`use`)."""
        candidate = _candidate_key(direction)
        if candidate in self.maneuvers:
            return self.maneuvers[candidate]
        assert self.estimate is not None and self.strategy is not None  # use() came first
        assert self.params is not None and self.safety is not None
        try:
            maneuver: EvasionManeuver | None = plan_maneuver(
                self.estimate,
                strategy=self.strategy,
                params=self.params,
                start_time=self.start_time,
                direction=direction,
            )
        except CoexistenceError:
            maneuver = None  # a path the stepping limits refuse is no candidate
        self.maneuvers[candidate] = maneuver
        if maneuver is not None:
            times = horizon_times(self.start_time, self.safety)
            self.paths[candidate] = maneuver_path(maneuver, times, self.path)
        return maneuver

    def scores(
        self, directions: Sequence[EvasionDirection], t: float, people: Sequence[PersonEstimate]
    ) -> tuple[FloatArray, FloatArray]:
        """(min clearance (m), protective margin (m)) of each held plan of ``directions``
        (none refused) started at ``t`` (s) instead of :attr:`start_time`: the
        :class:`ClearanceForecast` figures of :func:`maneuver_forecast`, every path sampled
        once and all forecast together, the people at ``t`` on; each of shape (k,) for k
        directions."""
        keys = tuple(_candidate_key(d) for d in directions)
        if not keys:
            return np.empty(0), np.empty(0)
        assert self.safety is not None  # use() came first
        if self.stacked is None or self.stacked[0] != keys:
            samples = [self.paths[key] for key in keys]
            xy, v, moving = (np.stack(a) for a in zip(*samples, strict=True))
            self.stacked = (keys, xy, v, moving)
        _, xy, v, moving = self.stacked
        times = horizon_times(t, self.safety)
        clearance, protective = separations(times, xy, v, people, self.safety)
        margin = np.where(moving, np.min(clearance - protective, axis=2), np.inf)
        return np.min(clearance, axis=(1, 2)), np.min(margin, axis=1)


def recheck(
    maneuver: EvasionManeuver,
    t: float,
    people: Sequence[PersonEstimate],
    safety: EvasionSafety,
    path: Path = "planning",
) -> ClearanceForecast:
    """The remainder of a maneuver in progress against the new estimates (module docstring),
    over the check window only; its ``keeps_protective_separation`` is f_evasion."""
    n = math.ceil(safety.check_window / safety.sample_period) + 1
    times = t + safety.sample_period * np.arange(n, dtype=np.float64)
    xy, v, moving = maneuver_path(maneuver, times, path)
    return forecast(times, xy, v, moving, people, safety, window=safety.check_window)


def steps_towards(
    maneuver: EvasionManeuver,
    t: float,
    people: Sequence[PersonEstimate],
    safety: EvasionSafety,
    path: Path = "planning",
) -> bool:
    """Whether ``maneuver``, from ``t`` (s) until it stands, brings the robot closer than
    ``approach_tolerance`` to any person's position at ``t``."""
    times = horizon_times(t, safety)
    xy, _, moving = maneuver_path(maneuver, times, path)
    xy = xy[moving | (times == times[0])]
    for person in people:
        d = np.hypot(*(xy - person.position).T)
        if float(d.min()) < float(d[0]) - safety.approach_tolerance:
            return True
    return False


def candidate_directions(
    estimate: ApproachEstimate, safety: EvasionSafety, strategy: EvasionStrategy
) -> list[EvasionDirection]:
    """The candidate maneuvers of step 3 (module docstring), robot frame at detection."""
    out = []
    for j in range(safety.headings):
        psi = wrap_angle(2.0 * math.pi * j / safety.headings)
        forward = abs(psi) < 0.5 * math.pi - 1e-9
        theta = psi if forward else wrap_angle(psi + math.pi)
        n_eva = np.array([math.cos(theta), math.sin(theta)])
        n_eva.setflags(write=False)
        for straight in safety.straight_distances:
            out.append(
                EvasionDirection(
                    strategy,
                    estimate.n_obs,
                    n_eva,
                    theta,
                    math.nan,
                    forward=forward,
                    straight_distance=straight,
                    thesis=False,
                )
            )
    return out


def _estimate(
    person: PersonEstimate,
    t: float,
    robot_pose: FloatArray,
    robot_velocity: FloatArray,
    params: EvasionParameters,
) -> ApproachEstimate:
    """The approach of ``person`` at ``t`` (s) (its n_obs for the thesis rule; its robot pose
    is the maneuvers' origin)."""
    return approach_from_motion(
        person.position,
        person.velocity,
        time=t,
        robot_pose=robot_pose,
        robot_velocity=robot_velocity,
        detection=params.detection,
        observations=person.observations,
    )


def prepare_candidates(
    plans: CandidatePlans,
    person: PersonEstimate,
    *,
    t: float,
    robot_pose: FloatArray,
    strategy: EvasionStrategy,
    params: EvasionParameters,
    safety: EvasionSafety,
    path: Path = "planning",
    budget: int,
) -> bool:
    """Plan at most ``budget`` of the candidates that ``plans`` does not hold yet for the
    stance ``robot_pose`` (x, y, theta) (m, rad, world) at ``t`` (s), ahead of a choice: a
    choice then plans only what is left (the candidates do not depend on the person; ``person``
    only gives the estimate the plans are made from). Returns whether all are held."""
    estimate = _estimate(person, t, robot_pose, np.zeros(2), params)
    plans.use(estimate, strategy=strategy, params=params, safety=safety, path=path, start_time=t)
    planned = 0
    for direction in candidate_directions(estimate, safety, strategy):
        if plans.holds(direction):
            continue
        if planned == budget:
            return False
        plans.candidate(direction)
        planned += 1
    return True


def choose_maneuver(
    people: Sequence[PersonEstimate],
    *,
    t: float,
    robot_pose: FloatArray,
    robot_xy: FloatArray,
    robot_velocity: FloatArray,
    strategy: EvasionStrategy,
    params: EvasionParameters,
    safety: EvasionSafety,
    path: Path = "planning",
    plans: CandidatePlans | None = None,
) -> EvasionChoice:
    """Choose the maneuver at time ``t`` (s) (module docstring). ``robot_pose`` (x, y, theta)
    (m, rad, world) is the maneuver's origin (the stance), ``robot_xy`` (m) and
    ``robot_velocity`` (m/s) the CoM's (world). ``plans``: the candidates' plans kept from
    an earlier choice on the same stance (None: every candidate is planned here)."""
    standing = standing_forecast(t, robot_xy, people, safety)
    if not people:
        return EvasionChoice(ChoiceOutcome.NOBODY, None, None, standing, None)
    worst = np.min(standing.clearance, axis=0)
    threat = people[int(np.argmin(worst))]
    estimate = _estimate(threat, t, robot_pose, robot_velocity, params)
    floor = standing.min_clearance
    tried: list[tuple[EvasionDirection, float, float]] = []
    thesis = plan_maneuver(estimate, strategy=strategy, params=params, start_time=t)
    thesis_forecast = maneuver_forecast(thesis, t, people, safety, path)
    tried.append(
        (thesis.direction, thesis_forecast.min_clearance, thesis_forecast.protective_margin)
    )
    plans = CandidatePlans() if plans is None else plans
    plans.use(estimate, strategy=strategy, params=params, safety=safety, path=path, start_time=t)
    directions = [  # a path the stepping limits refuse is no candidate
        d
        for d in candidate_directions(estimate, safety, strategy)
        if plans.candidate(d) is not None
    ]
    scores, margins = plans.scores(directions, t, people)
    best: tuple[float, float, EvasionDirection] | None = None
    for direction, score, margin in zip(directions, scores.tolist(), margins.tolist(), strict=True):
        tried.append((direction, score, margin))
        if not margin >= 0.0 or score <= floor:
            continue
        turn = abs(direction.theta_eva)
        if best is None or score > best[0] + 1e-3 or (score > best[0] - 1e-3 and turn < best[1]):
            best = (score, turn, direction)
    if (
        thesis_forecast.keeps_protective_separation
        and thesis_forecast.min_clearance >= floor
        and not steps_towards(thesis, t, people, safety, path)
    ):
        return EvasionChoice(
            ChoiceOutcome.THESIS, thesis, thesis_forecast, standing, threat, tuple(tried)
        )
    if best is None:
        return EvasionChoice(ChoiceOutcome.INFEASIBLE, None, None, standing, threat, tuple(tried))
    chosen = plan_maneuver(  # planned afresh at t: the maneuver to execute
        estimate, strategy=strategy, params=params, start_time=t, direction=best[2]
    )
    result = maneuver_forecast(chosen, t, people, safety, path)
    return EvasionChoice(ChoiceOutcome.PREDICTED, chosen, result, standing, threat, tuple(tried))
