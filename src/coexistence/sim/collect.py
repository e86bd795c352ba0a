"""What a run of the loop recorded, and the metrics of every kind of run (``metrics.json``).

From the loop's ticks (:class:`~coexistence.framework.loop.LoopTick`, one per control period):

- the :class:`~coexistence.framework.recording.Recording`: ``t``, ``com``, ``com_vel``, ``zmp``,
  ``zmp_margin`` (the ZMP's signed distance to the support polygon of the period's support
  feet, m, positive inside), ``footsteps`` (in touch-down order) and, for every run,
  ``reference`` (n, 3: vx, vy m/s robot frame, omega rad/s), ``solve_time`` (n,) s and
  ``status`` (n,: 0 ok, 1 fallback, 2 failed) of the locomotion generator, ``state`` (n,: index
  in :class:`~coexistence.safety.RobotState`), ``d_uo`` (n,) m, ``scale_factor`` (n,),
  ``r_fall`` (n,), ``behaviors`` (n, 7: 0/1 per :class:`~coexistence.safety.Behavior`, in its
  order), and ``humans`` (n, h, 2) m (NaN while absent) when there are people;
- :class:`WorldMetrics` for every run with people or obstacles: per person
  ``min_separation_m`` (the smallest clearance between the robot's footprint disc,
  ``perception.radius`` around the CoM, and the person's disc, true positions) and
  ``collision`` (the discs ever overlapped); ``min_footstep_clearance_m`` (sole to obstacle);
- :class:`SupervisionMetrics` for a framework run: evasions planned and infeasible, the
  detection-to-plan ``response_time_ms`` (median, max; the whole maneuver planned: direction,
  unicycle, footsteps, ZMP, bounded CoM), the states visited and their transitions, walks,
  scaling, goals reached, the emergency stops, falls and the largest r_fall; the
  :class:`~coexistence.safety.Timeline` of states and behaviors.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
from numpy.typing import NDArray

from coexistence.behaviors.emergency_stop import StopReport
from coexistence.behaviors.footstep_adaptation import sole_clearance
from coexistence.framework.loop import LoopStats, LoopTick
from coexistence.framework.recording import Recording
from coexistence.gait.footsteps import Footstep
from coexistence.gait.locomotion import SolveStatus
from coexistence.gait.support import signed_distance, support_polygon
from coexistence.robots import RobotConstants
from coexistence.safety import (
    Behavior,
    RobotState,
    StopEvent,
    StopRequest,
    SupervisorEvent,
    TaskKind,
    Thresholds,
    Timeline,
    TimelineSample,
)
from coexistence.sim.scenario import Scenario

FloatArray = NDArray[np.float64]


def touched_down_footsteps(ticks: Sequence[LoopTick]) -> FloatArray:
    """Footsteps in the order they first supported the robot: rows (time (s), x, y, yaw,
    side), shape (k, 5)."""
    seen: dict[Footstep, float] = {}
    for tick in ticks:
        for foot in tick.support:
            seen.setdefault(foot, tick.t)
    return np.array(
        [(t, f.x, f.y, f.yaw, float(f.side)) for f, t in seen.items()], dtype=float
    ).reshape(-1, 5)


def behavior_flags(ticks: Sequence[LoopTick]) -> FloatArray:
    """(n, 7) 0/1: the active behaviors per tick, columns in :class:`~coexistence.safety.
    Behavior` order."""
    order = list(Behavior)
    out = np.zeros((len(ticks), len(order)))
    for i, k in enumerate(ticks):
        for b in k.supervisor.behaviors:
            out[i, order.index(b)] = 1.0
    return out


def _zmp_margins(ticks: Sequence[LoopTick], robot: RobotConstants) -> FloatArray:
    """(n,) m: the ZMP's signed distance to each tick's support polygon; one hull per distinct
    support (a phase lasts many ticks), one distance per distinct (support, ZMP) (standing)."""
    hulls: dict[object, FloatArray] = {}
    seen: dict[tuple[object, float, float], float] = {}
    out = np.empty(len(ticks))
    for i, k in enumerate(ticks):
        support = k.output.phase.support
        key = (support, float(k.state.zmp[0]), float(k.state.zmp[1]))
        margin = seen.get(key)
        if margin is None:
            hull = hulls.get(support)
            if hull is None:
                hull = hulls[support] = support_polygon(k.output.phase, robot.foot)
            margin = seen[key] = signed_distance(k.state.zmp, hull)
        out[i] = margin
    return out


def record(ticks: Sequence[LoopTick], humans: FloatArray, robot: RobotConstants) -> Recording:
    """The recording of a run (module docstring); ``humans`` (n, h, 2) m, h may be 0."""
    n = len(ticks)
    com = np.array([k.state.com for k in ticks]).reshape(n, 2)
    margin = _zmp_margins(ticks, robot)
    extra: dict[str, FloatArray] = {
        "reference": np.array(
            [(k.reference.vx, k.reference.vy, k.reference.omega) for k in ticks]
        ).reshape(n, 3),
        "solve_time": np.array([k.output.solve_time for k in ticks]),
        "status": np.array([list(SolveStatus).index(k.output.status) for k in ticks], float),
        "state": np.array([list(RobotState).index(k.supervisor.state) for k in ticks], float),
        "d_uo": np.array([k.d_uo for k in ticks]),
        "scale_factor": np.array([k.supervisor.scale_factor for k in ticks]),
        "r_fall": np.array([k.r_fall for k in ticks]),
        "behaviors": behavior_flags(ticks),
    }
    if humans.shape[1]:
        extra["humans"] = humans
    return Recording(
        t=np.array([k.t for k in ticks]),
        com=np.hstack([com, np.full((n, 1), robot.lip.com_height)]),
        com_vel=np.hstack([np.array([k.state.com_velocity for k in ticks]), np.zeros((n, 1))]),
        zmp=np.array([k.state.zmp for k in ticks]).reshape(n, 2),
        zmp_margin=margin,
        footsteps=touched_down_footsteps(ticks),
        extra=extra,
    )


def fall_risk_arrays(ticks: Sequence[LoopTick]) -> dict[str, FloatArray]:
    """The raw r_fall and its terms per tick (NaN without an estimate), sec. 6.1:
    ``r_fall_raw``, ``capture_risk``, ``zmp_risk``, ``tilt_risk`` (n,) dimensionless and
    ``capture_margin`` (n,) m; empty when no tick has an estimate."""
    if all(k.fall_risk is None for k in ticks):
        return {}
    nan = math.nan
    rows = [
        (r.value, r.capture_risk, r.zmp_risk, r.tilt_risk, r.capture_margin)
        if (r := k.fall_risk) is not None
        else (nan, nan, nan, nan, nan)
        for k in ticks
    ]
    a = np.array(rows, dtype=float).reshape(-1, 5)
    names = ("r_fall_raw", "capture_risk", "zmp_risk", "tilt_risk", "capture_margin")
    return {name: a[:, i].copy() for i, name in enumerate(names)}


@dataclass(frozen=True)
class WorldMetrics:
    """Separation from people and clearance from obstacles (module docstring)."""

    min_separation_m: dict[str, float]
    collision: bool
    min_footstep_clearance_m: float | None

    def to_json(self) -> dict[str, object]:
        return asdict(self)


def world_metrics(recording: Recording, scenario: Scenario, robot: RobotConstants) -> WorldMetrics:
    """:class:`WorldMetrics` of a recording in the scenario's world."""
    perception = scenario.perception_section()
    com = recording.com[:, :2]
    separations: dict[str, float] = {}
    if scenario.humans:
        humans = recording.extra["humans"]
        for i, human in enumerate(scenario.humans):
            d = np.linalg.norm(humans[:, i] - com, axis=1) - human.radius - perception.radius
            separations[human.name] = float(np.nanmin(d)) if np.isfinite(d).any() else math.inf
    shapes = [o.build_shape() for o in scenario.obstacles]
    steps = recording.footsteps
    return WorldMetrics(
        min_separation_m=separations,
        collision=any(v < 0.0 for v in separations.values()),
        min_footstep_clearance_m=(
            float(sole_clearance(steps[:, 1:4], robot.foot, shapes))
            if shapes and len(steps)
            else None
        ),
    )


