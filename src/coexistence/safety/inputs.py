"""The per-tick perception inputs of the safety supervisor (thesis sec. 4.3, assumptions).

:class:`SafetyInputs` carries one sample of every quantity the supervisor reads. It is a plain
frozen value and does *not* validate itself: checking is the job of the
:class:`~coexistence.safety.input_monitor.InputMonitor`, which turns a bad value into a defined
stop instead of an exception (the tick must never raise).

Units: distances in m, speeds in m/s, times in s (one monotonic clock), ``r_fall`` and
``l_battery`` dimensionless in [0, 1]. Positions and velocities are in the world frame.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from enum import Enum

from coexistence.safety.states import RobotState


class TaskKind(Enum):
    """The nominal task given to the robot by the high-level planner (sec. 4.3, 4.5)."""

    NONE = "none"
    """No task: the nominal state is idle."""
    MANIPULATION = "manipulation"
    """A task that does not require stepping: the nominal state is manipulation."""
    WALKING_GOAL = "walking_goal"
    """Reach a location in the workspace: the nominal state is locomotion."""
    REFERENCE_VELOCITY = "reference_velocity"
    """Track a reference velocity: the nominal state is locomotion."""

    @property
    def nominal_state(self) -> RobotState:
        """The robot state this task puts the robot in when no safety behavior holds it."""
        return _NOMINAL_STATE[self]


_NOMINAL_STATE = {
    TaskKind.NONE: RobotState.IDLE,
    TaskKind.MANIPULATION: RobotState.MANIPULATION,
    TaskKind.WALKING_GOAL: RobotState.LOCOMOTION,
    TaskKind.REFERENCE_VELOCITY: RobotState.LOCOMOTION,
}


class KinematicChain(Enum):
    """Where an unexpected contact occurred (needed by stop action A2)."""

    HEAD = "head"
    TORSO = "torso"
    LEFT_ARM = "left_arm"
    RIGHT_ARM = "right_arm"
    LEFT_LEG = "left_leg"
    RIGHT_LEG = "right_leg"

    @property
    def is_upper_body(self) -> bool:
        """True for the head, torso and arms."""
        return self in _UPPER_BODY


_UPPER_BODY = frozenset(
    {KinematicChain.HEAD, KinematicChain.TORSO, KinematicChain.LEFT_ARM, KinematicChain.RIGHT_ARM}
)


@dataclass(frozen=True, slots=True)
class UnexpectedObject:
    """A tracked unexpected object (not in the robot local map).

    Attributes:
        distance: minimum distance to the robot, m.
        position: (x, y, z), m, world frame: the closest point of an inanimate (``static``)
            object, the centre of a person (what ``sim/perception.py`` reports; the loop
            puts a person's hazard disc about it).
        velocity: (vx, vy, vz), m/s, world frame.
        static: perception knows the object is inanimate and cannot move (an obstacle, not a
            person). Velocity/force scaling ignores it (the scaling area of Fig. 4.4 is for an
            unexpected *moving* obstacle; see ``SupervisorConfig.scale_static_objects``); the
            stop area and footstep adaptation still act on it. Default false: anything
            perception cannot classify counts as possibly a person.
    """

    distance: float
    position: tuple[float, float, float]
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    static: bool = False


@dataclass(frozen=True, slots=True)
class ContactSurface:
    """A reachable surface where a new support contact can be established (flag ``f_cs``).

    Attributes:
        point: (x, y, z) target contact point, m, world frame.
        normal: unit normal of the surface at ``point``, world frame.
    """

    point: tuple[float, float, float]
    normal: tuple[float, float, float] = (0.0, 0.0, 1.0)


@dataclass(frozen=True, slots=True)
class SafetyInputs:
    """One sample of the supervisor inputs (sec. 4.3 assumptions, Fig. 4.1).

    A quantity set to ``None`` is *missing* in this sample: the supervisor holds its last valid
    value until it is older than the input timeout, then treats it as stale (a fault). A flag
    set to ``None`` is missing too, and a fault at once (never read as false). A value of the
    wrong type (a string, list, dict for a number; a ``bool`` for a distance or a level;
    anything but a ``bool`` for a flag) is a fault like NaN: the supervisor stops, it never
    raises (``input_monitor`` lists the checks).

    Attributes:
        timestamp: time of the sample, s; must strictly increase from tick to tick.
        d_uo: minimum distance to the closest unexpected object, m. With nothing detected,
            report the sensing range (``InputLimits.d_uo_max``), never ``inf``.
        r_fall: estimated risk of fall, dimensionless in [0, 1].
        l_battery: battery charge, fraction of full charge in [0, 1].
        f_cs: a reachable contact surface is present in the workspace.
        f_uc: an unexpected contact is detected.
        contact_chain: the kinematic chain of the unexpected contact, ``None`` if unknown.
        task: the nominal task currently commanded.
        operator_release: the operator's release command, carrying the state the operator
            resets the robot to (idle, manipulation or locomotion); ``None`` if not pressed.
        f_evasion: the evasion maneuver in progress is still feasible (read during evasion);
            in idle, whether the maneuver an evasion would start is feasible.
        approach_predicted: an object within d_track is predicted, at its estimated
            velocity, to come close to the robot standing where it is (the early evasion
            trigger; the framework loop uses ``[evasion] trigger_clearance``, above d_stop;
            docs/supervisor.md; read in idle and during evasion). Leave it false for the
            thesis rule (evasion on ``d_uo < d_evasion`` alone).
        d_uo_rate: time derivative of ``d_uo``, m/s; estimated from the history if ``None``.
        contact_established: the additional support contact requested by add contact is in
            place (release condition of add contact).
        footsteps_adapted: the current footstep plan already accounts for every unexpected
            object closer than ``d_footstep`` (release condition of footstep adaptation).
        objects: the tracked unexpected objects (for the head target, evasion and footstep
            requests); may be empty.
        contact_surface: the reachable contact surface, if known (target of add contact).
        robot_speed: speed of the robot CoM, m/s; used for standstill monitoring after a stop
            and, in separation mode, as the robot speed toward the human.
        human_speed: speed of the closest object toward the robot, m/s (separation mode);
            1.6 m/s is assumed when ``None``.
        stopping_time: time the robot needs to stop from its current motion, s (separation
            mode; e.g. from the capture point and the gait).
        stopping_distance: distance travelled while stopping, m (separation mode).
        separation_margin: the smallest clearance to a moving object less its protective
            separation S_p (ISO/TS 15066, with that object's estimated approach speed, the
            robot's velocity and stopping time), m; negative: too close for the robot to stop
            before a contact. ``None``: not monitored. A moving robot (locomotion or
            manipulation, not evading) stops when it is negative (``StopEvent.
            PROTECTIVE_SEPARATION``).
    """

    timestamp: float
    d_uo: float | None
    r_fall: float | None
    l_battery: float | None
    f_cs: bool = False
    f_uc: bool = False
    contact_chain: KinematicChain | None = None
    task: TaskKind = TaskKind.NONE
    operator_release: RobotState | None = None
    f_evasion: bool = True
    approach_predicted: bool = False
    d_uo_rate: float | None = None
    contact_established: bool = False
    footsteps_adapted: bool = False
    objects: tuple[UnexpectedObject, ...] = ()
    contact_surface: ContactSurface | None = None
    robot_speed: float | None = None
    human_speed: float | None = None
    stopping_time: float | None = None
    stopping_distance: float | None = None
    separation_margin: float | None = None

    def closest_object(self) -> UnexpectedObject | None:
        """The tracked object with the smallest distance, or ``None`` if none is tracked."""
        if not self.objects:
            return None
        return min(self.objects, key=_distance_of)


def _distance_of(obj: UnexpectedObject) -> float:
    return obj.distance


def nearest_moving(objects: Iterable[UnexpectedObject]) -> UnexpectedObject | None:
    """The object of ``objects`` not marked ``static`` with the smallest distance (the first
    of equals), or None: the one velocity/force scaling reads (sec. 6.3, Fig. 4.4)."""
    nearest = None
    for o in objects:
        if not o.static and (nearest is None or o.distance < nearest.distance):
            nearest = o
    return nearest
