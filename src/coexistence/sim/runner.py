"""The one runner of every robot scenario: the loop of Fig. 4.5, tick by tick, then its metrics.

:func:`run_scenario` builds the run (:func:`~coexistence.sim.build.build_run`: the loop, its
robot, the people) and ticks it at the control period for the scenario's duration. Each tick
the loop reads perception, ticks the supervisor (or the fixed task when it is switched off),
runs the behaviors and the locomotion generator and applies the output to the robot; then the
people move (:meth:`~coexistence.sim.world_spec.Crowd.step`, pursuers steer at the robot). The
run ends early when

- a walk diverges: the CoM farther than ``[ismpc] divergence_distance`` from the support feet
  (the standard MPC at a short horizon, Fig. 3.5; in a framework run of the reduced model this
  is its fall: ``fell`` and ``fall_time_s``), or
- the full body has lain on the floor for ``[safe_fall] after_fall`` after a fall.

The :class:`RunResult` carries the recording (:mod:`coexistence.sim.collect`) and the metrics
sections of the run's kind; :meth:`RunResult.metrics_json` is the one content of
``metrics.json``.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from coexistence.behaviors.emergency_stop import EmergencyStop, StopReport
from coexistence.behaviors.evasion import EvasionManeuver
from coexistence.behaviors.push_recovery import RecoveryCriteria, assess_recovery
from coexistence.errors import ScenarioError
from coexistence.framework.loop import LoopTick
from coexistence.framework.recording import Recording
from coexistence.plants.mujoco.threads import single_threaded_blas
from coexistence.robots import RobotConstants
from coexistence.safety import Timeline
from coexistence.sim.body_recorder import BODY_METRIC_NAMES
from coexistence.sim.build import RunSetup, build_run
from coexistence.sim.collect import (
    SeparationMetrics,
    SupervisionMetrics,
    WorldMetrics,
    fall_risk_arrays,
    record,
    separation_metrics,
    separation_per_tick,
    stop_json,
    supervision_metrics,
    timeline,
    world_metrics,
)
from coexistence.sim.collector import collection_between_ticks
from coexistence.sim.estimation_metrics import EstimationMetrics
from coexistence.sim.foot_balance import BalanceFigures
from coexistence.sim.metrics import GaitMetrics, gait_metrics
from coexistence.sim.mpc_metrics import MpcMetrics, mpc_metrics, recovery_json
from coexistence.sim.navigation_metrics import has_navigation, run_navigation
from coexistence.sim.pursuit_agents import HumanoidPursuer
from coexistence.sim.run_kind import RunKind
from coexistence.sim.scenario import IsMpcSection, SafeFallSection, Scenario, robot_of
from coexistence.sim.sensor_faults import FAULT_METRICS, fault_reactions
from coexistence.sim.walk_recorder import FullBodyMetrics

#: Called with the fraction of the run done (0..1).
ProgressCallback = Callable[[float], None]


class MetricsSection(Protocol):
    """Generator- or behavior-specific metrics merged into ``metrics.json``."""

    def to_json(self) -> dict[str, object]: ...


@dataclass(frozen=True)
class RunResult:
    """Outcome of a run: the recording, its metrics and the wall time (s)."""

    scenario: Scenario
    robot: RobotConstants
    recording: Recording
    gait: GaitMetrics
    wall_time: float
    sections: tuple[MetricsSection, ...] = ()
    timeline: Timeline | None = None
    videos: tuple[Path, ...] = ()
    maneuvers: tuple[EvasionManeuver, ...] = ()
    ticks: tuple[LoopTick, ...] = ()
    """Every period of the loop: measured state, supervisor output, generator output."""
    agents: tuple[HumanoidPursuer, ...] = ()
    """The other humanoids of the world, with their histories (pursuit-evasion)."""
    stops: tuple[StopReport, ...] = ()
    """The emergency stops that reached static balance, in order (sec. 5.3)."""

    def metrics_json(self) -> dict[str, object]:
        """The content of ``metrics.json``."""
        section = self.scenario.scenario
        kind = self.scenario.kind
        return {
            "scenario": section.name,
            "robot": section.robot,
            "model": section.model,
            "kind": kind.value,
            "generator": "framework" if kind is RunKind.FRAMEWORK else self.scenario.gait.generator,
            "duration_s": section.duration,
            "simulated_s": float(self.recording.t[-1] - self.recording.t[0]),
            "control_period_s": section.control_period,
            **self.gait.to_json(),
            **{k: v for section in self.sections for k, v in section.to_json().items()},
            "world": world_json(self.scenario),
            "wall_time_s": self.wall_time,
        }


@dataclass(frozen=True)
class _Extra:
    """A metrics section given as a plain mapping (a generator's own summary)."""

    values: dict[str, object]

    def to_json(self) -> dict[str, object]:
        return dict(self.values)


def world_json(scenario: Scenario) -> dict[str, object]:
    """The scene of the run for tools that draw it (``metrics.json`` key ``world``): the
    people (name, radius, height; m), the obstacles (their ``[[obstacles]]`` fields) and, for a
    framework run, the safety-area thresholds (m)."""
    out: dict[str, object] = {
        "humans": [
            {"name": h.name, "radius": h.radius, "height": h.height} for h in scenario.humans
        ],
        "obstacles": [dataclasses.asdict(o) for o in scenario.obstacles],
    }
    if scenario.kind is RunKind.FRAMEWORK:
        out["thresholds"] = dataclasses.asdict(scenario.supervisor_config().thresholds)
    return out


def _diverged(tick: LoopTick, distance: float) -> bool:
    """The CoM farther than ``distance`` (m) from the centre of the support feet."""
    support = tick.support
    cx = sum(f.x for f in support) / len(support)
    cy = sum(f.y for f in support) / len(support)
    com = tick.state.com
    return math.hypot(float(com[0]) - cx, float(com[1]) - cy) > distance


def run_scenario(
    scenario: Scenario,
    *,
    progress: ProgressCallback | None = None,
    video_dir: Path | None = None,
) -> RunResult:
    """Run ``scenario`` (module docstring); ``progress`` is told how far it is. ``video_dir``
    (full-body scenarios only) receives the rendered MP4 and snapshot strip."""
    robot = robot_of(scenario)
    started = time.perf_counter()
    kind = scenario.kind
    if video_dir is not None and scenario.scenario.model != "fullbody":
        raise ScenarioError(
            scenario.source,
            "scenario.model",
            '--video renders the MuJoCo full body: set model = "fullbody"',
        )
    setup = build_run(scenario, robot, video=video_dir is not None)
    wall, cpu = time.perf_counter(), time.process_time()
    ticks, humans, fall_time, diverged_at = _tick(setup, scenario, progress)
    loop_time = (time.perf_counter() - wall - setup.render_time, time.process_time() - cpu)
    walks = setup.loop.stats.walk_generators
    sections: list[MetricsSection] = []
    if setup.walk_recorder is not None:
        recording = setup.walk_recorder.recording(ticks, humans)
        stop: tuple[float | None, str | None, float | None] = (None, None, None)
        if walks and walks[0].requested_time is not None:
            report = walks[0].report
            stop = (
                walks[0].requested_time,
                walks[0].mode.value,
                report.time_to_stop if report is not None else None,
            )
        unexpected = bool(scenario.humans) or any(not o.mapped for o in scenario.obstacles)
        sections.append(
            setup.walk_recorder.metrics(
                ticks, recording, loop_time=loop_time, stop=stop, has_unexpected=unexpected
            )
        )
        sections.append(setup.walk_recorder.estimation.metrics())
        if walks and walks[0].requested_time is not None:  # steps to stop etc. (sec. 5.3)
            sections.append(_Extra({"stop": _stop_summary(walks[0])}))
    else:
        recording = record(ticks, humans, robot)
    recording.extra.update(fall_risk_arrays(ticks))
    if scenario.humans or scenario.obstacles or setup.supervised:
        sections.append(world_metrics(recording, scenario, robot))
    navigation = run_navigation(scenario, recording)  # HuNavSim / Francis et al. 2023
    if navigation is not None:
        sections.append(_Extra({"navigation": navigation.to_json()}))
    stats = setup.loop.stats
    ismpc = scenario.ismpc or IsMpcSection()
    if walks and kind is RunKind.WALK and setup.walk_recorder is None:
        mpc = mpc_metrics(ticks, walks, setup.loop.walking.mpc, ismpc, diverged_at)  # type: ignore[union-attr]
        extra: dict[str, object] = {}
        if scenario.pushes:
            extra["push_recovered"] = _push_recovered(scenario, ticks, setup, diverged_at)
        if scenario.emergency_stop is not None:
            extra["stop"] = _stop_summary(walks[0])
        sections.append(dataclasses.replace(mpc, **extra))  # type: ignore[arg-type]
    if kind is RunKind.PURSUIT_EVASION:
        margin = stats.min_half_plane_margin
        finite = margin if math.isfinite(margin) else None  # None: never constrained
        sections.append(_Extra({"min_half_plane_margin_m": finite}))
    if walks or setup.agents:
        # per walk, then per other humanoid of the world (a pursuer): median, p99, max and
        # first IS-MPC cycle, build time, solve-path shares
        timing = [w.mpc.cycle_stats.to_json() for w in walks]
        timing += [agent.mpc.cycle_stats.to_json() for agent in setup.agents]
        sections.append(_Extra({"mpc_cycle_timing": timing}))
        recovery = recovery_json(walks)  # the IS-MPC recovery ladder (a reduced walk has it)
        if recovery is not None and not (kind is RunKind.WALK and setup.walk_recorder is None):
            sections.append(_Extra({"mpc_recovery": recovery}))
    if setup.supervised:
        events = setup.loop.supervisor.event_log
        fallen = fall_time if fall_time is not None else diverged_at  # reduced model: diverged
        supervision = supervision_metrics(ticks, stats, events, fallen)
        if setup.recorder is not None:
            supervision = dataclasses.replace(supervision, body=setup.recorder.metrics(stats))
            recording.extra.update(setup.recorder.arrays())
        sections.append(supervision)
        separation = separation_per_tick(recording, scenario)
        if separation.shape[1]:
            recording.extra["separation"] = separation  # (n, h) m, every tick
        sections.append(separation_metrics(ticks, recording, scenario, stats, separation))
        if scenario.sensor_faults:
            sections.append(_Extra(fault_reactions(ticks, scenario.sensor_faults)))
    bound = _com_bound(scenario, robot, setup, ismpc)
    # full body: the CoM against the planned ZMP (world), as on the reduced model, whose ZMP is
    # the plan; the measured CoP jumps to the sole edges (FullBodyMetrics.max_com_cop_distance_m)
    judged = (
        dataclasses.replace(recording, zmp=recording.extra["zmp_planned_world"])
        if setup.walk_recorder is not None
        else recording
    )
    gait = gait_metrics(judged, com_zmp_bound=bound, diverged=diverged_at is not None)
    videos: tuple[Path, ...] = ()
    if setup.video is not None and video_dir is not None:
        videos = tuple(setup.video.save(Path(video_dir)))
    return RunResult(
        scenario,
        robot,
        recording,
        gait,
        time.perf_counter() - started,
        tuple(sections),
        timeline(scenario.scenario.name, ticks, scenario.supervisor_config().thresholds,
                 setup.loop.supervisor.event_log)
        if setup.supervised
        else None,
        videos=videos,
        maneuvers=tuple(stats.executed),
        ticks=tuple(ticks),
        stops=tuple(stats.stops),
        agents=setup.agents,
    )  # fmt: skip


def _tick(
    setup: RunSetup, scenario: Scenario, progress: ProgressCallback | None
) -> tuple[list[LoopTick], np.ndarray, float | None, float | None]:
    """Tick the loop (module docstring); returns the ticks, the people's positions (n, h, 2)
    m, the fall time and the divergence time (s, None if none)."""
    loop, crowd, full = setup.loop, setup.crowd, setup.full
    dt = scenario.scenario.control_period
    n = setup.ticks
    ticks: list[LoopTick] = []
    humans = np.full((n, len(scenario.humans), 2), np.nan)
    after_fall = (scenario.safe_fall or SafeFallSection()).after_fall
    fall_time: float | None = None
    diverged_at: float | None = None
    # the garbage collector runs between ticks, never inside one (sim/collector.py), and never
    # scans what was built before the loop (a full collection that scanned the models and
    # solvers took up to 60 ms of a control cycle)
    with single_threaded_blas(), collection_between_ticks() as between_ticks:
        for k in range(n):
            t = setup.start_time + k * dt
            robot_xy = setup.plant.world_com[:2].copy()
            tick = loop.tick(t)
            for agent in setup.agents:  # the other humanoids see the robot where it was at t
                agent.step(t, robot_xy)
            ticks.append(tick)
            humans[k] = crowd.positions(t)
            crowd.step(t, dt, setup.plant.world_com[:2])
            if setup.recorder is not None:
                setup.recorder.record(tick)
            if setup.walk_recorder is not None:
                setup.walk_recorder.record(tick)
            if setup.video is not None and full is not None:
                started = time.perf_counter()
                behaviors = ", ".join(sorted(b.value for b in tick.supervisor.behaviors))
                setup.video.capture(
                    full, t, f"{tick.supervisor.state.value}: {behaviors or '-'}", setup.areas
                )
                setup.render_time += time.perf_counter() - started
            if progress is not None and k % 100 == 0:
                progress(k / n)
            if setup.divergence_distance is not None and _diverged(tick, setup.divergence_distance):
                diverged_at = t
                break
            if full is not None and full.fell and fall_time is None:
                fall_time = t
            if fall_time is not None and t >= fall_time + after_fall:
                break  # the body lies on the floor: the impact has been recorded
            between_ticks()
    if full is not None:
        full.close()
    if progress is not None:
        progress(1.0)
    return ticks, humans[: len(ticks)], fall_time, diverged_at


def _stop_summary(walk: EmergencyStop) -> dict[str, object]:
    """The ``stop`` section of metrics.json: the stop's report, or that it did not reach static
    balance and its final mode."""
    if walk.report is not None:
        return stop_json(walk.report)
    return {"reached_static_balance": False, "mode": walk.mode.value}


def _push_recovered(
    scenario: Scenario, ticks: list[LoopTick], setup: RunSetup, diverged_at: float | None
) -> bool | None:
    """Whether the last push was recovered (None: the run ended too soon to judge)."""
    if diverged_at is not None:
        return False
    push_time = max(p.time for p in scenario.pushes)
    criteria = RecoveryCriteria()
    if ticks[-1].t < push_time + criteria.settle_time:
        return None
    params = setup.loop.walking.mpc  # type: ignore[union-attr]
    verdict = assess_recovery(ticks, push_time=push_time, parameters=params, criteria=criteria)
    return verdict.recovered


def _com_bound(
    scenario: Scenario, robot: RobotConstants, setup: RunSetup, ismpc: IsMpcSection
) -> float:
    """The CoM-ZMP bound (m) the run's CoM must stay within: the closed form's for a planned
    walk (eq. 3.9), the divergence distance for a walk, the step width otherwise."""
    kind = scenario.kind
    if kind is RunKind.PLANNED_WALK:
        gait = setup.loop.planned_gait
        assert gait is not None
        return gait.com.abs_deviation_bound()
    if kind is RunKind.WALK:
        return ismpc.divergence_distance
    return robot.step.step_width


HEADER_METRICS = frozenset(
    {"scenario", "robot", "model", "kind", "generator", "duration_s", "simulated_s",
     "control_period_s", "wall_time_s"}
)  # fmt: skip
"""The keys every robot run's ``metrics.json`` starts with."""


PURSUIT_METRICS = frozenset(
    {"scenario", "kind", "duration_s", "final_relative_orientation_rad",
     "relative_orientation_error_rad", "final_radius_m", "pursuer_radius_m", "evader_radius_m",
     "turning_radius_m", "tail_s", "revolution_s", "final_separation_m", "min_separation_m",
     "min_footstep_clearance_m", "min_half_plane_margin_m", "mpc_cycle_timing", "wall_time_s"}
)  # fmt: skip
"""The keys of a pursuit-evasion's ``metrics.json`` (:mod:`coexistence.sim.pursuit_run`; the
clearance and margin with humanoids among obstacles, the cycle timing with humanoids)."""


def metric_names(scenario: Scenario) -> frozenset[str]:
    """The top-level ``metrics.json`` keys a run of ``scenario`` may write (a key that some
    runs leave out, such as the hand figures without a manipulation task, is included)."""
    kind = scenario.kind
    if kind is RunKind.PURSUIT_EVASION:
        return PURSUIT_METRICS
    names = set(HEADER_METRICS) | {"world", "mpc_cycle_timing", "mpc_recovery"}
    names |= _fields(GaitMetrics)
    full_body = scenario.scenario.model == "fullbody"
    if scenario.humans or scenario.obstacles or kind is RunKind.FRAMEWORK:
        names |= _fields(WorldMetrics)
    if full_body:
        names |= _fields(FullBodyMetrics) - {"balance"} | _fields(BalanceFigures)
        names |= _fields(EstimationMetrics) | {"stop"}
    elif kind is RunKind.WALK:
        names |= _fields(MpcMetrics)
    if kind is RunKind.FRAMEWORK:
        names |= _fields(SupervisionMetrics) - {"body"}
        names |= _fields(SeparationMetrics)
        if full_body:
            names |= BODY_METRIC_NAMES
    if has_navigation(scenario):
        names.add("navigation")
    if scenario.sensor_faults:
        names |= FAULT_METRICS
    return frozenset(names)


def _fields(cls: type) -> set[str]:
    return {f.name for f in dataclasses.fields(cls)}


def check_metric_keys(scenario: Scenario) -> None:
    """Refuse, before the run, a ``kind = "metric"`` expectation on a key the run does not
    write (its first dotted part; per-person keys must name a person)."""
    names = metric_names(scenario)
    people = {h.name for h in scenario.humans}
    for i, e in enumerate(scenario.expect):
        if e.kind != "metric" or e.key is None:
            continue
        head, _, rest = e.key.partition(".")
        if head not in names:
            raise ScenarioError(
                scenario.source,
                f"expect.{i}.key",
                f"a {scenario.kind.value} run writes no metric {head!r}; valid: "
                f"{', '.join(sorted(names))}",
            )
        if head == "min_separation_m" and rest and rest not in people:
            raise ScenarioError(
                scenario.source,
                f"expect.{i}.key",
                f"min_separation_m is per person: one of {sorted(people)}, got {rest!r}",
            )