def stop_json(report: StopReport) -> dict[str, object]:
    """An emergency stop's outcome (sec. 5.3) as written in ``metrics.json``."""
    return {
        "trigger_time_s": report.trigger_time,
        "trigger_phase": report.trigger_phase.value,
        "capture_point_inside_at_trigger": report.capture_point_inside,
        "steps_to_stop": report.steps_taken,
        "stopped_in_single_support": report.swing_held,
        "time_to_stop_s": report.time_to_stop,
        "static_time_s": report.static_time,
        "end_time_s": report.end_time,
        "capture_point_margin_m": report.capture_point_margin,
        "zmp_margin_m": report.zmp_margin,
        "reached_static_balance": report.reached_static_balance,
    }


@dataclass(frozen=True)
class SupervisionMetrics:
    """Metrics of a framework run (module docstring)."""

    evasions: int
    infeasible_evasions: int
    response_time_median_ms: float | None
    response_time_max_ms: float | None
    final_state: str
    states_visited: list[str]
    transitions: list[dict[str, object]]
    walks: int
    min_scale_factor: float
    goals_reached_s: list[float]
    goals_blocked_s: list[float]
    """When the robot stopped to wait near a goal a standing person blocks (s)."""
    goal_waiting: bool
    """The run ends with the robot waiting at a blocked goal."""
    stops: list[dict[str, object]]
    fell: bool
    fall_time_s: float | None
    max_r_fall: float = 0.0
    body: dict[str, object] = field(default_factory=dict)
    """The full body's chapter 6 metrics (:class:`~coexistence.sim.body_recorder.
    BodyRecorder`), flattened into the JSON."""

    def to_json(self) -> dict[str, object]:
        out = asdict(self)
        out.update(out.pop("body"))
        return out


