"""The one builder of every robot scenario run: the loop of Fig. 4.5, its robot and world.

:func:`build_run` turns a :class:`~coexistence.sim.scenario.Scenario` into a
:class:`RunSetup`: the :class:`~coexistence.framework.loop.FrameworkLoop` with

- the safety supervisor of ch. 4 for a framework run (``[supervisor]``/``[thresholds]``), the
  operator's scripted ``[[events]]`` as its task;
- or the supervisor switched off (:class:`~coexistence.framework.fixed_task.
  FixedTaskSupervisor`) with a fixed task: the ``[[commands]]`` velocity schedule walked by the
  IS-MPC (``generator = "ismpc"``), or the planned walk of ``[zmp_plan]`` (closed-form CoM,
  eq. 3.9), with the scripted ``[emergency_stop]`` and ``[footstep_adaptation]``;

the robot it commands (:class:`~coexistence.plants.reduced.ReducedModelRobot`, or the MuJoCo
full body) and the people (:class:`~coexistence.sim.world_spec.Crowd`) and their perception.
The run kinds and the tables each accepts are in :mod:`coexistence.sim.run_kind`.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from coexistence.behaviors.emergency_stop import EmergencyStopParameters
from coexistence.behaviors.evasion import EvasionParameters, EvasionStrategy
from coexistence.behaviors.evasion.choice import EvasionSafety
from coexistence.behaviors.evasion.feasibility import MapClearance
from coexistence.behaviors.footstep_adaptation import FootstepAdaptationParameters
from coexistence.behaviors.pursuit_evasion import PursuitEvasionParameters
from coexistence.behaviors.safe_fall import SafeFallParameters
from coexistence.behaviors.visual_tracking import VisualServoParameters
from coexistence.control import KinematicController
from coexistence.control.heading_hold import HeadingHoldParameters
from coexistence.control.loop_settings import LoopSettings, default_settings
from coexistence.errors import ScenarioError
from coexistence.framework.fixed_task import FixedTask, FixedTaskSupervisor
from coexistence.framework.goal import GoalReachingParameters
from coexistence.framework.head import HeadSettings
from coexistence.framework.loop import (
    BodySettings,
    EvasionSettings,
    FrameworkLoop,
    OperatorInputs,
    Robot,
    Supervisor,
    WalkingSettings,
)
from coexistence.framework.route import RouteParameters
from coexistence.gait.footsteps import Footstep, Side, plan_along_poses, straight_walk_poses
from coexistence.gait.ismpc import MpcParameters, SolverChoice
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import VelocityReference
from coexistence.gait.planned_gait import PlannedGait
from coexistence.gait.reference_limiter import ReferenceRateLimits
from coexistence.gait.timing import GaitTiming
from coexistence.perception.fall_risk import FallRiskParameters
from coexistence.perception.person_velocity import VelocityFilterParameters
from coexistence.plants.mujoco import FullBodySimulation, build_scene
from coexistence.plants.mujoco.framework_robot import (
    CONTACT_DCM_GAIN,
    SETTLE_TIME,
    CameraSettings,
    FullBodyRobot,
)
from coexistence.plants.mujoco.framework_video import FrameworkVideo
from coexistence.plants.mujoco.fullbody_loop import settle
from coexistence.plants.mujoco.person_bodies import PersonDynamics, place_people
from coexistence.plants.mujoco.sensors import SensorEstimation
from coexistence.plants.reduced import PeopleContact, ReducedModelRobot
from coexistence.robots import RobotConstants, get_fullbody
from coexistence.robots.fullbody import FullBodyConstants
from coexistence.safety import KinematicChain, RobotState, SafetySupervisor, TaskKind
from coexistence.safety.separation import SeparationParameters
from coexistence.sim.body_recorder import BodyRecorder
from coexistence.sim.commands import CommandSchedule, VelocityCommand
from coexistence.sim.estimation_section import EstimationSection
from coexistence.sim.manipulation_task import manipulation_generator
from coexistence.sim.perception import ScenePerception
from coexistence.sim.pursuit_agents import EvaderTask, HumanoidPursuer
from coexistence.sim.run_kind import RunKind
from coexistence.sim.scenario import (
    EvasionSection,
    EventSpec,
    FootstepAdaptationSection,
    GoalSection,
    IsMpcSection,
    SafeFallSection,
    Scenario,
    StopActionsSection,
    SupervisorSection,
    VisualTrackingSection,
    ZmpPlanSection,
)
from coexistence.sim.scene import world_scene_spec
from coexistence.sim.sensor_faults import FaultyPerception, FaultyStateRobot
from coexistence.sim.validation import mpc_set
from coexistence.sim.walk_recorder import WalkRecorder
from coexistence.sim.world_spec import Crowd
from coexistence.world.frames import mean_angle

FloatPair = tuple[float, float]

STOP_PARAMETERS = EmergencyStopParameters(
    velocity_tolerance=0.01, position_tolerance=0.005, single_support_margin=0.01
)
"""Emergency-stop tolerances on the full body: static balance at |c'| <= 1 cm/s and
|c - z| <= 5 mm of the observed LIP state (the reduced model's 1 mm/s and 1 mm are below the
measured CoM's oscillation on the servos, about 5 mm/s); a stop on one foot only with the
capture point 1 cm further inside the sole (on its edge the NAO-class hold did not settle)."""


def final_stop_time(commands: tuple[VelocityCommand, ...]) -> float | None:
    """Time (s) of the last command if it is zero (a stop), else None."""
    if len(commands) < 2:
        return None
    last = commands[-1]
    if last.vx == 0.0 and last.vy == 0.0 and last.omega == 0.0:
        return last.time
    return None


def fullbody_parameters(section: IsMpcSection, robot: RobotConstants) -> MpcParameters:
    """The IS-MPC parameters of a full-body scenario: the robot's set with every ``[ismpc]``
    override (:func:`~coexistence.sim.validation.mpc_set`), at the robot's gait-level
    LIP height and full-body swing apex (``FullBodyConstants.swing_height``)."""
    params = mpc_set(section, robot)
    changes: dict[str, object] = {"lip": robot.lip}
    swing = get_fullbody(robot.name).swing_height
    if swing is not None:
        changes["swing_height"] = swing
    return params.replace(**changes)


def _fullbody_stop(
    stop: EmergencyStopParameters, body: FullBodyConstants
) -> EmergencyStopParameters:
    """The stop's tolerances on the full body: no tighter than :data:`STOP_PARAMETERS`; a
    stop on one foot only if the robot allows it (``FullBodyConstants.
    stop_holds_single_support``); a step that close to its touch-down finishes first
    (``stop_finishes_step_within``)."""
    return dataclasses.replace(
        stop,
        hold_single_support=stop.hold_single_support and body.stop_holds_single_support,
        finish_step_within=max(stop.finish_step_within, body.stop_finishes_step_within),
        velocity_tolerance=max(stop.velocity_tolerance, STOP_PARAMETERS.velocity_tolerance),
        position_tolerance=max(stop.position_tolerance, STOP_PARAMETERS.position_tolerance),
        single_support_margin=max(
            stop.single_support_margin, STOP_PARAMETERS.single_support_margin
        ),
    )


def _replan_every(scenario: Scenario, body: FullBodyConstants, mpc: MpcParameters) -> int:
    """``[ismpc] replan_every`` or the robot's rate; it must divide the single, double and
    initial double support samples, so that every phase change is a replanning period."""
    every = (scenario.ismpc or IsMpcSection()).replan_every or body.replan_every
    phases = {"single": mpc.n_single, "double": mpc.n_double, "initial double": mpc.n_initial}
    for name, samples in phases.items():
        if samples % every:
            divisors = [k for k in range(1, samples + 1) if samples % k == 0]
            raise ScenarioError(
                scenario.source, "ismpc.replan_every",
                f"{every} periods must divide the {name} support's {samples} samples of "
                f"{mpc.delta} s (divisors: {divisors})",
            )  # fmt: skip
    return every


def build_planned_gait(
    section: ZmpPlanSection, robot: RobotConstants, feet: tuple[Footstep, Footstep]
) -> PlannedGait:
    """The planned walk of a ``[zmp_plan]`` section on ``robot`` (sec. 3.2) from the
    ``(left, right)`` feet it stands on (plan frame): the poses start at their midpoint and
    heading, the feet as far apart as they stand, the ZMP held there until ``start_time``."""
    timing = GaitTiming(
        single_support=section.single_support or robot.evasion_timing.single_support,
        double_support=section.double_support or robot.evasion_timing.double_support,
    )
    left, right = feet
    mid = 0.5 * (left.position + right.position)
    poses = straight_walk_poses(
        section.steps,
        section.step_length,
        turn_per_step=section.turn_per_step,
        lateral_step=section.lateral_step,
        start=(float(mid[0]), float(mid[1]), mean_angle([left.yaw, right.yaw])),
    )
    plan = plan_along_poses(
        poses,
        first_support=Side.RIGHT if section.first_support == "right" else Side.LEFT,
        step_width=float(np.linalg.norm(left.position - right.position)),
        timing=timing,
        start_time=section.start_time,
    )
    return PlannedGait.from_plan(
        plan,
        eta=robot.lip.eta,
        foot=robot.foot,
        swing_height=section.swing_height or robot.step.swing_height,
        settle_time=section.start_time,
        initial_com=mid,
    )


def build_framework_robot(
    scenario: Scenario,
    robot: RobotConstants,
    *,
    crowd: Crowd | None = None,
    settings: LoopSettings | None = None,
    settle_time: float = SETTLE_TIME,
) -> FullBodyRobot:
    """The full body of ``robot`` in the scene of ``scenario`` (its ``[[humans]]`` and
    ``[[obstacles]]``, :func:`~coexistence.sim.scene.world_scene_spec`), settled
    standing for ``settle_time`` (s), at loop time 0; the people follow ``crowd`` (default: a
    :class:`Crowd` of the scenario's humans, :attr:`FullBodyRobot.crowd`), the scenario's
    pushes act in loop time. A scenario with hand tasks (a ``[manipulation]`` table or a
    contact surface) runs with the capture-point gain :data:`CONTACT_DCM_GAIN`. The head
    camera renders as ``[visual_tracking]`` says (default: on) with the people and the unmapped
    obstacles as the detection candidates."""
    body = get_fullbody(robot.name)
    period = scenario.scenario.control_period
    if abs(period - body.control_period) > 1e-12:
        raise ScenarioError(
            scenario.source, "scenario.control_period",
            f"the full body runs at {body.control_period} s, got {period} s",
        )  # fmt: skip
    if settings is None and (scenario.manipulation is not None or any(
            o.surface for o in scenario.obstacles)):  # fmt: skip
        settings = dataclasses.replace(default_settings(body), dcm_gain=CONTACT_DCM_GAIN)
    estimation = scenario.estimation or EstimationSection()
    sensing = estimation.source == "sensors"
    scene = build_scene(body, dataclasses.replace(
        world_scene_spec(scenario.humans, scenario.obstacles), sensors=sensing))  # fmt: skip
    simulation = FullBodySimulation(scene)
    controller = KinematicController(body, scene.model)
    crowd = crowd if crowd is not None else Crowd(scenario.humans)
    place_people(simulation, crowd, 0.0)
    settle(simulation, controller, duration=settle_time)
    sensors = SensorEstimation(
        simulation.model, simulation.data, body, noise=estimation.noise(),
        parameters=estimation.parameters(),
    ) if sensing else None  # fmt: skip
    tracking = scenario.visual_tracking or VisualTrackingSection()
    camera = (
        CameraSettings(tracking.width, tracking.height, tracking.rate, tracking.min_pixels)
        if tracking.camera else None
    )  # fmt: skip
    stops = scenario.stop_actions or StopActionsSection()
    unexpected = {o.name for o in scenario.obstacles if not o.mapped}
    candidates = {geom: name for name, geom in scene.person_geoms.items()} | {
        geom: name for name, geom in scene.obstacle_geoms.items() if name in unexpected
    }
    return FullBodyRobot(
        simulation, controller, settings=settings, crowd=crowd, pushes=scenario.pushes,
        camera=camera, candidates=candidates,
        surfaces=frozenset(f"obstacle_{o.name}" for o in scenario.obstacles if o.surface),
        a2_stiffness=stops.a2_stiffness, a1_fold_arms=stops.a1_fold_arms, estimation=sensors,
        person_dynamics={
            h.name: PersonDynamics(mass=h.mass, stops_on_contact=h.contact == "stop")
            for h in scenario.humans
        },
    )  # fmt: skip


def evasion_parameters(section: EvasionSection, robot: RobotConstants) -> EvasionParameters:
    """The evasion parameters of a ``[evasion]`` table on ``robot``."""
    return EvasionParameters(
        speed=section.speed,
        k=section.k,
        step_size=section.step_size,
        timing=GaitTiming(
            section.single_support or robot.evasion_timing.single_support,
            section.double_support or robot.evasion_timing.double_support,
        ),
        step_width=robot.step.step_width,
        foot=robot.foot,
        lip=robot.lip,
        straight_distance=section.straight_distance,
        initial_double_support=section.initial_double_support,
    )


def evasion_safety(
    scenario: Scenario, params: EvasionParameters
) -> tuple[EvasionSafety, VelocityFilterParameters]:
    """The predicted evasion choice and its S_p test for a framework run (issue #15): T_r =
    perception latency + perception period + control period, Z_d = 3 noise_std, C = 0 (people
    are footprint discs), Z_r = 1 cm; T_s = two steps of the evasion gait (the step in
    progress completes, one step brings the feet together: ``PlannedGait.stopped_at``); the
    tracker with the perception's noise and latency over d_track; with ``[evasion] trigger =
    "predicted"`` the early trigger at ``trigger_clearance`` (above d_stop)."""
    perception = scenario.perception_section()
    th = scenario.supervisor_config().thresholds
    section = scenario.evasion or EvasionSection()
    trigger = section.trigger_clearance if section.trigger == "predicted" else None
    if trigger is not None and not trigger > th.d_stop:
        raise ScenarioError(
            scenario.source, "evasion.trigger_clearance",
            f"expected a clearance above d_stop = {th.d_stop} m, got {trigger} m",
        )  # fmt: skip
    separation = SeparationParameters(
        reaction_time=perception.latency + 1.0 / perception.rate
        + scenario.scenario.control_period,
        intrusion_distance=0.0,
        human_uncertainty=3.0 * perception.noise_std,
        robot_uncertainty=0.01,
    )  # fmt: skip
    safety = EvasionSafety(
        separation,
        stopping_time=2.0 * params.timing.step_duration,
        d_stop=th.d_stop,
        trigger_clearance=trigger,
    )
    tracking = VelocityFilterParameters(
        position_noise=max(perception.noise_std, 1e-3), latency=perception.latency,
        track_range=th.d_track,
    )  # fmt: skip
    return safety, tracking


def protective_separation(evasion: EvasionSafety, mpc: MpcParameters) -> EvasionSafety:
    """The speed and separation monitoring of a walking robot (``[supervisor]
    protective_stop``): the S_p terms of the evasion's test, with T_s the walking gait's
    longest stop: the step in progress finishes and one more step brings the CoM over the
    feet (two steps), or a swing foot held in the air comes down (one single support more)."""
    timing = mpc.timing
    return dataclasses.replace(
        evasion,
        stopping_time=2.0 * timing.step_duration + timing.single_support,
        d_stop=0.0,  # E1 keeps d_stop; this is S_p alone
    )


def walking_settings(scenario: Scenario, robot: RobotConstants) -> WalkingSettings:
    """The IS-MPC set (robot's, with the ``[ismpc]`` overrides), the goal-reaching law, the
    footstep adaptation (``[footstep_adaptation]``), the emergency stop's tolerances
    (``[emergency_stop]``) and the mapped obstacles of a walking or framework scenario."""
    params = mpc_set(scenario.ismpc or IsMpcSection(), robot)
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
    stop = scenario.emergency_stop
    tolerances = (
        EmergencyStopParameters(
            velocity_tolerance=stop.velocity_tolerance,
            position_tolerance=stop.position_tolerance,
            sole_margin=stop.sole_margin,
        )
        if stop is not None
        else EmergencyStopParameters()
    )
    route = RouteParameters(margin=g.route_margin) if g.route else None
    # the obstacles of the robot's map: footstep adaptation plans around them on every walk
    # (the unmapped ones only once perception reports them)
    mapped = tuple(o.build_shape() for o in scenario.obstacles if o.mapped)
    return WalkingSettings(
        mpc=params, goal=goal, adaptation=adaptation, stop=tolerances, route=route,
        map_obstacles=mapped,
    )  # fmt: skip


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


@dataclass
class RunSetup:
    """Everything a run needs, built once from its scenario (:func:`build_run`).

    Attributes:
        loop: the framework loop of Fig. 4.5 (supervisor on, or off with a fixed task).
        plant: the robot the loop commands (reduced model or MuJoCo full body).
        crowd: the scenario's people (stepped by the runner after each tick).
        start_time: the clock (s) of the first tick (``[ismpc] start_time`` of a walk).
        ticks: the number of ticks (the duration at the control period, both ends included).
        divergence_distance: a walking run ends once the CoM is this far (m) from the support
            feet (None: never ends early for that).
        supervised: the safety supervisor runs (a ``[supervisor]``/``[thresholds]`` table).
        full: the full body (None on the reduced model), with its recorders (the chapter 6
            signals of a framework run; the measured walk of every run) and video.
    """

    loop: FrameworkLoop
    plant: Robot
    crowd: Crowd
    start_time: float
    ticks: int
    divergence_distance: float | None
    supervised: bool
    full: FullBodyRobot | None = None
    recorder: BodyRecorder | None = None
    walk_recorder: WalkRecorder | None = None
    video: FrameworkVideo | None = None
    areas: tuple[float, ...] = ()
    render_time: float = 0.0
    """Wall time (s) spent rendering video frames during the loop (updated by the runner)."""
    agents: tuple[HumanoidPursuer, ...] = ()
    """Other humanoids of the world (the pursuer of a pursuit-evasion game), stepped by the
    runner after each tick towards the robot."""


class CommandOperator:
    """The fixed task of a walking run: the ``[[commands]]`` schedule as a reference-velocity
    task (robot frame) at every instant."""

    def __init__(self, commands: tuple[VelocityCommand, ...]) -> None:
        self._schedule = CommandSchedule(commands)

    def __call__(self, t: float) -> OperatorInputs:
        return OperatorInputs(task=TaskKind.REFERENCE_VELOCITY, velocity=self._schedule.at(t))


def _standing(pose: tuple[float, float, float], width: float) -> tuple[Footstep, Footstep]:
    """(left, right) feet ``width`` (m) apart, standing at ``pose`` (x, y, yaw) (m, rad)."""
    x, y, yaw = pose
    half = 0.5 * width
    dx, dy = -math.sin(yaw) * half, math.cos(yaw) * half
    return Footstep(x + dx, y + dy, yaw, Side.LEFT), Footstep(x - dx, y - dy, yaw, Side.RIGHT)


def _idle_operator(t: float) -> OperatorInputs:
    """No task (a planned walk runs by itself)."""
    return OperatorInputs()


#: A perception sample older than this many perception periods (plus one control period) is
#: a dropout: d_uo goes missing to the supervisor (``FrameworkLoop.perception_timeout``).
PERCEPTION_TIMEOUT_PERIODS = 2.0


def build_run(scenario: Scenario, robot: RobotConstants, *, video: bool = False) -> RunSetup:
    """Build the loop, the robot and the world of ``scenario`` (the one builder of every
    robot scenario; ``video`` prepares the full body's frames)."""
    section = scenario.scenario
    dt = section.control_period
    kind = scenario.kind
    crowd = Crowd(scenario.humans, obstacles=tuple(o.build_shape() for o in scenario.obstacles))
    perception = ScenePerception(scenario.perception_section(), crowd,
                                 scenario.obstacles)  # fmt: skip
    evasion = scenario.evasion or EvasionSection()
    walking = walking_settings(scenario, robot)
    start_time = 0.0
    divergence: float | None = None
    supervisor: Supervisor
    operator: Callable[[float], OperatorInputs]
    planned = None
    areas: tuple[float, ...] = ()
    agents: tuple[HumanoidPursuer, ...] = ()
    pose = (0.0, 0.0, 0.0)
    game_task: EvaderTask | None = None
    if kind is RunKind.PURSUIT_EVASION:
        pe = scenario.pursuit_evasion
        assert pe is not None
        if pe.model != "humanoid":
            raise ScenarioError(
                scenario.source, "pursuit_evasion.model",
                "the loop walks a humanoid; the unicycle game (Fig. 5.5) is played by "
                "sim.pursuit_run",
            )  # fmt: skip
        game = PursuitEvasionParameters.identical(pe.speed, pe.k, control_period=dt)
        shapes = tuple(o.build_shape() for o in scenario.obstacles)
        # the fast path handles the half-planes of eq. 5.14 (pe_cylinder: final radius and sole
        # clearance equal to the reference solver's within 1e-9, 11.6 s instead of 65 s CPU)
        solver = SolverChoice.FAST
        adaptation = walking.adaptation
        assert adaptation is not None  # [footstep_adaptation] enabled by default
        walking = dataclasses.replace(walking, map_obstacles=shapes, solver=solver)
        pursuer = HumanoidPursuer(
            (pe.pursuer[0], pe.pursuer[1], pe.pursuer[2]), mpc=walking.mpc, game=game,
            adaptation=adaptation, obstacles=shapes, solver=solver,
        )  # fmt: skip
        agents = (pursuer,)
        supervisor = FixedTaskSupervisor(FixedTask())
        game_task = EvaderTask(pursuer, game)
        operator = game_task
        pose = (pe.evader[0], pe.evader[1], pe.evader[2])
    elif kind is RunKind.FRAMEWORK:
        config = scenario.supervisor_config()
        supervisor = SafetySupervisor(config)
        operator = ScriptedOperator(scenario.events, dt)
        th = config.thresholds
        areas = (th.d_stop, th.d_evasion, th.d_footstep, th.d_track)
        if section.model != "fullbody":  # a diverging LIPM is a fall of the reduced model
            divergence = (scenario.ismpc or IsMpcSection()).divergence_distance
    else:
        stop = scenario.emergency_stop
        stop_time = stop.time if stop is not None else None
        if kind is RunKind.WALK and section.model == "fullbody" and stop_time is None:
            stop_time = final_stop_time(scenario.commands)
        supervisor = FixedTaskSupervisor(
            FixedTask(stop_time=stop_time,
                      footstep_adaptation=scenario.footstep_adaptation is not None
                      and walking.adaptation is not None)
        )  # fmt: skip
        if kind is RunKind.PLANNED_WALK:
            operator = _idle_operator
        else:
            operator = CommandOperator(scenario.commands)
            ismpc = scenario.ismpc or IsMpcSection()
            divergence = ismpc.divergence_distance
            if section.model != "fullbody":
                start_time = ismpc.start_time
    full = recorder = frames = walk_recorder = None
    plant: Robot
    if section.model == "fullbody":
        full = build_framework_robot(scenario, robot, crowd=crowd)
        body = full.controller.robot
        plant, feet = full, full.standing_feet()
        mpc = fullbody_parameters(scenario.ismpc or IsMpcSection(), robot)
        walking = dataclasses.replace(
            walking,
            mpc=mpc,
            stop=_fullbody_stop(walking.stop, body),
            replan_every=_replan_every(scenario, body, mpc),
            heading_hold=HeadingHoldParameters() if full.executor.has_drift else None,
            reference_limits=ReferenceRateLimits.for_mpc(mpc, zmp_error=body.zmp_tracking_error),
            walk_envelope=body.walk_envelope,
        )
        operator = PlanFrameGoals(operator, full.to_plan)
        recorder = BodyRecorder(full, scenario)
        objects = [h.name for h in scenario.humans] + [o.name for o in scenario.obstacles]
        walk_recorder = WalkRecorder(full, robot.foot, objects)
        if video:
            frames = FrameworkVideo(full)
    else:
        walks = kind in (RunKind.WALK, RunKind.PURSUIT_EVASION)
        width = walking.mpc.lateral_distance if walks else robot.step.step_width
        feet = _standing(pose, width)
        touch = (
            PeopleContact(
                crowd.positions,
                np.array([h.radius for h in scenario.humans], dtype=float),
                scenario.perception_section().radius,
            )
            if kind is RunKind.FRAMEWORK and scenario.humans
            else None
        )
        plant = ReducedModelRobot(
            robot.lip, robot.mass, LipState.at_rest([pose[0], pose[1]]), scenario.pushes,
            people=touch, start_time=start_time, foot=robot.foot,
        )  # fmt: skip
    if kind is RunKind.PLANNED_WALK:
        assert scenario.zmp_plan is not None  # Scenario.__post_init__
        planned = build_planned_gait(scenario.zmp_plan, robot, feet)
    mapped = tuple(o.build_shape() for o in scenario.obstacles if o.mapped)
    eva_params = evasion_parameters(evasion, robot)
    safety, tracking = (
        evasion_safety(scenario, eva_params) if kind is RunKind.FRAMEWORK else (None, None)
    )
    if safety is not None and (scenario.supervisor or SupervisorSection()).protective_stop:
        walking = dataclasses.replace(
            walking, protective=protective_separation(safety, walking.mpc)
        )
    if evasion.choice != "predicted":
        safety = None  # the thesis rule; the tracks still map static objects (E1 deadlock)
    faults = scenario.sensor_faults
    loop = FrameworkLoop(
        supervisor=supervisor,
        robot=FaultyStateRobot(plant, faults, start_time) if faults else plant,
        perception=FaultyPerception(perception, faults) if faults else perception,
        operator=operator,
        evasion=EvasionSettings(
            EvasionStrategy.parse(evasion.strategy),
            eva_params,
            mapped,
            MapClearance(sole=evasion.map_clearance),
            evasion.path or (full.controller.robot.evasion_path if full else "planning"),
            safety=safety,
            tracking=tracking,
        ),
        feet=feet,
        step_width=robot.step.step_width,
        control_period=dt,
        walking=walking,
        body=body_settings(scenario, robot, full is not None),
        planned=planned,
        perception_timeout=PERCEPTION_TIMEOUT_PERIODS / perception.section.rate + dt,
    )
    if game_task is not None:
        game_task.bind(lambda: plant.world_com[:2], lambda: loop.heading)
    return RunSetup(
        loop=loop,
        plant=plant,
        crowd=crowd,
        start_time=start_time,
        ticks=round(section.duration / dt) + 1,
        divergence_distance=divergence,
        supervised=kind is RunKind.FRAMEWORK,
        full=full,
        recorder=recorder if kind is RunKind.FRAMEWORK else None,
        walk_recorder=walk_recorder,
        video=frames,
        areas=areas,
        agents=agents,
    )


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
