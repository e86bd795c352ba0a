"""The control loop of Fig. 4.5: perception -> supervisor -> behaviors -> locomotion -> robot.

Every control period :meth:`FrameworkLoop.tick`

1. reads the perception (:class:`Perception`) at the robot's position and tracks the closest
   person;
2. builds the :class:`~coexistence.safety.SafetyInputs` (perception, scripted battery/contact/
   operator events, the task, the evasion feasibility f_evasion) and ticks the supervisor;
3. turns the supervisor's requests into locomotion: an evasion request while standing plans a
   maneuver (planning-based path: closed-form gait, sec. 5.1.1) checked against the map (an
   infeasible one sets f_evasion = FALSE for the next tick: the supervisor then stops); a stop
   request (or the release of the evasion) brings a running maneuver to a stop after the step
   in progress (:meth:`PlannedGait.stopped_at`);
4. steps the locomotion generator and applies its output to the robot (:class:`Robot`).

Fallback order of a tick: safe fall -> the locomotion generators are left as they are and the
robot is not commanded further (the fall controller owns it); stop -> finish the step and stand;
else execute the behaviors' requests.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from coexistence.behaviors.evasion import (
    EvasionManeuver,
    EvasionParameters,
    EvasionStrategy,
    check_feasibility,
    plan_evasion,
)
from coexistence.behaviors.evasion.feasibility import MapClearance
from coexistence.errors import CoexistenceError
from coexistence.framework.tracking import ClosestObjectTracker
from coexistence.gait.footsteps import Footstep
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import LocomotionGenerator, LocomotionOutput, VelocityReference
from coexistence.gait.planned_gait import PlannedGait, PlannedGaitGenerator, StandingGenerator
from coexistence.safety import (
    Behavior,
    EvasionRequest,
    KinematicChain,
    RobotState,
    SafetyInputs,
    SafetySupervisor,
    StopRequest,
    SupervisorOutput,
    TaskKind,
    UnexpectedObject,
)
from coexistence.world.motion import Track
from coexistence.world.shapes import Shape

FloatArray = NDArray[np.float64]
_log = logging.getLogger(__name__)


class Robot(Protocol):
    """The robot the loop commands: the reduced model or the full body."""

    def measure(self) -> LipState: ...

    def apply(self, output: LocomotionOutput, t: float, dt: float) -> None: ...


class Observation(Protocol):
    """What :class:`Perception` reports (see :class:`coexistence.sim.perception.Observation`)."""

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
    the task (thesis sec. 4.3 assumptions)."""

    l_battery: float = 1.0
    f_uc: bool = False
    contact_chain: KinematicChain | None = None
    operator_release: RobotState | None = None
    task: TaskKind = TaskKind.NONE


@dataclass(frozen=True)
class EvasionSettings:
    """How the evasion behavior plans: strategy and parameters, the known map to check the
    maneuver against (f_evasion)."""

    strategy: EvasionStrategy
    params: EvasionParameters
    map_obstacles: tuple[Shape, ...] = ()
    clearance: MapClearance | None = None


@dataclass(frozen=True)
class LoopTick:
    """What happened in one control period (the recording of the framework)."""

    t: float
    state: LipState
    support: tuple[Footstep, ...]
    supervisor: SupervisorOutput
    d_uo: float
    f_evasion: bool
    maneuver_started: bool


@dataclass
class _Maneuver:
    gait: PlannedGait
    generator: PlannedGaitGenerator
    stopping: bool = False
    planning_time: float = 0.0


@dataclass
class LoopStats:
    """Counters of a run: maneuvers planned, infeasible ones, response times (s)."""

    maneuvers: int = 0
    infeasible: int = 0
    response_times: list[float] = field(default_factory=list)
    executed: list[EvasionManeuver] = field(default_factory=list)


class FrameworkLoop:
    """The framework of Fig. 4.5 around a robot (mutable: supervisor, robot, behaviors)."""

    def __init__(
        self,
        *,
        supervisor: SafetySupervisor,
        robot: Robot,
        perception: Perception,
        operator: Callable[[float], OperatorInputs],
        evasion: EvasionSettings,
        feet: tuple[Footstep, Footstep],
        step_width: float,
        control_period: float,
    ) -> None:
        self.supervisor = supervisor
        self.robot = robot
        self.perception = perception
        self.operator = operator
        self.evasion = evasion
        self.step_width = step_width
        self.dt = control_period
        self.tracker = ClosestObjectTracker(window=evasion.params.detection.history_window)
        self.stats = LoopStats()
        self._standing = StandingGenerator(feet, robot.measure().com)
        self._maneuver: _Maneuver | None = None
        self._maneuver_record: EvasionManeuver | None = None
        self._f_evasion = True
        self._zero = VelocityReference()

    @property
    def feet(self) -> tuple[Footstep, Footstep]:
        return self._standing.feet

    def tick(self, t: float) -> LoopTick:
        """One control period at time ``t`` (s)."""
        state = self.robot.measure()
        seen = self.perception.observe(t, state.com)
        self.tracker.update(t, seen.closest, seen.closest_position)
        op = self.operator(t)
        inputs = SafetyInputs(
            timestamp=t,
            d_uo=seen.d_uo,
            r_fall=0.0,
            l_battery=op.l_battery,
            f_uc=op.f_uc,
            contact_chain=op.contact_chain,
            task=op.task,
            operator_release=op.operator_release,
            f_evasion=self._f_evasion,
            objects=seen.objects,
            robot_speed=float(np.linalg.norm(state.com_velocity)),
        )
        out = self.supervisor.tick(inputs)
        started = self._behaviors(t, state, out)
        generator: LocomotionGenerator = (
            self._maneuver.generator if self._maneuver is not None else self._standing
        )
        output = generator.step(t, state, self._zero)
        self.robot.apply(output, t, self.dt)
        self._finish_maneuver(t)
        return LoopTick(t, state, output.phase.support, out, seen.d_uo, self._f_evasion, started)

    # ------------------------------------------------------------------ behaviors
    def _behaviors(self, t: float, state: LipState, out: SupervisorOutput) -> bool:
        if out.state is RobotState.FALLING:
            return False
        if self._maneuver is not None:
            release = Behavior.EVASION not in out.behaviors
            if (out.request(StopRequest) is not None or release) and not self._maneuver.stopping:
                gait = self._maneuver.gait.stopped_at(t, state, self.step_width)
                self._maneuver = _Maneuver(gait, PlannedGaitGenerator(gait), stopping=True)
            elif not self._maneuver.stopping and self._maneuver_record is not None:
                report = check_feasibility(
                    self._maneuver_record,
                    self.evasion.map_obstacles,
                    clearance=self.evasion.clearance,
                    t=t,
                )
                self._f_evasion = report.f_evasion
            return False
        request = out.request(EvasionRequest)
        if request is None:
            self._f_evasion = True
            return False
        track = self.tracker.track
        if track is None or len(track) < 2:
            return False
        return self._plan(t, state, track)

    def _plan(self, t: float, state: LipState, track: Track) -> bool:
        left, right = self.feet
        pose = (*(0.5 * (left.position + right.position)), 0.5 * (left.yaw + right.yaw))
        try:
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
        gait = PlannedGait(
            maneuver.plan, maneuver.zmp, maneuver.com, self.evasion.params.foot, swing_height=0.02
        )
        self._maneuver_record = maneuver
        self.stats.executed.append(maneuver)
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
        self._standing = StandingGenerator(feet, self.robot.measure().com)
        self._maneuver = None