def supervision_metrics(
    ticks: Sequence[LoopTick],
    stats: LoopStats,
    events: Sequence[SupervisorEvent],
    fall_time: float | None,
) -> SupervisionMetrics:
    """:class:`SupervisionMetrics` of a framework run."""
    states = [k.supervisor.state for k in ticks]
    response = np.array(stats.response_times) * 1e3
    transitions: list[dict[str, object]] = [
        {
            "time": e.time,
            "from": e.from_state.value,
            "to": e.to_state.value,
            "behavior": e.behavior.value if e.behavior else None,
            "cause": str(e.cause.value),
        }
        for e in events
        if e.from_state is not e.to_state
    ]
    return SupervisionMetrics(
        evasions=stats.maneuvers - stats.infeasible,
        infeasible_evasions=stats.infeasible,
        response_time_median_ms=float(np.median(response)) if response.size else None,
        response_time_max_ms=float(np.max(response)) if response.size else None,
        final_state=states[-1].value,
        states_visited=sorted({s.value for s in states}),
        transitions=transitions,
        walks=stats.walks,
        min_scale_factor=float(min(k.supervisor.scale_factor for k in ticks)),
        goals_reached_s=stats.goals_reached,
        goals_blocked_s=stats.goals_blocked,
        goal_waiting=stats.waiting,
        stops=[stop_json(r) for r in stats.stops],
        fell=fall_time is not None,
        fall_time_s=fall_time,
        max_r_fall=max((k.r_fall for k in ticks if math.isfinite(k.r_fall)), default=0.0),
    )


def timeline(
    name: str, ticks: Sequence[LoopTick], thresholds: Thresholds, events: Sequence[SupervisorEvent]
) -> Timeline:
    """The supervisor's timeline of a framework run (states, behaviors, d_uo, d_stop, scale)."""
    return Timeline(
        name=name,
        thresholds=thresholds,
        samples=tuple(
            TimelineSample(
                k.t,
                k.supervisor.state,
                k.supervisor.behaviors,
                k.d_uo,
                k.supervisor.d_stop,
                k.supervisor.scale_factor,
            )
            for k in ticks
        ),
        events=tuple(events),
    )


def commanded_motion(ticks: Sequence[LoopTick]) -> NDArray[np.bool_]:
    """Per tick, whether the robot's locomotion commands motion (a swing foot or footsteps
    still to touch down): what "moving" means in :class:`SeparationMetrics`, on both plants.
    The CoM speed would not do on the full body: a person walking into the standing robot
    moves its CoM."""
    return np.array([k.output.swing is not None or bool(k.output.next_footsteps) for k in ticks])


def separation_per_tick(recording: Recording, scenario: Scenario) -> FloatArray:
    """Clearance (n, h) (m) between the robot's footprint disc and each person's disc at every
    tick (true positions; NaN while a person is absent)."""
    perception = scenario.perception_section()
    com = recording.com[:, :2]
    if not scenario.humans:
        return np.zeros((com.shape[0], 0))
    humans = recording.extra["humans"]
    radii = np.array([h.radius for h in scenario.humans])
    return np.linalg.norm(humans - com[:, None, :], axis=2) - radii - perception.radius


