"""The typed form of a scenario file: one frozen dataclass per table and :class:`Scenario`
for the whole file (schema in :mod:`coexistence.sim.scenario`, which loads and validates
files into these values)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Literal

from coexistence.control.stop_actions import A2_STIFFNESS, check_a2_stiffness
from coexistence.errors import ParameterError, ScenarioError, UnknownChoiceError
from coexistence.plants.disturbances import Push
from coexistence.robots import get_robot, robot_names
from coexistence.safety.config import SupervisorConfig
from coexistence.safety.thresholds import Thresholds
from coexistence.sim.commands import CommandSchedule, VelocityCommand
from coexistence.sim.estimation_section import EstimationSection
from coexistence.sim.expectations import Expectation
from coexistence.sim.perception import PerceptionSection
from coexistence.sim.run_kind import RunKind, check_tables, run_kind
from coexistence.sim.schema import NOT_IN_FILE
from coexistence.sim.sensor_faults import SensorFaultSpec
from coexistence.sim.world_spec import HumanSpec, ObstacleSpec


def _expect(key: str, ok: bool, expected: str, value: object) -> None:
    """Raise :class:`ParameterError` "key: expected ..., got value" unless ``ok`` (the loader
    re-raises it as a ScenarioError naming the file and the table)."""
    if not ok:
        raise ParameterError(f"{key}: expected {expected}, got {value!r}")


#: The shortest control period a scenario may ask for (s): 10 kHz (a run of 1e-9 s periods
#: would tick 3e8 times in 0.3 s of simulated time)
MIN_CONTROL_PERIOD = 1e-4


@dataclass(frozen=True)
class ScenarioSection:
    """``[scenario]``: what runs, on which robot and model, for how long."""

    name: str
    robot: str
    duration: float
    description: str = ""
    model: Literal["lipm", "fullbody"] = "lipm"
    control_period: float = 0.01
    kind: Literal["pursuit_evasion", "framework", "walk", "planned_walk"] | None = None
    """The run kind (:mod:`coexistence.sim.run_kind`); derived from the tables when absent,
    and when given it must agree with them."""

    def __post_init__(self) -> None:
        if self.robot not in robot_names():
            raise UnknownChoiceError("robot", self.robot, robot_names())
        if self.duration <= 0.0:
            raise ParameterError(f"duration must be > 0 s, got {self.duration}")
        if not MIN_CONTROL_PERIOD <= self.control_period <= self.duration:
            raise ParameterError(
                f"control_period must be in [{MIN_CONTROL_PERIOD}, duration] s (at most a "
                f"10 kHz loop), got {self.control_period}"
            )


@dataclass(frozen=True)
class GaitSection:
    """``[gait]``: which locomotion task generator."""

    generator: Literal["zmp_plan", "ismpc"]


@dataclass(frozen=True)
class IsMpcSection:
    """``[ismpc]``: the IS-MPC (thesis sec. 3.3) and changes to the robot's parameter set.

    ``parameter_set`` defaults to the robot's ("nao" for nao, "hrp4" for jvrc1). Every other
    key, when present, overrides the set's value (SI units): ``horizon`` T_h (s), ``k_x``,
    ``k_y`` (velocity weights of eq. 3.12), ``single_support``/``double_support`` (s),
    ``initial_double_support`` (s), ``theta_max`` (rad). ``start_time`` (s) is when the gait
    clock (and the run) starts, the robot at rest at the origin facing +x: it sets the gait
    phase at a given time. ``divergence_distance`` (m) ends the run once the CoM is that far
    from the support feet. ``replan_every`` (full body): replan every this many control
    periods, the plan played back in between (default the robot's
    ``FullBodyConstants.replan_every``: NAO 1, JVRC-1 5).
    """

    parameter_set: Literal["nao", "hrp4"] | None = None
    formulation: Literal["two_stage", "single_stage", "standard"] = "two_stage"
    tail: Literal["periodic", "truncated", "anticipative"] = "periodic"
    horizon: float | None = None
    k_x: float | None = None
    k_y: float | None = None
    single_support: float | None = None
    double_support: float | None = None
    initial_double_support: float | None = None
    theta_max: float | None = None
    divergence_distance: float = 0.25
    start_time: float = 0.0
    replan_every: int | None = None

    def __post_init__(self) -> None:
        _expect("replan_every", self.replan_every is None or self.replan_every >= 1,
                "a whole number of control periods >= 1", self.replan_every)  # fmt: skip
        _expect("divergence_distance", self.divergence_distance > 0.0, "a number > 0 m",
                self.divergence_distance)  # fmt: skip
        _expect("start_time", self.start_time >= 0.0, "a time >= 0 s", self.start_time)


@dataclass(frozen=True)
class ZmpPlanSection:
    """``[zmp_plan]``: a planned walk of constant step displacement (thesis sec. 3.2)."""

    steps: int
    step_length: float
    lateral_step: float = 0.0
    turn_per_step: float = 0.0
    first_support: Literal["left", "right"] = "right"
    start_time: float = 1.0
    single_support: float | None = None
    double_support: float | None = None
    swing_height: float | None = None

    def __post_init__(self) -> None:
        if self.steps < 1:
            raise ParameterError(f"steps must be >= 1, got {self.steps}")
        if self.start_time < 0.0:
            raise ParameterError(f"start_time must be >= 0 s, got {self.start_time}")
        for key in ("single_support", "double_support", "swing_height"):
            value = getattr(self, key)
            _expect(key, value is None or value > 0.0, "a number > 0 (s, m)", value)


@dataclass(frozen=True)
class EmergencyStopSection:
    """``[emergency_stop]``: an emergency stop of the IS-MPC walk (thesis sec. 5.3) requested
    at ``time`` (s): the references go to zero, the capture point (eq. 5.15) is monitored and
    the robot stops at once if it lies in the support polygon shrunk by ``sole_margin`` (m),
    else steps until it does. Static balance: CoM speed below ``velocity_tolerance`` (m/s) and
    CoM within ``position_tolerance`` (m) of the ZMP."""

    time: float
    velocity_tolerance: float = 1e-3
    position_tolerance: float = 1e-3
    sole_margin: float = 0.005

    def __post_init__(self) -> None:
        _expect("time", self.time >= 0.0, "a time >= 0 s", self.time)
        for key in ("velocity_tolerance", "position_tolerance"):
            _expect(key, getattr(self, key) > 0.0, "a number > 0", getattr(self, key))
        _expect("sole_margin", self.sole_margin >= 0.0, "a number >= 0 m", self.sole_margin)


@dataclass(frozen=True)
class SupervisorSection:
    """``[supervisor]``: the safety supervisor's extensions beyond the thesis (see
    :class:`~coexistence.safety.SupervisorConfig`): the release hysteresis (m), the
    velocity-scaling floor, the window of the d_uo rate estimate (s) and the approach rate that
    evasion needs (m/s), and whether velocity scaling acts on static obstacles
    (``scale_static_objects``, default false: on people and unclassified objects only); with
    1 cm perception noise at 30 Hz the defaults keep noise from toggling behaviors.
    ``protective_stop`` (default true): a walking robot stops when a tracked moving object
    comes closer than its protective separation S_p of ISO/TS 15066 (its estimated approach
    speed; the walking gait's stopping time), so that a contact finds it at standstill
    (``StopEvent.PROTECTIVE_SEPARATION``); false: the thesis, E1 at d_stop only. The
    thresholds of sec. 4.4 are the ``[thresholds]`` table
    (:class:`~coexistence.safety.Thresholds`). Either table runs the whole framework loop."""

    release_hysteresis: float = 0.05
    scale_floor: float = 0.0
    rate_window: float = 0.5
    approach_rate: float = 0.05
    scale_static_objects: bool = False
    protective_stop: bool = True

    def __post_init__(self) -> None:
        _expect("protective_stop", isinstance(self.protective_stop, bool), "true or false",
                self.protective_stop)  # fmt: skip
        _expect("scale_static_objects", isinstance(self.scale_static_objects, bool),
                "true or false", self.scale_static_objects)  # fmt: skip
        if self.release_hysteresis < 0.0 or self.approach_rate < 0.0:
            raise ParameterError("release_hysteresis (m) and approach_rate (m/s) must be >= 0")
        _expect("scale_floor", 0.0 <= self.scale_floor <= 1.0, "a fraction in [0, 1]",
                self.scale_floor)  # fmt: skip
        _expect("rate_window", self.rate_window > 0.0, "a number > 0 s", self.rate_window)

    def config(self, thresholds: Thresholds) -> SupervisorConfig:
        return SupervisorConfig(
            thresholds=thresholds,
            release_hysteresis=self.release_hysteresis,
            scale_floor=self.scale_floor,
            rate_window=self.rate_window,
            approach_rate=self.approach_rate,
            scale_static_objects=self.scale_static_objects,
        )


@dataclass(frozen=True)
class EvasionSection:
    """``[evasion]``: the evasion behavior (thesis sec. 5.1.1; defaults: NAO values of ch. 7.1).

    ``path = "planning"``: footsteps along the unicycle path, ZMP, bounded CoM (eq. 3.9);
    ``"mpc"``: the unicycle velocities (v, omega) as references to the IS-MPC; not given: the
    reduced model plans, the full body walks its ``FullBodyConstants.evasion_path`` (NAO
    planning, JVRC-1 the IS-MPC).

    ``speed`` |v_bar| (m/s), ``k`` (rad/s), ``step_size`` Delta (m), ``single_support`` /
    ``double_support`` (s; default the robot's evasion timing, ``RobotConstants.
    evasion_timing``: NAO 0.425 / 0.122 s of ch. 7.1, JVRC-1 0.7 / 0.3 s, whose full body
    fell on NAO's timing), ``straight_distance`` walked after the arc (m),
    ``initial_double_support`` (s), ``map_clearance`` kept by the soles from mapped obstacles
    (m).

    ``choice = "thesis"``: the n_obs rule against the closest person, checked against the map
    (sec. 5.1.1); ``"predicted"``: every person within d_track, their estimated velocities,
    the maneuver of the largest predicted clearance and the protective separation S_p of
    ISO/TS 15066 before and during the maneuver (docs/evasion.md, issue #15).

    ``trigger = "distance"``: the evasion starts when ``d_uo < d_evasion`` and falls (the
    thesis); ``"predicted"`` (needs ``choice = "predicted"``): also inside d_track, as soon
    as a person whose velocity is known is predicted, at constant velocity, to come within
    ``trigger_clearance`` (m, above d_stop) of the robot standing still, and a maneuver that
    keeps S_p exists; the evasion then holds until no approach is predicted either.
    """

    strategy: Literal["move_aside", "move_back"] = "move_aside"
    path: Literal["planning", "mpc"] | None = None
    choice: Literal["thesis", "predicted"] = "thesis"
    trigger: Literal["distance", "predicted"] = "distance"
    trigger_clearance: float = 0.5
    speed: float = 0.04
    k: float = 0.2
    step_size: float = 0.08
    single_support: float | None = None
    double_support: float | None = None
    straight_distance: float = 0.4
    initial_double_support: float = 0.3
    map_clearance: float = 0.02

    def __post_init__(self) -> None:
        for key, unit in (("speed", "m/s"), ("k", "rad/s"), ("step_size", "m"),
                          ("single_support", "s"), ("double_support", "s")):  # fmt: skip
            value = getattr(self, key)
            _expect(key, value is None or value > 0.0, f"a number > 0 ({unit})", value)
        for key in ("straight_distance", "initial_double_support", "map_clearance"):
            _expect(key, getattr(self, key) >= 0.0, "a number >= 0 (m, s)", getattr(self, key))
        _expect("trigger_clearance", self.trigger_clearance > 0.0, "a number > 0 (m)",
                self.trigger_clearance)  # fmt: skip
        _expect("trigger", self.trigger == "distance" or self.choice == "predicted",
                '"distance" with choice = "thesis" (the predicted trigger needs choice = '
                '"predicted")', self.trigger)  # fmt: skip


@dataclass(frozen=True)
class FootstepAdaptationSection:
    """``[footstep_adaptation]``: the obstacle terms of the IS-MPC (thesis sec. 5.2): k_obs of
    eq. 5.13, the safety distance lambda (m) of eq. 5.14 and the range (m) within which an
    obstacle counts; ``enabled = false`` turns the behavior's action off."""

    enabled: bool = True
    k_obs: float = 0.05
    safety_distance: float = 0.05
    activation_distance: float = 1.0

    def __post_init__(self) -> None:
        _expect("k_obs", self.k_obs >= 0.0, "a weight >= 0", self.k_obs)
        _expect("safety_distance", self.safety_distance >= 0.0, "lambda >= 0 m",
                self.safety_distance)  # fmt: skip
        _expect("activation_distance", self.activation_distance > 0.0, "a number > 0 m",
                self.activation_distance)  # fmt: skip


@dataclass(frozen=True)
class GoalSection:
    """``[goal_reaching]``: the goal-reaching law (:mod:`coexistence.framework.goal`);
    ``route = false`` turns off the route around the people standing in the way (and the wait
    at a goal one of them blocks, :mod:`coexistence.framework.route`), which passes them
    ``route_margin`` (m) outside their stop areas."""

    v_max: float = 0.1
    k_omega: float = 0.6
    omega_max: float = 0.3
    slow_distance: float = 0.3
    tolerance: float = 0.08
    route: bool = True
    route_margin: float = 0.1

    def __post_init__(self) -> None:
        keys = ("v_max", "k_omega", "omega_max", "slow_distance", "tolerance", "route_margin")
        for key in keys:
            _expect(key, getattr(self, key) > 0.0, "a number > 0", getattr(self, key))


@dataclass(frozen=True)
class VisualTrackingSection:
    """``[visual_tracking]``: the head camera and its visual-servoing law (thesis sec. 6.2;
    full body only). ``camera = false`` tracks the perceived positions instead of the image.

    ``width`` x ``height`` (px) rendered every 1 / ``rate`` s (Hz); the closest detection of at
    least ``min_pixels`` px is servoed with ``gain`` lambda (1/s) and pan/tilt rates limited to
    ``max_rate`` (rad/s); the gaze point is ``gaze_distance`` (m) along the optical axis.
    """

    camera: bool = True
    width: int = 160
    height: int = 120
    rate: float = 15.0
    gain: float = 2.0
    max_rate: float = 2.0
    min_pixels: int = 10
    gaze_distance: float = 2.0

    def __post_init__(self) -> None:
        if self.width < 16 or self.height < 16:
            raise ParameterError(f"camera image must be at least 16x16 px, got {self.width}x"
                                 f"{self.height}")  # fmt: skip
        if not 1.0 <= self.rate <= 100.0:
            raise ParameterError(f"camera rate must be in [1, 100] Hz, got {self.rate}")


@dataclass(frozen=True)
class ManipulationSection:
    """``[manipulation]``: the manipulation task (thesis sec. 6.3; full body only), run while
    the task is ``manipulation``: ``hand`` goes once through the ``approach`` points, then
    through ``waypoints`` (m, world (x, y, z)) cyclically, at most ``max_speed`` (m/s) times
    the supervisor's scale factor; where the path lies on the top of obstacle ``surface`` the
    hand presses with ``press_force`` (N),
    never more than ``max_force`` (N) times the scale factor."""

    waypoints: tuple[tuple[float, ...], ...]
    approach: tuple[tuple[float, ...], ...] = ()
    hand: Literal["left", "right"] = "right"
    max_speed: float = 0.05
    press_force: float = 0.0
    max_force: float = 5.0
    surface: str | None = None

    def __post_init__(self) -> None:
        if len(self.waypoints) < 2 or any(len(w) != 3 for w in self.waypoints):
            raise ParameterError(
                f"manipulation.waypoints must be at least two [x, y, z] points, got "
                f"{[list(w) for w in self.waypoints]}"
            )
        if not self.max_speed > 0.0 or self.press_force < 0.0 or not self.max_force > 0.0:
            raise ParameterError("manipulation: max_speed and max_force must be > 0, "
                                 "press_force >= 0")  # fmt: skip


@dataclass(frozen=True)
class AddContactSection:
    """``[add_contact]``: the add-contact behavior (thesis sec. 6.4; full body only): which
    ``hand`` ("auto": the side the robot leans to), the contact counts as established above
    ``contact_force`` (N) for ``settle_time`` (s), and is kept ``hold_time`` (s) after r_fall
    fell below r_fall_low; the hand approaches at most ``approach_speed`` (m/s) with
    ``approach_acceleration`` (m/s^2) (a fast reach jerks a light robot's trunk). The surfaces
    are the obstacles with ``surface = true``."""

    hand: Literal["left", "right", "auto"] = "auto"
    approach_speed: float = 0.15
    approach_acceleration: float = 0.5
    contact_force: float = 1.0
    settle_time: float = 0.1
    hold_time: float = 2.0


@dataclass(frozen=True)
class StopActionsSection:
    """``[stop_actions]``: how the full body performs the stop actions of sec. 4.3.1:
    ``a1_fold_arms`` (A1 folds the arms), ``a2_stiffness`` (A2: the touched chain's servo
    stiffness, fraction of the nominal, in (0, 1]; 1 = no compliance, the comparison case)."""

    a1_fold_arms: bool = True
    a2_stiffness: float = A2_STIFFNESS

    def __post_init__(self) -> None:
        check_a2_stiffness(self.a2_stiffness)


@dataclass(frozen=True)
class SafeFallSection:
    """``[safe_fall]``: the safe-fall behavior (thesis sec. 6.1; full body only).
    ``enabled = false`` keeps commanding the locomotion task while falling (the comparison
    case); the fall direction may deviate by at most ``influence`` (rad) from the natural one;
    the run goes on ``after_fall`` (s) after the fall is detected, to measure the impact."""

    enabled: bool = True
    influence: float = 0.785
    after_fall: float = 1.5


@dataclass(frozen=True)
class EventSpec:
    """``[[events]]``: scripted inputs from ``time`` (s) on: battery level (fraction), an
    unexpected contact on a kinematic chain ("none" ends it), the operator's release (one
    tick, with the state the operator resets the robot to), the task with its ``goal`` [x, y]
    (m, world) or its reference ``velocity`` [vx, vy, omega] (m/s, m/s, rad/s, robot frame)."""

    time: float
    note: str = ""
    l_battery: float | None = None
    contact: (
        Literal["head", "torso", "left_arm", "right_arm", "left_leg", "right_leg", "none"] | None
    ) = None
    release: Literal["idle", "manipulation", "locomotion"] | None = None
    task: Literal["none", "manipulation", "walking_goal", "reference_velocity"] | None = None
    goal: tuple[float, ...] | None = None
    velocity: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        _expect("time", self.time >= 0.0, "a time >= 0 s", self.time)
        _expect("l_battery", self.l_battery is None or 0.0 <= self.l_battery <= 1.0,
                "a battery level in [0, 1] (fraction of full charge)", self.l_battery)  # fmt: skip
        if self.goal is not None and len(self.goal) != 2:
            raise ParameterError(f"goal must be [x, y] (m), got {list(self.goal)}")
        if self.velocity is not None and len(self.velocity) != 3:
            raise ParameterError(
                f"velocity must be [vx, vy, omega] (m/s, m/s, rad/s), got {list(self.velocity)}"
            )
        if self.task == "walking_goal" and self.goal is None:
            raise ParameterError("task 'walking_goal' needs goal = [x, y]")
        if self.task == "reference_velocity" and self.velocity is None:
            raise ParameterError("task 'reference_velocity' needs velocity = [vx, vy, omega]")


#: Closest start (m) of the pursuer and the evader: two robot footprints of 0.15 m radius.
MIN_PURSUIT_SEPARATION = 0.3


@dataclass(frozen=True)
class PursuitEvasionSection:
    """``[pursuit_evasion]``: two agents in pure feedback (thesis sec. 5.1.2): the pursuer
    aligns with the line of sight to the evader (eq. 5.12), the evader with a direction
    orthogonal to it, moving away. ``model = "unicycle"`` (Fig. 5.5) or ``"humanoid"`` (two
    reduced-model humanoids with the IS-MPC in the loop, Fig. 7.5). Poses are
    [x (m), y (m), theta (rad)]; ``speed`` |v_bar| (m/s) and ``k`` (rad/s) for both agents;
    ``tail`` is the final part (s) over which the limit cycle is measured."""

    model: Literal["unicycle", "humanoid"]
    pursuer: tuple[float, ...]
    evader: tuple[float, ...]
    speed: float = 0.1
    k: float = 0.2
    tail: float = 40.0

    def __post_init__(self) -> None:
        for name, pose in (("pursuer", self.pursuer), ("evader", self.evader)):
            if len(pose) != 3:
                raise ParameterError(f"{name} must be [x, y, theta], got {list(pose)}")
        for key, unit in (("speed", "m/s"), ("k", "rad/s"), ("tail", "s")):
            _expect(key, getattr(self, key) > 0.0, f"a number > 0 ({unit})", getattr(self, key))
        gap = math.dist(self.pursuer[:2], self.evader[:2])
        _expect("evader", gap >= MIN_PURSUIT_SEPARATION,
                f"a start at least {MIN_PURSUIT_SEPARATION} m from the pursuer's (the line of "
                f"sight is undefined when they coincide; two robots would overlap)",
                f"{list(self.evader)}, {gap:.3f} m away")  # fmt: skip


@dataclass(frozen=True)
class Scenario:
    """A whole scenario file. ``source`` is the file it was read from."""

    scenario: ScenarioSection
    gait: GaitSection = field(default_factory=lambda: GaitSection("ismpc"))
    zmp_plan: ZmpPlanSection | None = None
    ismpc: IsMpcSection | None = None
    emergency_stop: EmergencyStopSection | None = None
    commands: tuple[VelocityCommand, ...] = ()
    pushes: tuple[Push, ...] = ()
    thresholds: Thresholds | None = None
    supervisor: SupervisorSection | None = None
    evasion: EvasionSection | None = None
    footstep_adaptation: FootstepAdaptationSection | None = None
    goal_reaching: GoalSection | None = None
    perception: PerceptionSection | None = None
    humans: tuple[HumanSpec, ...] = ()
    obstacles: tuple[ObstacleSpec, ...] = ()
    events: tuple[EventSpec, ...] = ()
    pursuit_evasion: PursuitEvasionSection | None = None
    visual_tracking: VisualTrackingSection | None = None
    manipulation: ManipulationSection | None = None
    add_contact: AddContactSection | None = None
    safe_fall: SafeFallSection | None = None
    stop_actions: StopActionsSection | None = None
    estimation: EstimationSection | None = None
    sensor_faults: tuple[SensorFaultSpec, ...] = ()
    expect: tuple[Expectation, ...] = ()
    source: str = field(default="<memory>", metadata=NOT_IN_FILE)

    @property
    def kind(self) -> RunKind:
        """The run kind (:mod:`coexistence.sim.run_kind`), derived from the tables."""
        return run_kind(self.tables, self.gait.generator)

    @property
    def tables(self) -> frozenset[str]:
        """The tables present (the file's top-level keys; ``gait`` only when not the default)."""
        present = {
            f.name
            for f in dataclasses.fields(self)
            if f.name not in ("scenario", "source", "gait")
            and getattr(self, f.name) not in (None, ())
        }
        if self.gait.generator != "ismpc":
            present.add("gait")
        return frozenset(present)

    @property
    def is_framework(self) -> bool:
        """Whether the whole framework runs (a ``[thresholds]`` or ``[supervisor]`` table)."""
        return self.kind is RunKind.FRAMEWORK

    def perception_section(self) -> PerceptionSection:
        """``[perception]`` (defaults if absent) with ``robot_radius`` filled from the robot's
        ``RobotConstants.perception_radius`` when the file does not give it."""
        section = self.perception or PerceptionSection()
        if section.robot_radius is not None:
            return section
        radius = get_robot(self.scenario.robot).perception_radius
        return dataclasses.replace(section, robot_radius=radius)

    def supervisor_config(self) -> SupervisorConfig:
        """The supervisor configuration of a framework scenario."""
        return (self.supervisor or SupervisorSection()).config(self.thresholds or Thresholds())

    def __post_init__(self) -> None:
        kind = self.kind
        stated = self.scenario.kind
        if stated is not None and stated != kind.value:
            raise ScenarioError(
                self.source, "scenario.kind",
                f"the tables make this a {kind.value!r} run, got kind = {stated!r}",
            )  # fmt: skip
        check_tables(kind, self.tables, source=self.source, model=self.scenario.model)
        if self.manipulation is not None and self.manipulation.surface is not None:
            names = [o.name for o in self.obstacles if o.surface]
            if self.manipulation.surface not in names:
                raise ScenarioError(
                    self.source, "manipulation.surface",
                    f"must name an obstacle with surface = true, one of {names}, got "
                    f"{self.manipulation.surface!r}",
                )  # fmt: skip
        if kind in (RunKind.FRAMEWORK, RunKind.PURSUIT_EVASION):
            return
        if self.gait.generator == "zmp_plan" and self.zmp_plan is None:
            raise ScenarioError(
                self.source, "zmp_plan", "missing table; required when gait.generator = 'zmp_plan'"
            )
        if self.gait.generator == "ismpc" and self.ismpc is None:
            object.__setattr__(self, "ismpc", IsMpcSection())
        CommandSchedule(self.commands)  # validates the command times
