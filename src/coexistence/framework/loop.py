"""The control loop of Fig. 4.5: perception -> supervisor -> behaviors -> locomotion -> robot.

Every control period :meth:`FrameworkLoop.tick`

1. reads the perception (:class:`Perception`) at the robot's position and tracks the closest
   person;
2. builds the :class:`~coexistence.safety.SafetyInputs` (perception, scripted battery/contact/
   operator events, the task, the evasion feasibility f_evasion) and ticks the supervisor;
3. turns the supervisor's requests into locomotion (:class:`Locomotion` modes):

   - standing (idle, manipulation, stopped): :class:`StandingGenerator` on the current feet;
   - an evasion request while standing plans a maneuver (planning-based path: closed-form gait,
     sec. 5.1.1) checked against the map; an infeasible one sets f_evasion = FALSE for the next
     tick (the supervisor then stops); a stop request or the release of the evasion brings the
     maneuver to a stop after the step in progress (:meth:`PlannedGait.stopped_at`); with the
     predicted choice, the candidate maneuvers of the current stance are planned a few per
     tick while the robot stands with a person tracked, ahead of any choice;
   - a walking task (goal or reference velocity) in locomotion runs the IS-MPC inside an
     :class:`~coexistence.behaviors.emergency_stop.EmergencyStop`: references from the
     goal-reaching law (:mod:`.goal`, aimed along the route around the people standing in
     the way, :mod:`.route`, and waiting where one of them blocks the goal) or the task,
     multiplied by the supervisor's
     velocity-scaling factor (sec. 6.3); footstep adaptation (eq. 5.13/5.14) against the
     unexpected objects of the FootstepAdaptationRequest; a stop request (A4), leaving
     locomotion or reaching the goal stops with the capture point (sec. 5.3), and the robot
     stands on the final feet once static;
4. runs the other task generators (chapter 6): the head (:mod:`.head`: image-based visual
   tracking, the idle scan), the manipulation task generator (:mod:`.manipulation`: hand
   motions with velocity/force scaling, add contact) and the realisation of the stop actions
   A1/A2 and of the safe fall, sent as one :class:`~coexistence.framework.body.BodyCommand`;
5. steps the locomotion generator and applies its output to the robot (:class:`Robot`).

The risk of fall r_fall is estimated each tick from the robot's balance sample
(:mod:`coexistence.perception.fall_risk`; 0 for a robot without one, the reduced model). A
sample that cannot be built or is invalid (a sensor fault: NaN, no data) makes r_fall *missing*
for the supervisor, which holds its last value until the input timeout and then stops (an
input fault); a camera image that cannot be read is no image (the head falls back on the
perceived position). A LIP state the robot cannot measure (``Robot.measure`` raises) is
predicted from the last one and the commanded output (:mod:`.state_measurement`), and the robot's
speed goes to the supervisor as NaN (an input fault: the stop, planned on the predicted state);
a perception sample older than ``perception_timeout`` (a dropout) makes d_uo missing (stale
after the supervisor's input timeout: the stop). Each is logged once per fault episode; the
tick never raises.

Fallback order of a tick: safe fall -> the fall plan goes to the robot, whose fall controller
owns the body (the locomotion output is ignored); stop -> finish the step and stand (A4), hold
the hand (A3), fold the arms (A1) or make the touched chain compliant (A2); else execute the
behaviors' requests.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.behaviors.emergency_stop import (
    EmergencyStop,
    EmergencyStopParameters,
    StopReport,
)
from coexistence.behaviors.evasion import (
    EvasionManeuver,
    EvasionParameters,
    EvasionStrategy,
    check_feasibility,
    plan_evasion,
)
from coexistence.behaviors.evasion.choice import (
    CandidatePlans,
    ChoiceOutcome,
    EvasionChoice,
    EvasionSafety,
    choose_maneuver,
    forecast,
    predicts_approach,
    prepare_candidates,
    recheck,
    standing_forecast,
)
from coexistence.behaviors.evasion.feasibility import MapClearance
from coexistence.behaviors.footstep_adaptation import (
    FootstepAdaptation,
    FootstepAdaptationParameters,
)
from coexistence.behaviors.safe_fall import FallPlan, SafeFallParameters, plan_fall
from coexistence.control.gait_phase import (
    FootContactState,
    FootForces,
    GaitPhaseDetector,
    GaitPhaseParameters,
)
from coexistence.control.heading_hold import HeadingHold, HeadingHoldParameters
from coexistence.errors import CoexistenceError
from coexistence.framework.body import ArmSensing, BodyCommand, CameraView, HandSetPoint
from coexistence.framework.goal import (
    Detour,
    GoalReachingParameters,
    detour_direction,
    goal_reached,
    goal_reference,
)
from coexistence.framework.head import HeadSettings, HeadStep, HeadTaskGenerator
from coexistence.framework.manipulation import ContactInputs, ManipulationTaskGenerator
from coexistence.framework.route import (
    KeepOut,
    Route,
    RouteParameters,
    keep_outs,
    plan_route,
    standing_point,
    tracked_keep_outs,
)
from coexistence.framework.state_measurement import StateMeasurement
from coexistence.framework.tracking import ClosestObjectTracker
from coexistence.gait.footsteps import Footstep, Side
from coexistence.gait.ismpc import IsMpc, MpcParameters, OrientationCost, SolverChoice
from coexistence.gait.ismpc.problem import FootstepHalfPlane
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import LocomotionOutput, SolveStatus, VelocityReference
from coexistence.gait.multirate import MultiRateGenerator, WalkingGenerator
from coexistence.gait.planned_gait import PlannedGait, PlannedGaitGenerator, StandingGenerator
from coexistence.gait.reference_limiter import ReferenceRateLimiter, ReferenceRateLimits
from coexistence.perception.fall_risk import (
    BalanceSample,
    FallRisk,
    FallRiskFilter,
    FallRiskParameters,
    fall_risk,
)
from coexistence.perception.person_velocity import (
    PersonVelocityEstimator,
    VelocityFilterParameters,
)
from coexistence.perception.static_map import StaticMapParameters, StaticObjectMap
from coexistence.robots.fullbody import WalkEnvelope
from coexistence.safety import (
    Behavior,
    EvasionRequest,
    FootstepAdaptationRequest,
    HeadTarget,
    KinematicChain,
    RobotState,
    SafetyInputs,
    StopEvent,
    StopRequest,
    SupervisorEvent,
    SupervisorOutput,
    TaskKind,
    UnexpectedObject,
    nearest_moving,
)
from coexistence.world.frames import PlanFrame, mean_angle
from coexistence.world.motion import Track
from coexistence.world.shapes import Disc, Shape

FloatArray = NDArray[np.float64]
_log = logging.getLogger(__name__)

#: Candidate evasion maneuvers planned per control period ahead of a predicted choice (about
#: 0.75 ms of CPU each on NAO's evasion gait; 32 candidates by default).
CANDIDATES_PER_TICK = 4

NOTHING_SEEN = 10.0
"""d_uo (m) when every perceived object is mapped (the scene perception's sensing range)."""

_SEPARATION_MONITORED = frozenset({RobotState.LOCOMOTION, RobotState.MANIPULATION})
"""The states in which the protective separation can stop the robot (it moves)."""

_CLOSING_SPEED = 0.05
"""m/s: a person closing in on the walking robot faster than this (perceived velocity towards
the robot) has the whole walking reference scaled; slower (standing, walking away), only the
robot's motion towards them (:meth:`FrameworkLoop._scaled_towards_nearest`). Half the
slowest walker of the shipped sweeps (0.1 m/s); perception reports a standing person at 0."""

_WORLD = PlanFrame()
"""The plan frame of a robot whose feet land where they are planned: the world."""

_LOOKAHEAD = 0.3
"""m: goal reaching aims at the point this far along its route (pure pursuit)."""

_FREE_TIME = 1.0
"""s: a robot waiting near a blocked goal walks on once the goal has been free this long."""

_REPLAN = 0.02
"""m: goal reaching's route is planned again once the robot, or a keep-out disc's centre or
radius, moved this far from where it was when the route was planned."""

_APPROACH_SIGMAS = 3.0
"""The evasion trigger's approach rate is the tracked closing speed less this many standard
deviations of its least-squares estimate (:meth:`FrameworkLoop._tracked_d_uo_rate`)."""

_STILL_SPEED = 0.02
"""m/s: a CoM slower than this is a robot standing still (the static map's E1 stop)."""

HAZARD_RADIUS = 0.25
"""The safe fall takes each perceived object as a disc of this radius (m, a person's footprint):
about a person's centre, just behind an inanimate object's closest point as seen from the
robot (:meth:`FrameworkLoop._hazards`)."""


class ContactSensing(Protocol):
    """An unexpected-contact reading: ``f_uc`` and the kinematic chain touched."""

    @property
    def f_uc(self) -> bool: ...

    @property
    def chain(self) -> KinematicChain | None: ...


class Robot(Protocol):
    """The robot the loop commands: the reduced model or the full body.

    ``measure`` is the LIP state the generators plan from (the plan's frame; it raises a
    :class:`~coexistence.errors.CoexistenceError` when the state cannot be measured, a sensor
    fault the loop reacts to), ``world_com`` the
    CoM ground position (m, world) perception measures people against, ``contact`` the
    robot's own unexpected-contact sensing (None without contact sensors), and
    ``set_head_target`` the gaze target of the head task generator (m, world; None: ahead).
    The chapter 6 sensing is optional (None: the robot has none): ``balance`` the sample
    r_fall is estimated from, ``camera_view(t)`` the head camera's latest image, ``arms`` the
    arms and hand forces; ``command_body`` takes the non-locomotion commands of the period
    (:class:`~coexistence.framework.body.BodyCommand`), before ``apply``. ``plan_frame`` is
    where the frame of the plan lies in the world (the identity when the feet land where they
    are planned).
    """

    def measure(self) -> LipState: ...

    def apply(self, output: LocomotionOutput, t: float, dt: float) -> None: ...

    @property
    def world_com(self) -> FloatArray: ...

    def contact(self) -> ContactSensing | None: ...

    def set_head_target(self, point: FloatArray | None) -> None: ...

    def balance(self) -> BalanceSample | None: ...

    def camera_view(self, t: float) -> CameraView | None: ...

    def arms(self) -> ArmSensing | None: ...

    def command_body(self, command: BodyCommand) -> None: ...

    @property
    def plan_frame(self) -> PlanFrame: ...


@runtime_checkable
class FootForceSensing(Protocol):
    """A robot with sole force sensing (the full body; the reduced model has none): the normal
    force under each sole now (N) and its weight (N), from which the loop detects touch-down
    and lift-off (:mod:`coexistence.control.gait_phase`) for the emergency stop, and the
    (left, right) soles measured now (frame of the plan), where a landed foot stands."""

    def foot_forces(self) -> FootForces: ...

    def standing_feet(self) -> tuple[Footstep, Footstep]: ...

    @property
    def weight(self) -> float: ...


class Supervisor(Protocol):
    """What the loop asks of the supervisor: one output per sample, and the log of its state
    changes (:class:`~coexistence.safety.SafetySupervisor`, or
    :class:`~coexistence.framework.fixed_task.FixedTaskSupervisor` when it is switched off)."""

    def tick(self, inputs: SafetyInputs) -> SupervisorOutput: ...

    @property
    def event_log(self) -> Sequence[SupervisorEvent]: ...


class Observation(Protocol):
    """What :class:`Perception` reports (see :class:`coexistence.sim.perception.Observation`)."""

    @property
    def time(self) -> float: ...

    @property
    def d_uo(self) -> float: ...

    @property
    def closest(self) -> int: ...

    @property
    def closest_position(self) -> FloatArray | None: ...

    @property
    def objects(self) -> tuple[UnexpectedObject, ...]: ...


class Perception(Protocol):
    def observe(self, t: float, robot_xy: FloatArray) -> Observation: ...


@dataclass(frozen=True)
class OperatorInputs:
    """Scripted inputs at one instant: battery, unexpected contact, the operator's release,
    the task (thesis sec. 4.3 assumptions) with its goal (m, world) or reference velocity."""

    l_battery: float = 1.0
    f_uc: bool = False
    contact_chain: KinematicChain | None = None
    operator_release: RobotState | None = None
    task: TaskKind = TaskKind.NONE
    goal: tuple[float, float] | None = None
    velocity: VelocityReference | None = None


@dataclass(frozen=True)
class EvasionSettings:
    """How the evasion behavior plans: strategy and parameters, the known map to check the
    maneuver against (f_evasion), and the path (sec. 5.1.1): ``planning`` executes the
    closed-form gait of the maneuver; ``mpc`` feeds the maneuver's unicycle velocities
    (v, omega) as references to the IS-MPC (needs walking settings)."""

    strategy: EvasionStrategy
    params: EvasionParameters
    map_obstacles: tuple[Shape, ...] = ()
    clearance: MapClearance | None = None
    path: Literal["planning", "mpc"] = "planning"
    safety: EvasionSafety | None = None
    """The maneuver chosen from the predicted closest approach of every tracked person and
    checked against the protective separation S_p (:mod:`coexistence.behaviors.evasion.
    choice`); None: the thesis rule against the closest person, checked against the map only."""
    tracking: VelocityFilterParameters | None = None
    """The person-velocity estimator's model (needed with ``safety``); with it, static objects
    holding an E1 stop are mapped (:mod:`coexistence.perception.static_map`)."""
    static_map: StaticMapParameters = field(default_factory=StaticMapParameters)


@dataclass(frozen=True)
class WalkingSettings:
    """How walking tasks run: the IS-MPC set, the goal-reaching law, footstep adaptation
    (None: off), the emergency stop's tolerances, the replanning rate and the heading hold."""

    mpc: MpcParameters
    goal: GoalReachingParameters = field(default_factory=GoalReachingParameters)
    adaptation: FootstepAdaptationParameters | None = None
    stop: EmergencyStopParameters = field(default_factory=EmergencyStopParameters)
    obstacle_radius: float = 0.02
    replan_every: int = 1
    """The IS-MPC replans every this many periods, its plan played back in between (the
    robot's ``replan_every``; :class:`~coexistence.gait.multirate.MultiRateGenerator`)."""
    heading_hold: HeadingHoldParameters | None = None
    """The heading hold of reference-velocity walks on a robot whose plan frame drifts
    (:mod:`coexistence.control.heading_hold`; None: off)."""
    map_obstacles: tuple[Shape, ...] = ()
    """Known obstacles (world) the footstep adaptation always plans around, besides the
    unexpected objects the supervisor reports (eq. 5.13/5.14)."""
    reference_limits: ReferenceRateLimits | None = None
    """Rate limit of the operator's reference velocity: a ``[[commands]]`` step reaches the
    IS-MPC through a bounded acceleration (:mod:`coexistence.gait.reference_limiter`); None:
    off, the reference in force at once (the thesis's reduced model)."""
    walk_envelope: WalkEnvelope | None = None
    """The commanded walking velocities the body realises without falling (the full body's
    measured :class:`~coexistence.robots.fullbody.WalkEnvelope`): the operator's reference and
    goal reaching's are scaled into it (a warning once per walk); None: no limit (the reduced
    model)."""
    route: RouteParameters | None = field(default_factory=RouteParameters)
    """Goal reaching's route around the people standing in the way, outside their stop areas,
    and the wait at a goal one of them blocks (:mod:`coexistence.framework.route`); None: the
    local law alone (footstep adaptation and the detour)."""
    solver: SolverChoice = SolverChoice.FAST
    """The IS-MPC's solver path (the dense reference is quicker when the obstacle terms change
    every cycle)."""
    gait_phase: GaitPhaseParameters | None = field(default_factory=GaitPhaseParameters)
    """Contact-based touch-down / lift-off detection on a robot with sole force sensing
    (:class:`FootForceSensing`): the emergency stop takes a foot measured on the ground as a
    stance foot (None, or a robot without sensing: the gait clock alone)."""
    protective: EvasionSafety | None = None
    """Speed and separation monitoring of a walking robot (ISO/TS 15066): every tick the
    clearance to each tracked moving object less its protective separation S_p (its estimated
    approach speed, the robot's velocity towards it, ``stopping_time`` of the walking gait) is
    ``SafetyInputs.separation_margin``; the supervisor stops the walk when it is negative
    (``StopEvent.PROTECTIVE_SEPARATION``). None: off (the thesis: E1 at d_stop only). Needs
    the person-velocity estimator (``EvasionSettings.tracking``)."""


@dataclass(frozen=True)
class BodySettings:
    """The chapter 6 task generators: head (visual tracking, scan), manipulation (None: no
    hand tasks), the r_fall estimator and the safe fall (None: no fall plan is sent, the robot
    keeps executing the locomotion output while falling: the comparison case)."""

    head: HeadSettings = field(default_factory=HeadSettings)
    manipulation: ManipulationTaskGenerator | None = None
    fall_risk: FallRiskParameters | None = None
    safe_fall: SafeFallParameters | None = field(default_factory=SafeFallParameters)


@dataclass(frozen=True)
class LoopTick:
    """What happened in one control period (the recording of the framework)."""

    t: float
    state: LipState
    output: LocomotionOutput
    """What the locomotion generator of the period produced (its phase gives the support)."""
    supervisor: SupervisorOutput
    d_uo: float
    f_evasion: bool
    maneuver_started: bool
    reference: VelocityReference
    task: TaskKind
    r_fall: float = 0.0
    """The r_fall estimate given to the supervisor (NaN: missing, a sensor fault)."""
    fall_risk: FallRisk | None = None
    """The raw r_fall estimate of the period with its terms (None: no estimate)."""
    head: HeadStep | None = None
    body: BodyCommand = field(default_factory=BodyCommand)
    contact: ContactInputs | None = None
    separation_margin: float | None = None
    """``SafetyInputs.separation_margin`` of the period (m; None: not monitored)."""

    @property
    def support(self) -> tuple[Footstep, ...]:
        """The support feet of the period (m, rad; the plan's frame)."""
        return self.output.phase.support


@dataclass
class _Maneuver:
    gait: PlannedGait
    generator: PlannedGaitGenerator
    stopping: bool = False
    planning_time: float = 0.0
    scripted: bool = False
    """The scripted planned walk of the task (not an evasion: no evasion release ends it)."""


@dataclass
class LoopStats:
    """Counters of a run: maneuvers planned, infeasible ones, response times (s), walks
    started, emergency-stop reports, goals reached."""

    maneuvers: int = 0
    infeasible: int = 0
    response_times: list[float] = field(default_factory=list)
    executed: list[EvasionManeuver] = field(default_factory=list)
    walks: int = 0
    stops: list[StopReport] = field(default_factory=list)
    goals_reached: list[float] = field(default_factory=list)
    goals_blocked: list[float] = field(default_factory=list)
    """Times (s) the robot stopped at the free point nearest to a goal a standing person
    blocks, to wait (:mod:`coexistence.framework.route`)."""
    waiting: bool = False
    """The robot waits at a blocked goal (now, or at the end of the run)."""
    fall_plan: FallPlan | None = None
    fall_plan_time: float | None = None
    choices: list[tuple[float, EvasionChoice]] = field(default_factory=list)
    """Every predicted choice (time s, choice), with ``EvasionSettings.safety``."""
    early_stops: list[float] = field(default_factory=list)
    """Times (s) a maneuver in progress stopped because its remainder no longer kept the
    protective separation."""
    min_half_plane_margin: float = math.inf
    """The smallest n_obs^T (p_f - B) (m) of eq. 5.14 over every cycle's planned footsteps
    and half-planes (inf: never constrained); >= 0 means no footstep in a forbidden region."""
    walk_generators: list[EmergencyStop] = field(default_factory=list)
    """The generator of every walk (an IS-MPC inside its emergency stop), in start order:
    footsteps, solve statistics, stop mode and report."""


def _initial_state(robot: Robot, feet: tuple[Footstep, Footstep]) -> LipState:
    """The state before the first tick: the robot's measurement, or (a measurement fault
    from the start) at rest above the midpoint of its feet."""
    try:
        return robot.measure()
    except CoexistenceError:
        left, right = feet
        return LipState.at_rest([0.5 * (left.x + right.x), 0.5 * (left.y + right.y)])


class FrameworkLoop:
    """The framework of Fig. 4.5 around a robot (mutable: supervisor, robot, behaviors)."""

    def __init__(
        self,
        *,
        supervisor: Supervisor,
        robot: Robot,
        perception: Perception,
        operator: Callable[[float], OperatorInputs],
        evasion: EvasionSettings,
        feet: tuple[Footstep, Footstep],
        step_width: float,
        control_period: float,
        walking: WalkingSettings | None = None,
        body: BodySettings | None = None,
        planned: PlannedGait | None = None,
        perception_timeout: float | None = None,
    ) -> None:
        self.supervisor = supervisor
        self.robot = robot
        self.perception = perception
        self.operator = operator
        self.evasion = evasion
        self.step_width = step_width
        self.dt = control_period
        self.tracker = ClosestObjectTracker(window=evasion.params.detection.history_window)
        if evasion.safety is not None and evasion.tracking is None:
            raise CoexistenceError("EvasionSettings.safety needs EvasionSettings.tracking")
        self.people = (
            PersonVelocityEstimator(evasion.tracking) if evasion.tracking is not None else None
        )
        """The velocity estimates of every perceived object within d_track (None: off)."""
        self._rechecked_at: float | None = None
        self._predicted_at: float | None = None  # perception sample of the early trigger
        self._predicted = False
        self._evasion_active = False  # the supervisor's evasion, last tick
        self._infeasible_at = -math.inf  # when the early trigger last found no maneuver
        # the early trigger's choice: (time s, choice, seconds it took)
        self._ready: tuple[float, EvasionChoice, float] | None = None
        self._candidate_plans = CandidatePlans()  # kept while the robot stands on one stance
        self._prepared_feet: tuple[Footstep, Footstep] | None = None  # all planned on them
        self._monitor_separation = True
        self.static_map = StaticObjectMap(evasion.static_map)
        """The static objects mapped after they stopped the robot."""
        self.stats = LoopStats()
        initial = _initial_state(robot, feet)
        self._measurement = StateMeasurement(
            initial, control_period, walking.mpc.lip if walking is not None else None
        )
        """The state the generators plan from (predicted through a measurement fault)."""
        self._standing = StandingGenerator(feet, initial.com)
        self.perception_timeout = perception_timeout
        self._perception_fault = False
        self.planned_gait = planned
        """The scripted planned walk of the task (None: none)."""
        self._maneuver: _Maneuver | None = (
            _Maneuver(planned, PlannedGaitGenerator(planned), scripted=True)
            if planned is not None
            else None
        )
        self._maneuver_record: EvasionManeuver | None = None
        self._f_evasion = True
        self._zero = VelocityReference()
        self.walking = walking
        self._walk: EmergencyStop | None = None
        self._walk_generator: WalkingGenerator | None = None
        self._heading_hold: HeadingHold | None = None
        self._reference_limiter: ReferenceRateLimiter | None = None
        self._envelope_warned = False  # this walk warned of a reference outside the envelope
        self._adaptation = (
            FootstepAdaptation(walking.adaptation)
            if walking is not None and walking.adaptation is not None
            else None
        )
        self._done_goal: tuple[float, float] | None = None
        self._detour: Detour | None = None  # goal reaching's way around an obstacle
        # a wait near a blocked goal: (the goal, since when its route is not blocked s)
        self._waiting: tuple[tuple[float, float], float | None] | None = None
        # the last route: (goal, its keep-out discs and robot position (n + 1, 3) m, route)
        self._route_cache: tuple[tuple[float, float], FloatArray, Route | None] | None = None
        # a goal an obstacle holds, and where the robot stands instead
        self._stand: tuple[tuple[float, float], FloatArray] | None = None
        self._fall_requested = False  # the IS-MPC's fall condition was raised
        self._objects: tuple[UnexpectedObject, ...] = ()  # the unexpected objects of the tick
        self._evading: EvasionManeuver | None = None  # MPC-based evasion in progress
        self._last_walk_output: LocomotionOutput | None = None
        self.body = body or BodySettings()
        self.head = HeadTaskGenerator(self.body.head)
        self.manipulation = self.body.manipulation
        self._risk: FallRisk | None = None
        self._risk_filter = (
            FallRiskFilter(self.body.fall_risk) if self.body.fall_risk is not None else None
        )
        self._unsupported_filter = FallRiskFilter(self.body.fall_risk)
        self._balance_fault = False
        self._camera_fault = False
        self._force_sensing = robot if isinstance(robot, FootForceSensing) else None
        """The robot as a sole-force sensing one (None: it is not), checked once."""
        self._gait_phase = (
            GaitPhaseDetector(walking.gait_phase, weight=self._force_sensing.weight)
            if walking is not None
            and walking.gait_phase is not None
            and self._force_sensing is not None
            else None
        )
        self._force_fault = False

    @property
    def feet(self) -> tuple[Footstep, Footstep]:
        return self._standing.feet

    @property
    def heading(self) -> float:
        """The walking direction (rad, plan frame): the yaw of the most recently touched-down
        support foot of the last walking cycle (the standing feet's before the first)."""
        return self._walking_support()[-1].yaw

    def tick(self, t: float) -> LoopTick:
        """One control period at time ``t`` (s)."""
        state = self._measurement.read(t, self.robot)
        self._sense_feet(t)
        seen = self.perception.observe(t, self.robot.world_com[:2])
        fresh = self._perception_fresh(t, seen.time)
        self.tracker.update(t, seen.closest, seen.closest_position)
        if self.people is not None and math.isfinite(seen.time):
            self.people.update(seen.time, self.robot.world_com[:2], seen.objects)
        objects, d_uo = seen.objects, seen.d_uo
        if self.static_map.points:
            objects, d_uo = self.static_map.unexpected(seen.objects, NOTHING_SEEN)
        op = self.operator(t)
        f_uc, chain = op.f_uc, op.contact_chain
        sensed = self.robot.contact()
        if sensed is not None and sensed.f_uc:
            f_uc, chain = True, sensed.chain
        task = op.task
        if task is TaskKind.WALKING_GOAL and op.goal is not None and op.goal == self._done_goal:
            task = TaskKind.NONE  # the goal was reached: no task until a new one
        r_fall, r_fall_unsupported = self._fall_risk()
        if self._walk is not None and self._walk.fall_requested and self._risk is None:
            # the IS-MPC's recovery ladder found no plan for fall_after cycles (issue 14) and
            # no balance estimate says otherwise (the reduced model): r_fall = 1 puts the
            # supervisor in falling (the safe fall). With a balance estimate (the full body)
            # r_fall stays the estimate's: on the push sweeps the condition came in 35 of the
            # 117 pushes JVRC-1 recovered, and after the fall in 18 of its 27 falls.
            if not self._fall_requested:
                _log.warning("t = %.2f s: the IS-MPC has no balanced plan: safe fall", t)
            self._fall_requested = True
            r_fall = 1.0
        margin = self._separation_margin(t, state)
        arms = self.robot.arms()
        contact = (
            self.manipulation.sense(t, arms, r_fall_unsupported, state)
            if self.manipulation is not None and arms is not None
            else None
        )
        if self._walk is None and self._maneuver is None and self.evasion.safety is not None:
            self._prepare_choice(t)
        inputs = SafetyInputs(
            timestamp=t,
            d_uo=d_uo if fresh else None,
            r_fall=r_fall,
            l_battery=op.l_battery,
            f_cs=contact is not None and contact.f_cs,
            contact_surface=contact.surface if contact is not None else None,
            contact_established=contact is not None and contact.established,
            f_uc=f_uc,
            contact_chain=chain,
            task=task,
            operator_release=op.operator_release,
            f_evasion=self._f_evasion,
            d_uo_rate=self._tracked_d_uo_rate(t),
            approach_predicted=self._approach_predicted(t, state),
            objects=objects,
            robot_speed=(
                math.nan  # not measured: an input fault
                if self._measurement.faulty
                else math.hypot(*state.com_velocity.tolist())
            ),
            separation_margin=margin,
        )
        out = self.supervisor.tick(inputs)
        self._evasion_active = Behavior.EVASION in out.behaviors
        # the margin matters (next tick) while the robot walks or manipulates, and to release
        # a stop it caused
        stop = out.request(StopRequest)
        self._monitor_separation = out.state in _SEPARATION_MONITORED or (
            stop is not None and StopEvent.PROTECTIVE_SEPARATION in stop.events
        )
        self._objects = objects
        self._map_static(t, out, state, seen.objects)
        left, right = self.feet
        # the camera is read (rendered) only while visual tracking asks for the head
        view = self._camera_view(t) if out.request(HeadTarget) is not None else None
        centre, heading = self.robot.world_com[:2], mean_angle([left.yaw, right.yaw])
        try:
            head = self.head.step(t, out, view, centre, heading)
        except CoexistenceError as error:  # a bad image (e.g. a non-finite centroid)
            if not self._camera_fault:
                _log.warning("t = %.2f s: head camera image rejected: %s", t, error)
            self._camera_fault = True
            head = self.head.step(t, out, None, centre, heading)
        self.robot.set_head_target(head.point)
        body = self._body_command(t, out, task, arms, seen.objects)
        self.robot.command_body(body)
        started = self._behaviors(t, state, out)
        reference = self._zero
        if self._maneuver is not None:
            output = self._maneuver.generator.step(t, state, self._zero)
        elif self._walk is not None:
            output, reference = self._walk_step(t, state, out, op, task)
        else:
            if self._wants_walking(t, out, task, op):
                self._start_walking(t)
                output, reference = self._walk_step(t, state, out, op, task)
            else:
                output = self._standing.step(t, state, self._zero)
        self.robot.apply(output, t, self.dt)
        self._measurement.commanded(output)
        self._finish_maneuver(t)
        self._finish_walk()
        return LoopTick(
            t,
            state,
            output,
            out,
            seen.d_uo,
            self._f_evasion,
            started,
            reference,
            task,
            math.nan if r_fall is None else r_fall,
            self._risk,
            head,
            body,
            contact,
            margin,
        )

    def _perception_fresh(self, t: float, sample_time: float) -> bool:
        """Whether the perception sample taken at ``sample_time`` (s) is recent enough at
        ``t`` (s) for the supervisor: one older than ``perception_timeout`` (a perception
        dropout) makes d_uo missing, which the supervisor holds for its input timeout and then
        stops on (an input fault); logged once per dropout."""
        timeout = self.perception_timeout
        if timeout is None or t - sample_time <= timeout:
            if self._perception_fault:
                _log.info("t = %.2f s: perception samples again", t)
            self._perception_fault = False
            return True
        if not self._perception_fault:
            _log.warning(
                "t = %.2f s: no perception sample for %.2f s (timeout %.2f s): d_uo missing",
                t,
                t - sample_time,
                timeout,
            )
        self._perception_fault = True
        return False

    @property
    def foot_contact(self) -> FootContactState | None:
        """The feet detected on the ground from the sole forces (None: no force sensing)."""
        return self._gait_phase.state if self._gait_phase is not None else None

    def _sense_feet(self, t: float) -> None:
        """Fold the sole forces into the gait-phase detector; a bad reading (a sensor fault)
        keeps the last contact state (logged once per fault episode)."""
        detector = self._gait_phase
        if detector is None:
            return
        assert self._force_sensing is not None  # a detector exists only for such a robot
        try:
            detector.update(t, self._force_sensing.foot_forces())
        except CoexistenceError as error:
            if not self._force_fault:
                _log.warning("t = %.2f s: foot forces rejected, contacts held: %s", t, error)
            self._force_fault = True
            return
        self._force_fault = False

    # ------------------------------------------------------------------ chapter 6
    def _fall_risk(self) -> tuple[float | None, float]:
        """r_fall now (None: missing, a sensor fault), and r_fall as it would be without the
        hand contacts in place (the manipulation task generator keeps a contact while the
        latter is high); 0 without an estimator or a balance sample."""
        params, smoothing = self.body.fall_risk, self._risk_filter
        if params is None or smoothing is None:
            self._risk = None
            return 0.0, 0.0
        try:
            sample = self.robot.balance()
            if sample is None:
                self._risk = None
                return 0.0, 0.0
            risk = fall_risk(sample, params)
        except CoexistenceError as error:
            if not self._balance_fault:
                _log.warning("r_fall not estimated (missing for the supervisor): %s", error)
            self._balance_fault = True
            self._risk = None
            return None, 0.0
        self._balance_fault = False
        self._risk = risk
        r_fall = smoothing.update(self._risk, self.dt)
        if not len(sample.extra_contacts):
            self._unsupported_filter.reset()
            return r_fall, r_fall
        alone = dataclasses.replace(sample, extra_contacts=np.zeros((0, 2)))
        return r_fall, self._unsupported_filter.update(fall_risk(alone, params), self.dt)

    def _hazards(self, objects: tuple[UnexpectedObject, ...]) -> FloatArray:
        """Centres (n, 2) (m, world) of the perceived objects' discs of :data:`HAZARD_RADIUS`:
        a person's is their centre, which perception reports as their position
        (``sim/perception.py``); an inanimate object's touches its closest point from
        behind."""
        robot = self.robot.world_com[:2]
        out = []
        for o in objects:
            p = np.array(o.position[:2], dtype=float)
            if not o.static:
                out.append(p)
                continue
            d = p - robot
            n = float(np.linalg.norm(d))
            out.append(p + HAZARD_RADIUS * d / n if n > 1e-9 else p)
        return np.array(out, dtype=float).reshape(-1, 2)

    def _camera_view(self, t: float) -> CameraView | None:
        """The head camera's latest view; None (no image) when it cannot be read."""
        try:
            view = self.robot.camera_view(t)
        except CoexistenceError as error:
            if not self._camera_fault:
                _log.warning("t = %.2f s: head camera unavailable, no image: %s", t, error)
            self._camera_fault = True
            return None
        self._camera_fault = False
        return view

    def _body_command(
        self,
        t: float,
        out: SupervisorOutput,
        task: TaskKind,
        arms: ArmSensing | None,
        objects: tuple[UnexpectedObject, ...],
    ) -> BodyCommand:
        """The non-locomotion commands of the period (fallback order of the module docstring)."""
        if out.state is RobotState.FALLING:
            params = self.body.safe_fall
            if params is None or self._risk is None:
                return BodyCommand()
            if self.stats.fall_plan is None:
                hazards = self._hazards(objects)
                heading = mean_angle([f.yaw for f in self._walking_support()])
                self.stats.fall_plan = plan_fall(
                    self._risk, hazards, params, radii=HAZARD_RADIUS, heading=heading
                )
                self.stats.fall_plan_time = t
                _log.warning("t = %.2f s: safe fall, %s", t, self.stats.fall_plan)
            return BodyCommand(safe_fall=self.stats.fall_plan)
        hands: tuple[HandSetPoint, ...] = ()
        if self.manipulation is not None and arms is not None:
            hands = self.manipulation.step(t, self.dt, out, task, arms)
        stop = out.request(StopRequest)
        if stop is None:
            return BodyCommand(hands=hands)
        return BodyCommand(
            hands=hands, stop_action=stop.action, compliant_chain=stop.compliant_chain
        )

    # ------------------------------------------------------------------ walking
    def _wants_walking(
        self, t: float, out: SupervisorOutput, task: TaskKind, op: OperatorInputs
    ) -> bool:
        return (
            self.walking is not None
            and out.state is RobotState.LOCOMOTION
            and Behavior.EVASION not in out.behaviors
            and (
                (
                    task is TaskKind.WALKING_GOAL
                    and op.goal is not None
                    and not self._still_waiting(t, op.goal, out.d_stop)
                )
                or (task is TaskKind.REFERENCE_VELOCITY and op.velocity is not None)
            )
        )

    def _route(self, t: float, goal: tuple[float, float], d_stop: float) -> Route | None:
        """Goal reaching's route to ``goal`` (m, world) at time ``t`` (s) around the people
        standing in the way (:mod:`.route`), as the person tracks estimate them (without
        tracking, as perception reports them); None: nobody to plan around (or routes off, or
        no route at all: the local law then acts alone)."""
        assert self.walking is not None
        params = self.walking.route
        if params is None:
            return None
        com = np.array(self.robot.world_com[:2], dtype=float)
        stand = self._standing_point(goal, com)
        if stand is not None:  # a known obstacle holds the goal: where the robot can stand
            goal = (float(stand[0]), float(stand[1]))
        discs = (
            keep_outs(self._objects, com, d_stop, params)
            if self.people is None
            else tracked_keep_outs(self.people.estimates(t), d_stop, params)
        )
        if not discs:
            return None if stand is None else Route(stand[None, :].copy(), stand, blocked=True)
        # a goal within the outer half of a keep-out margin is reached, not blocked: the
        # discs lose half their margin for this plan (the noise would otherwise toggle the
        # goal between blocked and free); a robot waiting at the goal needs it within the
        # outer quarter to walk on (a hysteresis of a quarter margin, 2.5 cm)
        depth = max(d.radius - math.dist(d.centre, goal) for d in discs)
        reach = (0.25 if self._waiting is not None else 0.5) * params.margin
        if 0.0 < depth <= reach:
            discs = tuple(KeepOut(d.centre, d.radius - 0.5 * params.margin) for d in discs)
        # (x, y, radius) per disc, and the robot's position: a route planned within
        # _REPLAN of both is still good (perception noise moves the centres every sample)
        layout = np.array([[d.centre[0], d.centre[1], d.radius] for d in discs] + [[*com, 0.0]])
        cached = self._route_cache
        if (
            cached is not None
            and cached[0] == goal
            and cached[1].shape == layout.shape
            and float(np.max(np.abs(cached[1] - layout))) < _REPLAN
        ):
            return cached[2]
        route = plan_route(com, goal, discs, sides=params.sides)
        if route is not None and stand is not None:
            route = Route(route.waypoints, route.target, blocked=True)
        self._route_cache = (goal, layout, route)
        return route

    def _standing_point(self, goal: tuple[float, float], com: FloatArray) -> FloatArray | None:
        """Where the robot stands instead of a ``goal`` (m, world) that an obstacle holds
        (one of the map, one mapped after it held E1, or the perceived closest point of an
        inanimate unmapped one), within footstep adaptation's clearance of the footstep
        centres plus a step width of the CoM (:func:`.route.standing_point`, searched back
        towards ``com``; kept for the goal once found: the obstacles do not move); None: the
        goal is clear."""
        assert self.walking is not None
        if self._stand is not None and self._stand[0] == goal:
            return self._stand[1]
        shapes = [*self.walking.map_obstacles, *self.static_map.shapes]
        shapes += [
            Disc(np.array(o.position[:2]), self.walking.obstacle_radius)
            for o in self._objects
            if o.static
        ]
        if not shapes or self._adaptation is None:
            return None
        clearance = self._adaptation.parameters.boundary_offset + self.step_width
        point = standing_point(goal, com, shapes, clearance)
        if point is not None:
            self._stand = (goal, point)
        return point

    def _wait(self, t: float, goal: tuple[float, float], route: Route) -> None:
        """Stop near the free point nearest to a goal a standing person (or an obstacle)
        blocks, and wait."""
        if self._waiting is None or self._waiting[0] != goal:
            self.stats.goals_blocked.append(t)
            _log.info(
                "t = %.2f s: goal (%.2f, %.2f) m blocked by a person standing there or a "
                "known obstacle: waiting near the free point %.2f m from it",
                t, goal[0], goal[1], float(np.hypot(*(route.target - np.asarray(goal)))),
            )  # fmt: skip
        self._waiting = (goal, None)
        self.stats.waiting = True

    def _still_waiting(self, t: float, goal: tuple[float, float], d_stop: float) -> bool:
        """Whether the robot waits at a blocked ``goal`` (s, m): it does until its route has
        not been blocked for :data:`_FREE_TIME` (a person's perceived centre moves by the
        noise, and with it the free point and, for a sample, whether the goal is blocked)."""
        if self._waiting is None:
            return False
        waited, since = self._waiting
        if waited == goal:
            route = self._route(t, goal, d_stop)
            if route is not None and route.blocked:
                self._waiting = (goal, None)
                return True
            if since is None:
                self._waiting = (goal, t)
                return True
            if t - since < _FREE_TIME:
                return True
            _log.info("t = %.2f s: goal (%.2f, %.2f) m no longer blocked: walking on",
                      t, goal[0], goal[1])  # fmt: skip
        self._waiting = None
        self.stats.waiting = False
        return False

    def _start_walking(self, t: float) -> None:
        assert self.walking is not None
        left, right = self.feet
        mpc = IsMpc(
            self.walking.mpc,
            initial_swing=left,
            initial_support=right,
            start_time=t,
            solver=self.walking.solver,
        )
        self._walk = EmergencyStop(mpc, self.walking.stop)
        every = self.walking.replan_every
        self._walk_generator = (
            self._walk
            if every == 1
            else MultiRateGenerator(self._walk, every=every, delta=self.walking.mpc.delta)
        )
        hold = self.walking.heading_hold
        self._heading_hold = (
            HeadingHold(hold, heading=mean_angle([left.yaw, right.yaw]) + self.robot.plan_frame.yaw)
            if hold is not None
            else None
        )
        limits = self.walking.reference_limits
        self._reference_limiter = ReferenceRateLimiter(limits) if limits is not None else None
        self._envelope_warned = False
        self.stats.walks += 1
        self.stats.walk_generators.append(self._walk)

    def _scaled_towards_nearest(
        self, reference: VelocityReference, factor: float, heading: float
    ) -> VelocityReference:
        """Velocity scaling (sec. 6.3) of the walk. While the nearest moving object
        (:func:`~coexistence.safety.nearest_moving`, the one the scale factor is computed from
        unless ``scale_static_objects``) closes in on the robot faster than
        :data:`_CLOSING_SPEED`, or when it is not located, the whole reference is scaled (the
        thesis's law). Otherwise (a person standing, or walking away) only the component of
        (v_x, v_y) towards it, when the robot approaches it, is scaled; the passing and
        receding components and omega are not, as ISO/TS 15066's protective separation
        counts the robot's speed in the direction of the person. So a robot detouring around
        a person who stands in its way walks on at its speed instead of creeping towards an
        E1 stop that nothing would release (docs/chapter6.md). ``heading``: the feet's yaw in
        the plan frame (rad)."""
        if factor >= 1.0:
            return reference
        nearest = nearest_moving(self._objects)
        if nearest is None:
            return reference.scaled(factor)
        com = self.robot.world_com
        dx, dy = nearest.position[0] - com[0], nearest.position[1] - com[1]
        norm = math.hypot(dx, dy)
        closing = -(nearest.velocity[0] * dx + nearest.velocity[1] * dy) / norm if norm else 0.0
        if not norm > 0.0 or closing > _CLOSING_SPEED:
            return reference.scaled(factor)
        yaw = heading + self.robot.plan_frame.yaw  # the robot frame in the world
        c, s = math.cos(yaw), math.sin(yaw)
        bx, by = (c * dx + s * dy) / norm, (c * dy - s * dx) / norm  # robot frame, unit
        approach = reference.vx * bx + reference.vy * by
        if approach <= 0.0:
            return reference
        cut = (1.0 - factor) * approach
        return VelocityReference(reference.vx - cut * bx, reference.vy - cut * by, reference.omega)

    def _within_envelope(self, t: float, reference: VelocityReference) -> VelocityReference:
        """``reference`` scaled into ``WalkingSettings.walk_envelope`` (its direction kept)
        when it lies outside; warns once per walk."""
        assert self.walking is not None
        envelope = self.walking.walk_envelope
        if envelope is None:
            return reference
        factor = envelope.factor(reference.vx, reference.vy, reference.omega)
        if factor == 1.0:
            return reference
        if not self._envelope_warned:
            self._envelope_warned = True
            _log.warning(
                "t = %.2f s: reference (%.3g m/s, %.3g m/s, %.3g rad/s) is %.3g times the "
                "body's walking envelope (%s): scaled into it",
                t, reference.vx, reference.vy, reference.omega, 1.0 / factor,
                envelope.describe(),
            )  # fmt: skip
        return reference.scaled(factor)

    def _walk_step(
        self, t: float, state: LipState, out: SupervisorOutput, op: OperatorInputs, task: TaskKind
    ) -> tuple[LocomotionOutput, VelocityReference]:
        """One IS-MPC cycle of the walking task; requests the stop when it must end."""
        assert self._walk is not None and self.walking is not None
        walk = self._walk
        heading = mean_angle([f.yaw for f in self._walking_support()])
        reference = self._zero
        evading = self._evading
        must_stop = (
            out.request(StopRequest) is not None
            or out.state is not RobotState.LOCOMOTION
            or (evading is None and not self._wants_walking(t, out, task, op))
            or (
                evading is not None
                and (
                    Behavior.EVASION not in out.behaviors
                    or t >= evading.start_time + evading.unicycle_duration
                )
            )
        )
        costs: tuple[OrientationCost, ...] = ()
        planes: tuple[FootstepHalfPlane, ...] = ()
        request = out.request(FootstepAdaptationRequest)
        world: list[Shape] = list(self.walking.map_obstacles)
        world += self.static_map.shapes
        if request is not None:
            world += [
                Disc(np.array(o.position[:2]), self.walking.obstacle_radius)
                for o in request.obstacles
            ]
        # the walk is planned in the plan frame (the CoM, the feet, the goal-reaching law):
        # the world's shapes and points go into it (the identity on the reduced model; the
        # footstep drift on the full body, 0.12 m after a 3 m walk of crossing_fullbody)
        frame = self.robot.plan_frame
        shapes = world if frame == _WORLD else [shape.moved(frame.to_plan) for shape in world]
        hooks = None
        if self._adaptation is not None and shapes:
            hooks = self._adaptation.hooks_for(walk.mpc, t, state.com, heading, shapes)
            costs, planes = hooks.orientation_costs, hooks.half_planes
        if evading is not None:
            if not must_stop:
                reference = evading.velocity_reference(t)  # (v, omega) of eq. 5.4-5.5
        elif not must_stop and task is TaskKind.WALKING_GOAL and op.goal is not None:
            route = self._route(t, op.goal, out.d_stop)
            target = frame.to_plan(op.goal if route is None else route.target)
            blocked = route is not None and route.blocked
            # a blocked goal's free point lies on the edge of a person's keep-out disc, where
            # velocity scaling slows the last approach to a crawl: within slow_distance of it
            # the robot is there
            if (
                math.dist(state.com[:2], target) < self.walking.goal.slow_distance
                if blocked
                else goal_reached(state.com, target, self.walking.goal)
            ):
                if blocked:
                    assert route is not None
                    self._wait(t, op.goal, route)
                else:
                    self._done_goal = op.goal
                    self.stats.goals_reached.append(t)
                must_stop = True
            else:
                towards = (
                    target
                    if route is None
                    else frame.to_plan(route.lookahead(self.robot.world_com, _LOOKAHEAD))
                )
                self._detour = (
                    detour_direction(
                        state.com,
                        towards,
                        hooks.terms,
                        shapes,
                        self._adaptation.parameters.boundary_offset + self.step_width,
                        previous=self._detour,
                        farther=self._farther_objects(frame),
                    )
                    if hooks is not None and self._adaptation is not None
                    else None
                )
                if self._detour is not None and hooks is not None:  # one side for both laws
                    hooks = hooks.passing(self._detour.obstacle_point, self._detour.turn)
                    costs = hooks.orientation_costs
                aim = None  # the goal's bearing
                if self._detour is not None:
                    aim = self._detour.direction
                elif route is not None:
                    aim = _bearing(state.com, towards)
                reference = self._within_envelope(
                    t, goal_reference(state.com, heading, target, self.walking.goal, direction=aim)
                )
        elif not must_stop and op.velocity is not None:
            limiter = self._reference_limiter
            command = self._within_envelope(t, op.velocity)
            reference = command if limiter is None else limiter.limit(command, self.dt)
        if must_stop:
            walk.request_stop(t)
            reference = self._zero
        reference = self._scaled_towards_nearest(reference, out.scale_factor, heading)
        hold = self._heading_hold
        if (
            hold is not None
            and not must_stop
            and evading is None
            and task is TaskKind.REFERENCE_VELOCITY
        ):
            reference = hold.correct(
                reference,
                plan_heading=heading,
                frame_yaw=self.robot.plan_frame.yaw,
                dt=self.dt,
            )
        assert self._walk_generator is not None
        if self._gait_phase is not None:
            assert self._force_sensing is not None  # a detector exists only for such a robot
            walk.sense_contact(self._gait_phase.state.down, self._force_sensing.standing_feet)
        output = self._walk_generator.step(
            t, state, reference, orientation_costs=costs, half_planes=planes
        )
        solution = walk.mpc.last_solution
        if hooks is not None and hooks.terms and output.status is SolveStatus.OK and solution:
            margin = min(t.margin(f.position) for t in hooks.terms for f in solution.footsteps)
            self.stats.min_half_plane_margin = min(self.stats.min_half_plane_margin, margin)
        self._last_walk_output = output
        return output, reference

    def _farther_objects(self, frame: PlanFrame) -> tuple[Shape, ...]:
        """The unexpected objects perceived beyond footstep adaptation's range (discs of
        ``obstacle_radius`` at their closest points, in the plan ``frame``): goal reaching's
        detour avoids the gaps they close
        (:func:`~coexistence.framework.goal.detour_direction`)."""
        assert self.walking is not None and self._adaptation is not None
        reach = self._adaptation.parameters.activation_distance
        radius = self.walking.obstacle_radius
        com = self.robot.world_com
        return tuple(
            Disc(frame.to_plan(np.array(o.position[:2], dtype=float)), radius)
            for o in self._objects
            if math.hypot(o.position[0] - com[0], o.position[1] - com[1]) > reach
        )

    def _walking_support(self) -> tuple[Footstep, ...]:
        """The support feet of the last walking cycle (the standing feet before the first)."""
        last = self._last_walk_output
        return last.phase.support if last is not None else self.feet

    def _finish_walk(self) -> None:
        """Once the emergency stop reports static balance, stand on its final feet."""
        if self._walk is None or self._walk.report is None:
            return
        report = self._walk.report
        self.stats.stops.append(report)
        feet = report.final_support
        left = next(f for f in feet if f.side is Side.LEFT)
        right = next(f for f in feet if f.side is Side.RIGHT)
        self._standing = StandingGenerator(
            (left, right), self._measurement.after_period(self.robot).com
        )
        self._walk = None
        self._walk_generator = None
        self._heading_hold = None
        self._last_walk_output = None
        self._evading = None

    def _separation_margin(self, t: float, state: LipState) -> float | None:
        """min over the tracked moving objects of clearance - S_p now (m), with the robot's
        world velocity (``WalkingSettings.protective``); None: not monitored or none."""
        walking, people = self.walking, self.people
        if walking is None or walking.protective is None or people is None:
            return None
        if not self._monitor_separation:  # standing idle or stopped for another reason
            return None
        moving = [e for e in people.estimates(t) if not e.static]
        if not moving:
            return None
        yaw = self.robot.plan_frame.yaw
        c, s = math.cos(yaw), math.sin(yaw)
        vx, vy = (float(v) for v in state.com_velocity)
        velocity = np.array([[c * vx - s * vy, s * vx + c * vy]])
        now = forecast(
            np.array([t]),
            np.asarray(self.robot.world_com[:2], dtype=float)[None],
            velocity,
            np.array([True]),
            moving,
            walking.protective,
        )
        return float(np.min(now.clearance[0] - now.protective[0]))

    def _map_static(
        self,
        t: float,
        out: SupervisorOutput,
        state: LipState,
        seen: tuple[UnexpectedObject, ...],
    ) -> None:
        """Map the static objects holding an E1 stop of a robot at standstill: the ones
        perception marks ``static`` at once; with ``map_unclassified``, the others once their
        tracks stood still."""
        stop = out.request(StopRequest)
        if stop is None or StopEvent.E1 not in stop.events:
            return
        still = float(np.linalg.norm(state.com_velocity)) < _STILL_SPEED
        added = self.static_map.update_inanimate(seen, stopped_by_e1=still, d_stop=out.d_stop)
        if self.people is not None and self.static_map.params.map_unclassified:
            added += self.static_map.update(
                t,
                self.people.estimates(t),
                np.asarray(self.robot.world_com[:2], dtype=float),
                stopped_by_e1=still,
                d_stop=out.d_stop,
            )
        if added:
            _log.info("t = %.2f s: %d static object(s) mapped", t, added)

    # ------------------------------------------------------------------ behaviors
    def _behaviors(self, t: float, state: LipState, out: SupervisorOutput) -> bool:
        if out.state is RobotState.FALLING:
            return False
        if self._maneuver is not None:
            release = Behavior.EVASION not in out.behaviors and not self._maneuver.scripted
            if (out.request(StopRequest) is not None or release) and not self._maneuver.stopping:
                gait = self._maneuver.gait.stopped_at(t, state, self.step_width)
                self._maneuver = _Maneuver(gait, PlannedGaitGenerator(gait), stopping=True)
            elif not self._maneuver.stopping and self._maneuver_record is not None:
                self._f_evasion = self._still_feasible(t, self._maneuver_record)
            return False
        if self._evading is not None and self._maneuver_record is not None:
            self._f_evasion = self._still_feasible(t, self._maneuver_record)
            return False
        request = out.request(EvasionRequest)
        if request is None or self._walk is not None:
            self._f_evasion = True
            return False
        track = self.tracker.track
        if track is None or len(track) < 2:
            return False
        return self._plan(t, state, track)

    def _still_feasible(self, t: float, maneuver: EvasionManeuver) -> bool:
        """f_evasion of a maneuver in progress: its remainder against the map and, with
        ``EvasionSettings.safety``, against the protective separation (an early stop)."""
        report = check_feasibility(
            maneuver, self.evasion.map_obstacles, clearance=self.evasion.clearance, t=t
        )
        if not report.f_evasion:
            return False
        safety = self.evasion.safety
        if safety is None or self.people is None:
            return True
        sample = self.people.last_sample
        if sample == self._rechecked_at:
            return self._f_evasion  # no new perception sample: the estimates are unchanged
        self._rechecked_at = sample
        ahead = recheck(maneuver, t, self.people.estimates(t), safety, self.evasion.path)
        if not ahead.keeps_protective_separation:
            if self._f_evasion:
                self.stats.early_stops.append(t)
                _log.info(
                    "t = %.2f s: evasion stopped early, S_p margin %.3f m",
                    t,
                    ahead.protective_margin,
                )
            return False
        return True

    def _tracked_d_uo_rate(self, t: float) -> float | None:
        """``SafetyInputs.d_uo_rate`` from the tracks (None without tracking or with nothing
        tracked: the supervisor differentiates d_uo, the thesis's rule): for the tracked
        object nearest the robot (the one d_uo measures), the rate its own motion gives d_uo,
        -(v_mean . u) with v_mean its least-squares velocity over the last second and u the
        unit vector from it to the robot, moved :data:`_APPROACH_SIGMAS` standard deviations
        towards 0 (0 before 3 samples): an approach the samples show, not noise, and not the
        robot's own motion. The supervisor's 0.1 s finite difference of d_uo spreads by about
        0.14 m/s with 1 cm of perception noise, and d_uo also falls while the robot itself
        settles at the end of a walk: next to people standing within d_evasion it fired the
        evasion of an idle robot in 96 of the 120 ``standing_people`` runs, which walked some
        of them into another person's stop area (docs/evasion.md)."""
        if self.people is None:
            return None
        xy = np.asarray(self.robot.world_com[:2], dtype=float)
        nearest, clearance = None, math.inf
        for e in self.people.estimates(t):
            gap = math.hypot(*(e.position - xy)) - e.contact_radius
            if gap < clearance:
                nearest, clearance = e, gap
        if nearest is None:
            return None
        away = xy - nearest.position
        norm = math.hypot(*away)
        sigma = nearest.mean_velocity_std
        if not (norm > 0.0 and math.isfinite(sigma)):
            return 0.0
        closing = float(nearest.mean_velocity @ away) / norm
        shown = max(abs(closing) - _APPROACH_SIGMAS * sigma, 0.0)
        return -math.copysign(shown, closing)

    def _approach_predicted(self, t: float, state: LipState) -> bool:
        """``SafetyInputs.approach_predicted``, the early trigger (``EvasionSafety.
        trigger_clearance``). While an evasion maneuver walks: True (it is not cut short by
        the prediction, which its steps and sway would make flicker; the recheck of S_p
        still stops it). Otherwise, once per perception sample: a person predicted within
        the trigger clearance of the robot standing where its CoM is (plus the hysteresis
        while the evasion is active), and, unless a stop or a scripted walk is under way, a
        maneuver feasible against the map and S_p (kept for :meth:`_choose` in the same
        tick; after none was, or the planner refused, chosen again ``trigger_retry``
        later). Walking a task, it is not read: False."""
        safety = self.evasion.safety
        if safety is None or safety.trigger_clearance is None or self.people is None:
            return False
        maneuver, unicycle = self._maneuver, self._evading
        if (unicycle is not None and t < unicycle.start_time + unicycle.unicycle_duration) or (
            maneuver is not None and not maneuver.stopping and not maneuver.scripted
        ):
            self._predicted_at = None  # evaluated afresh once the maneuver ends
            return True
        stopping = maneuver is not None  # a maneuver stopping, or a scripted walk
        if self._walk is not None:
            return False
        sample = self.people.last_sample
        if sample == self._predicted_at:
            return self._predicted
        self._predicted_at = sample
        people = self.people.estimates(t)
        xy = np.asarray(self.robot.world_com[:2], dtype=float)
        standing = standing_forecast(t, xy, people, safety)
        predicted = predicts_approach(standing, people, safety, active=self._evasion_active)
        if predicted and not stopping:
            if t < self._infeasible_at + safety.trigger_retry:
                self._predicted = False
                return False
            clock = time.perf_counter()
            try:
                choice = self._choice(t, state)
            except CoexistenceError as error:  # no plan: no early start (the thesis trigger)
                _log.warning("t = %.2f s: no early evasion planned: %s", t, error)
                self._infeasible_at = t
                self._predicted = False
                return False
            self._ready = (t, choice, time.perf_counter() - clock)
            predicted = choice.maneuver is not None and (
                check_feasibility(
                    choice.maneuver, self.evasion.map_obstacles, clearance=self.evasion.clearance
                ).f_evasion
            )
            if not predicted:
                self._infeasible_at = t
        self._predicted = predicted
        return predicted

    def _stance_pose(self) -> FloatArray:
        """The standing feet's midpoint and mean yaw (x, y, theta) (m, rad, world), (3,)."""
        left, right = self.feet
        return np.array(
            [*(0.5 * (left.position + right.position)), mean_angle([left.yaw, right.yaw])]
        )

    def _prepare_choice(self, t: float) -> None:
        """While the robot stands with a person tracked, plan :data:`CANDIDATES_PER_TICK` of
        the predicted choice's candidate maneuvers per tick for this stance
        (:func:`prepare_candidates`), so that no choice (the early trigger's or the thesis
        trigger's) plans all of them in one control period (33 plans, about 24 ms of CPU)."""
        assert self.evasion.safety is not None
        if self.people is None:
            return
        feet = self.feet
        if feet is self._prepared_feet:
            return
        people = self.people.estimates(t)
        if not people:
            return
        try:
            done = prepare_candidates(
                self._candidate_plans,
                people[0],
                t=t,
                robot_pose=self._stance_pose(),
                strategy=self.evasion.strategy,
                params=self.evasion.params,
                safety=self.evasion.safety,
                path=self.evasion.path,
                budget=CANDIDATES_PER_TICK,
            )
        except CoexistenceError as error:  # the choice plans them itself (and meets it)
            _log.warning("t = %.2f s: no evasion candidates planned ahead: %s", t, error)
            done = True
        if done:
            self._prepared_feet = feet

    def _choice(self, t: float, state: LipState) -> EvasionChoice:
        """The predicted choice at ``t`` (s) (:func:`choose_maneuver`)."""
        assert self.evasion.safety is not None and self.people is not None
        return choose_maneuver(
            self.people.estimates(t),
            t=t,
            robot_pose=self._stance_pose(),
            robot_xy=np.asarray(self.robot.world_com[:2], dtype=float),
            robot_velocity=np.asarray(state.com_velocity, dtype=float),
            strategy=self.evasion.strategy,
            params=self.evasion.params,
            safety=self.evasion.safety,
            path=self.evasion.path,
            plans=self._candidate_plans,
        )

    def _choose(self, t: float, state: LipState) -> EvasionManeuver | None:
        """The maneuver of the predicted closest approach (None: infeasible); the early
        trigger's choice when it was made in this tick."""
        ready = self._ready
        choice = ready[1] if ready is not None and ready[0] == t else self._choice(t, state)
        self._ready = None
        self.stats.choices.append((t, choice))
        if choice.outcome is not ChoiceOutcome.THESIS:
            _log.info("t = %.2f s: evasion %s", t, choice.outcome.value)
        return choice.maneuver

    def _plan(self, t: float, state: LipState, track: Track) -> bool:
        pose = self._stance_pose()
        ready = self._ready
        # a choice the early trigger made in this tick counts in the response time
        clock = time.perf_counter() - (ready[2] if ready is not None and ready[0] == t else 0.0)
        try:
            if self.evasion.safety is not None:
                chosen = self._choose(t, state)
                if chosen is None:
                    self.stats.maneuvers += 1
                    self.stats.infeasible += 1
                    self.stats.response_times.append(time.perf_counter() - clock)
                    self._f_evasion = False
                    return False
                maneuver = dataclasses.replace(chosen, planning_time=time.perf_counter() - clock)
            else:
                maneuver = plan_evasion(
                    track,
                    pose,
                    strategy=self.evasion.strategy,
                    params=self.evasion.params,
                    start_time=t,
                )
        except CoexistenceError as error:
            _log.warning("evasion not planned at t = %.2f s: %s", t, error)
            self._f_evasion = False
            return False
        report = check_feasibility(
            maneuver, self.evasion.map_obstacles, clearance=self.evasion.clearance
        )
        self.stats.maneuvers += 1
        self.stats.response_times.append(maneuver.planning_time)
        if not report.f_evasion:
            self.stats.infeasible += 1
            _log.info("evasion infeasible at t = %.2f s: %s", t, report.message)
            self._f_evasion = False
            return False
        self._maneuver_record = maneuver
        self.stats.executed.append(maneuver)
        if self.evasion.path == "mpc" and self.walking is not None:
            self._evading = maneuver
            self._start_walking(t)
            return True
        gait = PlannedGait(
            maneuver.plan, maneuver.zmp, maneuver.com, self.evasion.params.foot, swing_height=0.02
        )
        self._maneuver = _Maneuver(
            gait, PlannedGaitGenerator(gait), planning_time=maneuver.planning_time
        )
        return True

    def _finish_maneuver(self, t: float) -> None:
        """A maneuver ends once its CoM is at rest over the final stance."""
        if self._maneuver is None:
            return
        gait = self._maneuver.gait
        settle = 4.0 / gait.com.eta
        if t + self.dt < gait.plan.end_time + settle:
            return
        plan = gait.plan
        last, before = plan.foot(plan.n_steps), plan.foot(plan.n_steps - 1)
        feet = (last, before) if last.side.value > 0 else (before, last)
        self._standing = StandingGenerator(feet, self._measurement.after_period(self.robot).com)
        self._maneuver = None


def _bearing(origin: ArrayLike, point: ArrayLike) -> float:
    """The direction (rad) from ``origin`` to ``point`` (m, (2,) or longer)."""
    o, p = np.asarray(origin, dtype=float), np.asarray(point, dtype=float)
    return math.atan2(p[1] - o[1], p[0] - o[0])