@dataclass(frozen=True)
class SeparationMetrics:
    """Separation from people and the evasion's stop outcome (issue #15), for a framework run.

    Attributes:
        min_separation_overall_m: smallest clearance to any person (m; None: no people).
        closest_approach_time_s: when it happened (s).
        moving_at_closest_approach: the robot's locomotion then commanded motion
            (:func:`commanded_motion`).
        speed_at_closest_approach_mps: that speed (m/s).
        contact_while_moving: a person's disc overlapped the robot's while it moved.
        contact_at_standstill: one overlapped it while it stood.
        trigger_to_standstill_s: from the first entry into stopping to the first tick after it
            without commanded motion (s; 0: it stood already; None: no stop, or never still).
        early_stops: maneuvers stopped because their remainder no longer kept S_p.
        evasion_choices: the predicted choices by outcome (thesis, predicted, infeasible).
        final_stop_events: the latched stop events at the end ([]: not stopping).
        ended_stopped_clear: the run ended stopping on self-releasing events only (E1,
            evasion-infeasible) whose release conditions hold by the true clearance and the
            last d_uo (every person and object farther than d_stop, and than d_evasion for
            evasion-infeasible, plus the release hysteresis): a deadlock.
        goal_missed: the run ends with a goal task neither reached nor waited for (the robot
            still on its way, or stopped short of it) and no self-releasing stop that someone
            or something within its release distance holds (a person standing in the stop
            area): a navigation failure that no person or object explains.
    """

    min_separation_overall_m: float | None
    closest_approach_time_s: float | None
    moving_at_closest_approach: bool | None
    speed_at_closest_approach_mps: float | None
    contact_while_moving: bool
    contact_at_standstill: bool
    trigger_to_standstill_s: float | None
    early_stops: int
    evasion_choices: dict[str, int]
    final_stop_events: list[str]
    ended_stopped_clear: bool
    goal_missed: bool

    def to_json(self) -> dict[str, object]:
        return asdict(self)


def separation_metrics(
    ticks: Sequence[LoopTick],
    recording: Recording,
    scenario: Scenario,
    stats: LoopStats,
    separation: FloatArray,
) -> SeparationMetrics:
    """:class:`SeparationMetrics` of a framework run; ``separation`` from
    :func:`separation_per_tick`."""
    speed = np.hypot(recording.com_vel[:, 0], recording.com_vel[:, 1])
    moving = commanded_motion(ticks)
    present = np.where(np.isnan(separation), np.inf, separation)  # NaN: the person is absent
    worst = present.min(axis=1) if separation.shape[1] else np.full(len(ticks), np.inf)
    have = bool(np.isfinite(worst).any())
    k = int(np.argmin(worst)) if have else None
    contact = worst < 0.0
    states = [tick.supervisor.state for tick in ticks]
    to_still: float | None = None
    first = next((i for i, s in enumerate(states) if s is RobotState.STOPPING), None)
    if first is not None:
        still = np.flatnonzero(~moving[first:])
        if still.size:
            to_still = float(recording.t[first + still[0]] - recording.t[first])
    choices: dict[str, int] = {}
    for _, choice in stats.choices:
        choices[choice.outcome.value] = choices.get(choice.outcome.value, 0) + 1
    last = ticks[-1].supervisor
    stop = last.request(StopRequest) if last.state is RobotState.STOPPING else None
    events = sorted(e.value for e in stop.events) if stop is not None else []
    config = scenario.supervisor_config()
    th = config.thresholds
    protective = StopEvent.PROTECTIVE_SEPARATION.value
    self_released = {StopEvent.E1.value, StopEvent.EVASION_INFEASIBLE.value, protective}
    release = th.d_evasion if StopEvent.EVASION_INFEASIBLE.value in events else th.d_stop
    release += config.release_hysteresis  # the supervisor releases strictly above it
    people_clear = not have or not np.isfinite(worst[-1]) or worst[-1] > release
    clear_at_end = people_clear and ticks[-1].d_uo > release  # nor an unmapped obstacle
    auto_released = stop is not None and set(events) <= self_released
    if protective in events:  # released once the protective separation margin is positive
        margin = ticks[-1].separation_margin
        clear_at_end = clear_at_end and (margin is None or margin > config.release_hysteresis)
    return SeparationMetrics(
        min_separation_overall_m=float(worst[k]) if k is not None else None,
        closest_approach_time_s=float(recording.t[k]) if k is not None else None,
        moving_at_closest_approach=bool(moving[k]) if k is not None else None,
        speed_at_closest_approach_mps=float(speed[k]) if k is not None else None,
        contact_while_moving=bool(np.any(contact & moving)),
        contact_at_standstill=bool(np.any(contact & ~moving)),
        trigger_to_standstill_s=to_still,
        early_stops=len(stats.early_stops),
        evasion_choices=choices,
        final_stop_events=events,
        ended_stopped_clear=bool(auto_released and clear_at_end),
        goal_missed=bool(
            ticks[-1].task is TaskKind.WALKING_GOAL
            and not stats.waiting
            and not (auto_released and not clear_at_end)
        ),
    )
