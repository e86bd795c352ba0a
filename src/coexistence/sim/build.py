"""Framework scenarios on the reduced model: the whole loop of Fig. 4.5 against people.

Builds, from a scenario with a ``[supervisor]`` table, the supervisor, the scene (people moving
by their motion models, obstacles), the perception, the scripted operator events and the
evasion behavior, runs :class:`~coexistence.framework.loop.FrameworkLoop` on the reduced model
and collects the recording and the metrics (:class:`FrameworkMetrics`):

- per person ``min_separation_m``: the smallest clearance between the robot's footprint disc
  (``perception.robot_radius`` around the CoM) and the person's disc, true positions;
  ``collision``: the discs ever overlapped;
- ``response_time_ms`` (median, max): detection (the tick the supervisor requests evasion) to
  the first planned command (the whole maneuver planned: direction, unicycle, footsteps, ZMP,
  bounded CoM), wall time;
- ``evasions``, ``infeasible_evasions``, the timeline of states and behaviors and the event log.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from coexistence.behaviors.evasion import EvasionManeuver, EvasionParameters, EvasionStrategy
from coexistence.behaviors.evasion.feasibility import MapClearance
from coexistence.behaviors.footstep_adaptation import (
    FootstepAdaptationParameters,
    sole_clearance,
)
from coexistence.behaviors.safe_fall import SafeFallParameters
from coexistence.behaviors.visual_tracking import VisualServoParameters
from coexistence.framework.goal import GoalReachingParameters
from coexistence.framework.head import HeadSettings
from coexistence.framework.loop import (
    BodySettings,
    EvasionSettings,
    FrameworkLoop,
    LoopTick,
    OperatorInputs,
    Robot,
    WalkingSettings,
)
from coexistence.gait.footsteps import Footstep, GaitPhase, PhaseKind, Side
from coexistence.gait.ismpc import MpcParameters
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import VelocityReference
from coexistence.gait.support import signed_distance, support_polygon
from coexistence.gait.timing import GaitTiming
from coexistence.perception.fall_risk import FallRiskParameters
from coexistence.robots import RobotConstants
from coexistence.safety import (
    KinematicChain,
    RobotState,
    SafetySupervisor,
    TaskKind,
    Timeline,
    TimelineSample,
)
from coexistence.sim.manipulation_task import manipulation_generator
from coexistence.sim.mpc_run import mpc_parameters
from coexistence.sim.mujoco.threads import single_threaded_blas
from coexistence.sim.perception import PerceptionSection, ScenePerception
from coexistence.sim.recording import Recording
from coexistence.sim.reduced_model import ReducedModelRobot
from coexistence.sim.scenario import (
    EvasionSection,
    EventSpec,
    FootstepAdaptationSection,
    GoalSection,
    IsMpcSection,
    SafeFallSection,
    Scenario,
    VisualTrackingSection,
)
from coexistence.sim.world_spec import Crowd

FloatPair = tuple[float, float]


@dataclass(frozen=True)
class FrameworkMetrics:
    """Framework metrics (see the module docstring)."""

    min_separation_m: dict[str, float]
    collision: bool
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
    stops: list[dict[str, object]]
    min_footstep_clearance_m: float | None
    fell: bool
    fall_time_s: float | None
    max_r_fall: float = 0.0
    body: dict[str, object] = dataclasses.field(default_factory=dict)
    """The full body's chapter 6 metrics (:class:`~coexistence.sim.mujoco.body_recorder.
    BodyRecorder`), flattened into the JSON."""

    def to_json(self) -> dict[str, object]:
        out = asdict(self)
        out.update(out.pop("body"))
        return out


@dataclass(frozen=True)
class FrameworkRun:
    """A framework run: the recording, its metrics and the supervisor timeline."""

    recording: Recording
    metrics: FrameworkMetrics
    timeline: Timeline
    maneuvers: tuple[EvasionManeuver, ...]
    videos: tuple[Path, ...] = ()


def evasion_parameters(section: EvasionSection, robot: RobotConstants) -> EvasionParameters:
    """The evasion parameters of a ``[evasion]`` table on ``robot``."""
    return EvasionParameters(
        speed=section.speed,
        k=section.k,
        step_size=section.step_size,
        timing=GaitTiming(section.single_support, section.double_support),
        step_width=robot.step.step_width,
        foot=robot.foot,
        lip=robot.lip,
        straight_distance=section.straight_distance,
        initial_double_support=section.initial_double_support,
    )


def walking_settings(scenario: Scenario, robot: RobotConstants) -> WalkingSettings:
    """The IS-MPC set (robot's, with the ``[ismpc]`` overrides), the goal-reaching law and the
    footstep adaptation of a framework scenario."""
    params = mpc_parameters(scenario.ismpc or IsMpcSection(), robot)
    adaptation_section = scenario.footstep_adaptation or FootstepAdaptationSection()
    adaptation = None
    if adaptation_section.enabled:
        adaptation = FootstepAdaptationParameters.for_mpc(
            params,
            k_obs=adaptation_section.k_obs,
            safety_distance=adaptation_section.safety_distance,
            activation_distance=adaptation_section.activation_distance,
        )
    g = scenario.goal_reaching or GoalSection()
    goal = GoalReachingParameters(
        v_max=g.v_max,
        k_omega=g.k_omega,
        omega_max=g.omega_max,
        slow_distance=g.slow_distance,
        tolerance=g.tolerance,
    )
    return WalkingSettings(mpc=params, goal=goal, adaptation=adaptation)


class ScriptedOperator:
    """The ``[[events]]`` as a function of time: levels hold from each event on, a release
    lasts one tick (the first tick at or after its time)."""

    def __init__(self, events: tuple[EventSpec, ...], control_period: float) -> None:
        self._events = sorted(events, key=lambda e: e.time)
        self._times = [e.time for e in self._events]
        self._dt = control_period

    def __call__(self, t: float) -> OperatorInputs:
        battery, chain, task = 1.0, None, TaskKind.NONE
        goal: tuple[float, float] | None = None
        velocity: VelocityReference | None = None
        release = None
        for event in self._events[: bisect.bisect_right(self._times, t + 1e-9)]:
            if event.l_battery is not None:
                battery = event.l_battery
            if event.contact is not None:
                chain = None if event.contact == "none" else KinematicChain(event.contact)
            if event.task is not None:
                task = TaskKind(event.task)
                goal = (event.goal[0], event.goal[1]) if event.goal is not None else None
                velocity = VelocityReference(*event.velocity) if event.velocity else None
            if event.release is not None and t - self._dt < event.time <= t + 1e-9:
                release = RobotState(event.release)
        return OperatorInputs(
            l_battery=battery,
            f_uc=chain is not None,
            contact_chain=chain,
            operator_release=release,
            task=task,
            goal=goal,
            velocity=velocity,
        )


class PlanFrameGoals:
    """The operator's goals (m, world) in the full body's frame of the plan (what the loop's
    measured state is in): each goal is mapped by the inverse footstep drift the first time it
    is seen and then held (the loop recognises a reached goal by equality)."""

    def __init__(
        self, operator: Callable[[float], OperatorInputs], to_plan: Callable[[FloatPair], FloatPair]
    ) -> None:
        self._operator = operator
        self._to_plan = to_plan
        self._mapped: dict[FloatPair, FloatPair] = {}

    def __call__(self, t: float) -> OperatorInputs:
        op = self._operator(t)
        if op.goal is None:
            return op
        if op.goal not in self._mapped:
            self._mapped[op.goal] = self._to_plan(op.goal)
        return dataclasses.replace(op, goal=self._mapped[op.goal])


def run_framework(
    scenario: Scenario,
    robot: RobotConstants,
    progress: Callable[[float], None] | None,
    video_dir: Path | None = None,
) -> FrameworkRun:
    """Run a framework scenario on the reduced model or, with ``model = "fullbody"``, on the
    MuJoCo full body (the same loop; ``video_dir`` receives the full body's video)."""
    assert scenario.is_framework
    section = scenario.scenario
    dt = section.control_period
    config = scenario.supervisor_config()
    thresholds = config.thresholds
    supervisor = SafetySupervisor(config)
    crowd = Crowd(scenario.humans)
    perception_section = scenario.perception or PerceptionSection()
    perception = ScenePerception(perception_section, crowd, scenario.obstacles)
    evasion = scenario.evasion or EvasionSection()
    params = evasion_parameters(evasion, robot)
    walking = walking_settings(scenario, robot)
    video = None
    full = None
    recorder = None
    body: Robot
    operator: Callable[[float], OperatorInputs] = ScriptedOperator(scenario.events, dt)
    if section.model == "fullbody":
        from coexistence.sim.fullbody_run import STOP_PARAMETERS
        from coexistence.sim.mujoco.framework_robot import build_framework_robot
        from coexistence.sim.mujoco.gaits import fullbody_mpc_parameters

        full = build_framework_robot(scenario, robot, crowd=crowd)
        body, feet = full, full.standing_feet()
        walking = dataclasses.replace(
            walking,
            mpc=_with_overrides(fullbody_mpc_parameters(robot.name), scenario),
            stop=STOP_PARAMETERS,
        )
        operator = PlanFrameGoals(operator, full.to_plan)
        from coexistence.sim.mujoco.body_recorder import BodyRecorder

        recorder = BodyRecorder(full, scenario)
        if video_dir is not None:
            from coexistence.sim.mujoco.framework_video import FrameworkVideo

            video = FrameworkVideo(full)
    else:
        half = 0.5 * robot.step.step_width
        feet = (Footstep(0.0, half, 0.0, Side.LEFT), Footstep(0.0, -half, 0.0, Side.RIGHT))
        body = ReducedModelRobot(
            robot.lip, robot.mass, LipState.at_rest([0.0, 0.0]), scenario.pushes
        )
    mapped = tuple(o.build_shape() for o in scenario.obstacles if o.mapped)
    loop = FrameworkLoop(
        supervisor=supervisor,
        robot=body,
        perception=perception,
        operator=operator,
        evasion=EvasionSettings(
            EvasionStrategy.parse(evasion.strategy),
            params,
            mapped,
            MapClearance(sole=evasion.map_clearance),
            evasion.path,
        ),
        feet=feet,
        step_width=robot.step.step_width,
        control_period=dt,
        walking=walking,
        body=body_settings(scenario, robot, full is not None),
    )
    areas = (thresholds.d_stop, thresholds.d_evasion, thresholds.d_footstep, thresholds.d_track)
    n = round(section.duration / dt) + 1
    ticks: list[LoopTick] = []
    humans = np.full((n, len(scenario.humans), 2), math.nan)
    after_fall = (scenario.safe_fall or SafeFallSection()).after_fall
    fall_time: float | None = None
    with single_threaded_blas():
        for k in range(n):
            t = k * dt
            tick = loop.tick(t)
            ticks.append(tick)
            humans[k] = crowd.positions(t)
            crowd.step(t, dt, body.world_com[:2])
            if recorder is not None:
                recorder.record(tick)
            if video is not None and full is not None:
                behaviors = ", ".join(sorted(b.value for b in tick.supervisor.behaviors))
                video.capture(full, t, f"{tick.supervisor.state.value}: {behaviors or '-'}", areas)
            if progress is not None and k % 100 == 0:
                progress(k / n)
            if full is not None and full.fell and fall_time is None:
                fall_time = t
            if fall_time is not None and t >= fall_time + after_fall:
                break  # the body lies on the floor: the impact has been recorded
    if full is not None:
        full.close()
    run = _collect(
        ticks, humans[: len(ticks)], scenario, robot, loop, perception_section, fall_time
    )
    if recorder is not None:
        metrics = dataclasses.replace(run.metrics, body=recorder.metrics(loop.stats))
        run = dataclasses.replace(run, metrics=metrics)
        run.recording.extra.update(recorder.arrays())
    if video is not None and video_dir is not None:
        run = dataclasses.replace(run, videos=tuple(video.save(Path(video_dir))))
    return run


def body_settings(scenario: Scenario, robot: RobotConstants, fullbody: bool) -> BodySettings:
    """The chapter 6 task generators of a framework scenario: the head (``[visual_tracking]``),
    and on the full body the r_fall estimator, the safe fall (``[safe_fall]``) and the
    manipulation task generator (``[manipulation]``, ``[add_contact]`` with the obstacles
    marked ``surface``)."""
    tracking = scenario.visual_tracking or VisualTrackingSection()
    head = HeadSettings(
        servo=VisualServoParameters(gain=tracking.gain, max_rate=tracking.max_rate),
        gaze_distance=tracking.gaze_distance,
    )
    if not fullbody:
        return BodySettings(head=head, safe_fall=None)
    fall = scenario.safe_fall or SafeFallSection()
    return BodySettings(
        head=head,
        manipulation=manipulation_generator(scenario, robot),
        fall_risk=FallRiskParameters.for_robot(robot.name),
        safe_fall=(
            dataclasses.replace(SafeFallParameters.for_robot(robot.name), influence=fall.influence)
            if fall.enabled
            else None
        ),
    )


def _with_overrides(params: MpcParameters, scenario: Scenario) -> MpcParameters:
    """``params`` with the ``[ismpc]`` table's horizon/weights, if any."""
    section = scenario.ismpc
    if section is None:
        return params
    changes = {
        k: getattr(section, k)
        for k in ("horizon", "k_x", "k_y", "theta_max")
        if getattr(section, k) is not None
    }
    return params.replace(**changes) if changes else params


def _collect(
    ticks: list[LoopTick],
    humans: np.ndarray,
    scenario: Scenario,
    robot: RobotConstants,
    loop: FrameworkLoop,
    perception: PerceptionSection,
    fall_time: float | None = None,
) -> FrameworkRun:
    n = len(ticks)
    t = np.array([k.t for k in ticks])
    com = np.array([k.state.com for k in ticks])
    margin = np.array(
        [
            signed_distance(k.state.zmp, support_polygon(_phase(k.support), robot.foot))
            for k in ticks
        ]
    )
    seen: dict[Footstep, float] = {}
    for k in ticks:
        for foot in k.support:
            seen.setdefault(foot, k.t)
    footsteps = np.array([(tt, f.x, f.y, f.yaw, float(f.side)) for f, tt in seen.items()])
    states = [k.supervisor.state for k in ticks]
    recording = Recording(
        t=t,
        com=np.hstack([com, np.full((n, 1), robot.lip.com_height)]),
        com_vel=np.hstack([np.array([k.state.com_velocity for k in ticks]), np.zeros((n, 1))]),
        zmp=np.array([k.state.zmp for k in ticks]),
        zmp_margin=margin,
        footsteps=footsteps.reshape(-1, 5),
        extra={
            "humans": humans,  # (n, h, 2) m, NaN while absent
            "d_uo": np.array([k.d_uo for k in ticks]),  # (n,) m
            "scale_factor": np.array([k.supervisor.scale_factor for k in ticks]),  # (n,)
            "reference": np.array(
                [(k.reference.vx, k.reference.vy, k.reference.omega) for k in ticks]
            ),  # (n, 3) m/s, m/s, rad/s (robot frame)
            "state": np.array([list(RobotState).index(s) for s in states], dtype=float),
            "r_fall": np.array([k.r_fall for k in ticks]),  # (n,) dimensionless
        },
    )
    shapes = [o.build_shape() for o in scenario.obstacles]
    radii = np.array([h.radius for h in scenario.humans])
    separations: dict[str, float] = {}
    for i, human in enumerate(scenario.humans):
        d = np.linalg.norm(humans[:, i] - com, axis=1) - radii[i] - perception.robot_radius
        separations[human.name] = float(np.nanmin(d)) if np.isfinite(d).any() else math.inf
    response = np.array(loop.stats.response_times) * 1e3
    transitions: list[dict[str, object]] = [
        {
            "time": e.time,
            "from": e.from_state.value,
            "to": e.to_state.value,
            "behavior": e.behavior.value if e.behavior else None,
            "cause": str(e.cause.value),
        }
        for e in loop.supervisor.event_log
        if e.from_state is not e.to_state
    ]
    metrics = FrameworkMetrics(
        min_separation_m=separations,
        collision=any(v < 0.0 for v in separations.values()),
        evasions=loop.stats.maneuvers - loop.stats.infeasible,
        infeasible_evasions=loop.stats.infeasible,
        response_time_median_ms=float(np.median(response)) if response.size else None,
        response_time_max_ms=float(np.max(response)) if response.size else None,
        final_state=states[-1].value,
        states_visited=sorted({s.value for s in states}),
        transitions=transitions,
        walks=loop.stats.walks,
        min_scale_factor=float(min(k.supervisor.scale_factor for k in ticks)),
        goals_reached_s=loop.stats.goals_reached,
        stops=[
            {
                "trigger_time_s": r.trigger_time,
                "steps_to_stop": r.steps_taken,
                "time_to_stop_s": r.time_to_stop,
                "capture_point_margin_m": r.capture_point_margin,
                "reached_static_balance": r.reached_static_balance,
            }
            for r in loop.stats.stops
        ],
        min_footstep_clearance_m=(
            float(sole_clearance(footsteps[:, 1:4], robot.foot, shapes))
            if shapes and len(footsteps)
            else None
        ),
        fell=fall_time is not None,
        fall_time_s=fall_time,
        max_r_fall=max((k.r_fall for k in ticks if math.isfinite(k.r_fall)), default=0.0),
    )
    timeline = Timeline(
        name=scenario.scenario.name,
        thresholds=loop.supervisor.config.thresholds,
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
        events=loop.supervisor.event_log,
    )
    return FrameworkRun(recording, metrics, timeline, tuple(loop.stats.executed))


def _phase(support: tuple[Footstep, ...]) -> GaitPhase:
    kind = PhaseKind.SINGLE_SUPPORT if len(support) == 1 else PhaseKind.DOUBLE_SUPPORT
    return GaitPhase(kind, 0, support, None, None, 0.0, math.inf)
