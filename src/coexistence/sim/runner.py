"""Run a scenario on the reduced model and collect its recording and metrics.

The runner turns the typed :class:`~coexistence.sim.scenario.Scenario` into a locomotion task
generator and runs it at the scenario's control period:

- ``generator = "zmp_plan"``: the footstep plan is built once, its ZMP interpolated and the CoM
  computed in closed form (eq. 3.9); the reduced model follows the planned LIP motion exactly
  (the closed form *is* the LIP solution for that ZMP: see ``tests/gait/test_closed_form.py``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from coexistence.behaviors.evasion import EvasionManeuver
from coexistence.errors import ScenarioError
from coexistence.gait.footsteps import Side, plan_along_poses, straight_walk_poses
from coexistence.gait.planned_gait import PlannedGait
from coexistence.gait.timing import GaitTiming
from coexistence.robots import RobotConstants
from coexistence.safety import Timeline
from coexistence.sim.metrics import GaitMetrics, gait_metrics
from coexistence.sim.recording import Recording
from coexistence.sim.scenario import Scenario, ZmpPlanSection, robot_of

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

    def metrics_json(self) -> dict[str, object]:
        """The content of ``metrics.json``."""
        section = self.scenario.scenario
        return {
            "scenario": section.name,
            "robot": section.robot,
            "model": section.model,
            "generator": "framework"
            if self.scenario.is_framework
            else self.scenario.gait.generator,
            "duration_s": section.duration,
            "control_period_s": section.control_period,
            **self.gait.to_json(),
            **{k: v for section in self.sections for k, v in section.to_json().items()},
            "wall_time_s": self.wall_time,
        }


def build_planned_gait(section: ZmpPlanSection, robot: RobotConstants) -> PlannedGait:
    """The planned walk of a ``[zmp_plan]`` section on ``robot``."""
    timing = GaitTiming(
        single_support=section.single_support or robot.evasion_timing.single_support,
        double_support=section.double_support or robot.evasion_timing.double_support,
    )
    poses = straight_walk_poses(
        section.steps,
        section.step_length,
        turn_per_step=section.turn_per_step,
        lateral_step=section.lateral_step,
    )
    plan = plan_along_poses(
        poses,
        first_support=Side.RIGHT if section.first_support == "right" else Side.LEFT,
        step_width=robot.step.step_width,
        timing=timing,
        start_time=section.start_time,
    )
    return PlannedGait.from_plan(
        plan,
        eta=robot.lip.eta,
        foot=robot.foot,
        swing_height=section.swing_height or robot.step.swing_height,
        settle_time=section.start_time,
    )


def run_scenario(
    scenario: Scenario,
    *,
    progress: ProgressCallback | None = None,
    video_dir: Path | None = None,
) -> RunResult:
    """Run ``scenario`` on its model; ``progress`` is told how far it is. ``video_dir``
    (full-body scenarios only) receives the rendered MP4 and snapshot strip."""
    robot = robot_of(scenario)
    started = time.perf_counter()
    if video_dir is not None and scenario.scenario.model != "fullbody":
        raise ScenarioError(
            scenario.source,
            "scenario.model",
            '--video renders the MuJoCo full body: set model = "fullbody"',
        )
    if scenario.is_framework:
        from coexistence.sim.framework_run import run_framework

        run = run_framework(scenario, robot, progress, video_dir)
        metrics = gait_metrics(run.recording, com_zmp_bound=robot.step.step_width)
        return RunResult(
            scenario,
            robot,
            run.recording,
            metrics,
            time.perf_counter() - started,
            (run.metrics,),
            run.timeline,
            videos=run.videos,
            maneuvers=run.maneuvers,
        )
    if scenario.scenario.model == "fullbody":
        from coexistence.sim.fullbody_run import run_fullbody

        recording, body_metrics, videos = run_fullbody(scenario, robot, progress, video_dir)
        metrics = gait_metrics(recording, com_zmp_bound=robot.step.step_width)
        return RunResult(
            scenario,
            robot,
            recording,
            metrics,
            time.perf_counter() - started,
            (body_metrics,),
            videos=tuple(videos),
        )
    if scenario.gait.generator == "ismpc":
        from coexistence.sim.mpc_run import run_ismpc

        recording, mpc_metrics, bound = run_ismpc(scenario, robot, progress)
        metrics = gait_metrics(recording, com_zmp_bound=bound, diverged=mpc_metrics.diverged)
        return RunResult(
            scenario, robot, recording, metrics, time.perf_counter() - started, (mpc_metrics,)
        )
    recording, bound = _run_planned(scenario, robot, progress)
    metrics = gait_metrics(recording, com_zmp_bound=bound)
    return RunResult(scenario, robot, recording, metrics, time.perf_counter() - started)


def _run_planned(
    scenario: Scenario, robot: RobotConstants, progress: ProgressCallback | None
) -> tuple[Recording, float]:
    section = scenario.scenario
    assert scenario.zmp_plan is not None  # checked by Scenario.__post_init__
    gait = build_planned_gait(scenario.zmp_plan, robot)
    n = round(section.duration / section.control_period) + 1
    t = gait.start_time + section.control_period * np.arange(n, dtype=float)
    chunks = np.array_split(np.arange(n), max(1, n // 200))
    com, vel, zmp, margin = (np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2)), np.empty(n))
    for done, idx in enumerate(chunks, start=1):
        s = gait.sample(t[idx])
        com[idx], vel[idx], zmp[idx] = s.com, s.com_velocity, s.zmp
        margin[idx] = gait.zmp_margin(t[idx], s.zmp)
        if progress is not None:
            progress(done / len(chunks))
    height = np.full((n, 1), robot.lip.com_height)
    recording = Recording(
        t=t,
        com=np.hstack([com, height]),
        com_vel=np.hstack([vel, np.zeros((n, 1))]),
        zmp=zmp,
        zmp_margin=margin,
        footsteps=gait.plan.as_array(),
    )
    return recording, gait.com.abs_deviation_bound()
