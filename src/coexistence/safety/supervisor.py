"""The safety supervisor: the finite state machine of thesis sec. 4.3 (Fig. 4.2).

:meth:`SafetySupervisor.tick` reads one :class:`~coexistence.safety.inputs.SafetyInputs` and
returns the robot state, the active behaviors, the requests to the task generators and the new
log events. Every triggering condition is checked at every tick, in this order (the fallback
order of the step function; the first that applies decides the state transition of the tick,
at most one transition happens per tick):

1. input monitor: faults (NaN, out of range, missing, stale, wrong type) become the stop
   event ``INPUT_FAULT`` (never an exception); the faulty fields are read as neutral values;
2. safe fall (any state): ``r_fall > r_fall_high`` -> falling; falling is left only by an
   operator release (to the state the operator gives), refused while ``r_fall > r_fall_high``
   or an input fault is present; a release while E1/E2/E3 holds goes straight to stopping
   (the stop of the operator's state: its action, and the E1 release back to it);
3. emergency stop (any state but falling): E1 ``d_uo < d_stop``, E2 ``f_uc``,
   E3 ``l_battery < l_battery_low``, an input fault, ``f_evasion = FALSE`` during evasion,
   ``separation_margin < 0`` while walking or manipulating (not evading: the protective
   separation of ISO/TS 15066, ``PROTECTIVE_SEPARATION``), or motion after the standstill
   timeout while stopping. Entering stopping picks A1-A4 from the
   state before the stop; further events while stopping are latched too (an E2 latched
   while the robot stands after a stop from idle or locomotion turns the action into A2: the
   touched upper-body chain is made compliant). Release: when every
   latched event is cleared -- E1 by ``d_uo > d_stop`` (back to the previous state, resuming
   an interrupted evasion / add contact unless its own release holds in that tick: evasion
   with ``d_uo > d_evasion`` and no approach predicted -> idle, with ``f_evasion = FALSE``
   -> the stop stays with evasion-infeasible latched; add contact established -> its initial
   state),
   evasion-infeasible by ``d_uo > d_evasion`` (to idle), the protective separation like E1
   once ``separation_margin`` is above the release hysteresis (or no longer monitored),
   E2/E3/faults only by the operator (to the operator's state); an operator release is
   refused while any stop condition is present;
4. state-changing proactive behaviors: while evasion is active it is released to idle when
   ``d_uo > d_evasion`` and no approach is predicted; while add contact is active it is
   released to its initial state when the contact is established. Otherwise add contact
   (idle or manipulation: ``r_fall_low < r_fall < r_fall_high`` and ``f_cs`` and the contact
   is not already in place) and then evasion (idle: ``d_stop < d_uo < d_evasion`` and
   ``d_uo_rate < 0``) may start (with ``f_evasion = FALSE`` already, its release holds: the
   stop, evasion-infeasible), or start early (idle: ``d_stop < d_uo < d_track``,
   ``approach_predicted`` and ``f_evasion``: a predicted approach that a feasible maneuver
   avoids; with the input false, the thesis rule);
5. nominal task: with no behavior holding the state, the state follows the task (none ->
   idle, manipulation -> manipulation, walking goal / reference velocity -> locomotion);
6. self-loop proactive behaviors, on the state reached this tick: visual tracking (idle only),
   footstep adaptation (locomotion), velocity/force scaling (manipulation or locomotion; on
   the distance of the closest object not marked ``static`` unless
   ``SupervisorConfig.scale_static_objects``: the area of Fig. 4.4 is for moving obstacles).

A condition exactly at its threshold neither triggers nor releases (the thesis uses strict
inequalities on both sides), so the behavior keeps its current status.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TypeVar

from coexistence.errors import ParameterError
from coexistence.safety.config import SupervisorConfig
from coexistence.safety.events import Cause, EventKind, SupervisorEvent
from coexistence.safety.input_monitor import InputFault, InputMonitor, sanitized
from coexistence.safety.inputs import (
    KinematicChain,
    SafetyInputs,
    TaskKind,
    UnexpectedObject,
    nearest_moving,
)
from coexistence.safety.requests import (
    AddContactRequest,
    EvasionRequest,
    FootstepAdaptationRequest,
    HeadTarget,
    Request,
    SafeFallRequest,
    ScaleRequest,
    StopRequest,
)
from coexistence.safety.separation import protective_separation_distance
from coexistence.safety.states import (
    OPERATIONAL_STATES,
    STATE_HOLDING_BEHAVIORS,
    Behavior,
    RobotState,
    StopAction,
    StopEvent,
)
from coexistence.safety.transitions import is_allowed

_IDLE = RobotState.IDLE
_MANIP = RobotState.MANIPULATION
_LOCO = RobotState.LOCOMOTION
_FALLING = RobotState.FALLING
_STOPPING = RobotState.STOPPING
_NOMINAL = {task: task.nominal_state for task in TaskKind}
_SAFE_FALL_REQUEST = SafeFallRequest()
_E1 = StopEvent.E1
_EVASION_INFEASIBLE = StopEvent.EVASION_INFEASIBLE
_PROTECTIVE = StopEvent.PROTECTIVE_SEPARATION
_AUTO_RELEASED = frozenset({_E1, _EVASION_INFEASIBLE, _PROTECTIVE})

R = TypeVar("R")


def _moving_distance(objects: tuple[UnexpectedObject, ...], d_uo: float) -> float:
    """The distance velocity/force scaling reads (m): d_uo, or the distance of the closest
    object not marked ``static`` when perception lists the objects (+inf if all are static).
    Never below d_uo. Sanitized inputs: a faulty object list is already ``()``."""
    if not objects:
        return d_uo
    moving = nearest_moving(objects)
    nearest = math.inf if moving is None else moving.distance
    return nearest if nearest > d_uo else d_uo


def scale_factor(d_uo: float, d_stop: float, d_scale: float, floor: float = 0.0) -> float:
    """Velocity/force scale factor, dimensionless in [floor, 1], continuous in ``d_uo``.

    Linear in the scaling area ``d_stop < d_uo < d_scale`` (sec. 4.4, S^scale):
    ``s = floor + (1 - floor) (d_uo - d_stop) / (d_scale - d_stop)``, clipped to
    [floor, 1]; ``s = 1`` for ``d_uo >= d_scale`` and ``s = floor`` for ``d_uo <= d_stop``.
    """
    if d_uo >= d_scale:
        return 1.0
    span = d_scale - d_stop
    if d_uo <= d_stop or span <= 0.0:
        return floor
    return floor + (1.0 - floor) * (d_uo - d_stop) / span


def stop_action(
    previous: RobotState, events: frozenset[StopEvent], chain: KinematicChain | None
) -> tuple[StopAction, KinematicChain | None]:
    """The action A1-A4 (sec. 4.3.1) and, for A2, the chain to make compliant.

    From idle: A2 if E2 is among the events (lower the stiffness of ``chain`` if it is on the
    upper body, else hold the pose: chain ``None``), otherwise A1. From manipulation A3, from
    locomotion A4, regardless of the events.
    """
    if previous is _IDLE:
        if StopEvent.E2 in events:
            upper = chain is not None and chain.__class__ is KinematicChain and chain.is_upper_body
            return StopAction.A2, chain if upper else None
        return StopAction.A1, None
    if previous is _MANIP:
        return StopAction.A3, None
    return StopAction.A4, None


@dataclass(frozen=True, slots=True)
class StopStatus:
    """The latched emergency stop.

    Attributes:
        events: every event latched since the stop began.
        action: the action A1-A4 being performed.
        previous_state: the state before the stop (E1 release state).
        previous_behavior: the state-holding behavior (evasion, add contact) interrupted by the
            stop, resumed on an E1 release; ``None`` if none.
        previous_return: the release state of that behavior.
        started_at: time the stop began, s (standstill monitoring).
        compliant_chain: for A2, the chain whose stiffness is lowered.
    """

    events: frozenset[StopEvent]
    action: StopAction
    previous_state: RobotState
    started_at: float
    previous_behavior: Behavior | None = None
    previous_return: RobotState | None = None
    compliant_chain: KinematicChain | None = None


@dataclass(frozen=True, slots=True)
class SupervisorState:
    """A snapshot of the supervisor memory (for inspection, tests and restarts).

    Attributes:
        state: the robot state.
        behaviors: the active behaviors.
        holding_return: release state of the active evasion (idle) or add contact (its initial
            state); ``None`` if neither is active.
        stop: the latched stop when ``state`` is stopping, else ``None``.
        time: timestamp of the last accepted sample, s (``None``: no sample yet).

    Raises:
        ParameterError: the fields are inconsistent (e.g. visual tracking in locomotion).
    """

    state: RobotState = RobotState.IDLE
    behaviors: frozenset[Behavior] = frozenset()
    holding_return: RobotState | None = None
    stop: StopStatus | None = None
    time: float | None = None

    def __post_init__(self) -> None:
        allowed = _ALLOWED_BEHAVIORS[self.state]
        if not self.behaviors <= allowed or not self.behaviors >= _REQUIRED_BEHAVIORS[self.state]:
            raise ParameterError(
                f"behaviors {sorted(b.value for b in self.behaviors)} are not consistent with "
                f"state {self.state.value}; allowed: {sorted(b.value for b in allowed)}"
            )
        holding = self.behaviors & STATE_HOLDING_BEHAVIORS
        if holding:
            (behavior,) = holding
            valid = _HOLDING_RETURNS[behavior]
            if self.holding_return not in valid:
                raise ParameterError(
                    f"{behavior.value} needs holding_return in "
                    f"{sorted(s.value for s in valid)}, got {self.holding_return!r}"
                )
        elif self.holding_return is not None:
            raise ParameterError("holding_return given but no evasion / add contact is active")
        if (self.state is _STOPPING) != (self.stop is not None):
            raise ParameterError("stop must be given exactly when the state is stopping")
        if self.stop is not None:
            stop = self.stop
            if not stop.events:
                raise ParameterError("a latched stop needs at least one event")
            if stop.previous_state not in OPERATIONAL_STATES:
                raise ParameterError(
                    f"stop previous_state must be operational, got {stop.previous_state.value}"
                )
            if stop.previous_behavior is not None and (
                stop.previous_behavior not in STATE_HOLDING_BEHAVIORS
                or stop.previous_return not in _HOLDING_RETURNS[stop.previous_behavior]
            ):
                raise ParameterError(
                    f"stop previous_behavior {stop.previous_behavior!r} with previous_return "
                    f"{stop.previous_return!r} is not a valid interrupted behavior"
                )


_ALLOWED_BEHAVIORS = {
    _IDLE: frozenset({Behavior.VISUAL_TRACKING}),
    _MANIP: frozenset({Behavior.VELOCITY_FORCE_SCALING, Behavior.ADD_CONTACT}),
    _LOCO: frozenset(
        {Behavior.VELOCITY_FORCE_SCALING, Behavior.FOOTSTEP_ADAPTATION, Behavior.EVASION}
    ),
    _FALLING: frozenset({Behavior.SAFE_FALL}),
    _STOPPING: frozenset({Behavior.EMERGENCY_STOP}),
}
_REQUIRED_BEHAVIORS = {
    _IDLE: frozenset(),
    _MANIP: frozenset(),
    _LOCO: frozenset(),
    _FALLING: frozenset({Behavior.SAFE_FALL}),
    _STOPPING: frozenset({Behavior.EMERGENCY_STOP}),
}
_HOLDING_RETURNS = {
    Behavior.EVASION: frozenset({_IDLE}),
    Behavior.ADD_CONTACT: frozenset({_IDLE, _MANIP}),
}


@dataclass(frozen=True, slots=True)
class SupervisorOutput:
    """The result of one tick.

    Attributes:
        time: timestamp of the tick, s (the last accepted one if this sample was rejected).
        state: robot state after the tick.
        behaviors: the active behaviors.
        requests: one request per active behavior, to its task generator.
        events: the log events produced by this tick (usually none).
        d_stop: the stop distance used this tick, m (fixed, or ``max(d_stop, S_p)``).
        scale_factor: velocity/force scale factor in [scale_floor, 1] (1 unless scaling).
        faults: the input faults detected this tick.
    """

    time: float
    state: RobotState
    behaviors: frozenset[Behavior]
    requests: tuple[Request, ...]
    events: tuple[SupervisorEvent, ...]
    d_stop: float
    scale_factor: float
    faults: tuple[InputFault, ...] = ()

    def request(self, kind: type[R]) -> R | None:
        """The request of type ``kind`` issued this tick, or ``None``."""
        for request in self.requests:
            if isinstance(request, kind):
                return request
        return None


class SafetySupervisor:
    """The state machine of Fig. 4.2 with the behaviors of sec. 4.3.1.

    A plain object, independent of any simulator: feed it one sample per control period with
    :meth:`tick`. The configuration is validated once, here; the tick does no validation
    beyond the input monitor and never raises on bad input values.

    Args:
        config: thresholds, input limits and extensions (defaults: thesis fixed-threshold mode).
        initial: the memory to start from (default: idle, nothing active).
    """

    def __init__(
        self, config: SupervisorConfig | None = None, *, initial: SupervisorState | None = None
    ) -> None:
        self._config = config if config is not None else SupervisorConfig()
        cfg = self._config
        if not isinstance(cfg, SupervisorConfig):
            raise ParameterError(f"config must be a SupervisorConfig, got {cfg!r}")
        th = cfg.thresholds
        self._d_stop = th.d_stop
        self._d_evasion = th.d_evasion
        self._d_footstep = th.d_footstep
        self._d_track = th.d_track
        self._d_scale = th.scale_distance
        self._r_low = th.r_fall_low
        self._r_high = th.r_fall_high
        self._b_low = th.l_battery_low
        self._floor = cfg.scale_floor
        self._hysteresis = cfg.release_hysteresis
        self._approach_rate = cfg.approach_rate
        self._standstill_timeout = cfg.standstill_timeout
        self._standstill_speed = cfg.standstill_speed
        self._separation = cfg.separation
        self._scale_static = cfg.scale_static_objects
        self._log: list[SupervisorEvent] = []
        self._events: list[SupervisorEvent] = []
        self._behavior_sets: dict[tuple[object, ...], frozenset[Behavior]] = {}
        self._monitor = InputMonitor(cfg.limits, rate_window=cfg.rate_window)
        self.restore(initial if initial is not None else SupervisorState())

    # ----------------------------------------------------------------------------- memory
    def restore(self, snapshot: SupervisorState) -> None:
        """Reset the memory to ``snapshot`` (the event log is kept; input history is not)."""
        if not isinstance(snapshot, SupervisorState):
            raise ParameterError(f"snapshot must be a SupervisorState, got {snapshot!r}")
        self._monitor.reset(snapshot.time)
        self._time = snapshot.time if snapshot.time is not None else 0.0
        self._state = snapshot.state
        behaviors = snapshot.behaviors
        holding = behaviors & STATE_HOLDING_BEHAVIORS
        self._holding: Behavior | None = next(iter(holding)) if holding else None
        self._holding_return = snapshot.holding_return
        self._tracking = Behavior.VISUAL_TRACKING in behaviors
        self._footstep = Behavior.FOOTSTEP_ADAPTATION in behaviors
        self._scaling = Behavior.VELOCITY_FORCE_SCALING in behaviors
        self._stop = snapshot.stop
        self._stop_request = (
            None
            if snapshot.stop is None
            else StopRequest(
                snapshot.stop.action, snapshot.stop.events, snapshot.stop.compliant_chain
            )
        )
        self._fault_signature: frozenset[object] = frozenset()
        self._release_held = False

    def snapshot(self) -> SupervisorState:
        """The current memory as a :class:`SupervisorState`."""
        last = self._monitor.last_timestamp
        return SupervisorState(
            state=self._state,
            behaviors=self._behaviors(),
            holding_return=self._holding_return,
            stop=self._stop,
            time=last,
        )

    @property
    def state(self) -> RobotState:
        """The current robot state."""
        return self._state

    @property
    def behaviors(self) -> frozenset[Behavior]:
        """The currently active behaviors."""
        return self._behaviors()

    @property
    def config(self) -> SupervisorConfig:
        """The configuration (validated)."""
        return self._config

    @property
    def event_log(self) -> tuple[SupervisorEvent, ...]:
        """Every event since construction, oldest first."""
        return tuple(self._log)

    def _behaviors(self) -> frozenset[Behavior]:
        state = self._state
        key = (state, self._holding, self._tracking, self._footstep, self._scaling)
        cached = self._behavior_sets.get(key)
        if cached is None:
            active: set[Behavior] = set()
            if state is _FALLING:
                active.add(Behavior.SAFE_FALL)
            elif state is _STOPPING:
                active.add(Behavior.EMERGENCY_STOP)
            if self._holding is not None:
                active.add(self._holding)
            if self._tracking:
                active.add(Behavior.VISUAL_TRACKING)
            if self._footstep:
                active.add(Behavior.FOOTSTEP_ADAPTATION)
            if self._scaling:
                active.add(Behavior.VELOCITY_FORCE_SCALING)
            cached = self._behavior_sets[key] = frozenset(active)
        return cached

    # ------------------------------------------------------------------------------- tick
    def tick(self, inputs: SafetyInputs) -> SupervisorOutput:
        """Advance the state machine by one sample; see the module docstring for the order."""
        x = inputs
        if x.__class__ is not SafetyInputs and not isinstance(x, SafetyInputs):
            raise ParameterError(f"tick needs a SafetyInputs, got {x!r}")
        monitor = self._monitor
        faults = monitor.check(x)
        t = monitor.time
        if faults:
            x = sanitized(x, faults, t)
        self._time = t
        d = monitor.d_uo
        r = monitor.r_fall
        events: list[SupervisorEvent] = []
        self._events = events

        separation = self._separation
        if separation is None:
            d_stop = self._d_stop
        else:
            d_stop = protective_separation_distance(
                separation,
                human_speed=x.human_speed,
                robot_speed=x.robot_speed,
                stopping_time=x.stopping_time,
                stopping_distance=x.stopping_distance,
                # Only a measured rate: a finite difference jumps when the closest object changes.
                d_uo_rate=monitor.d_uo_rate if x.d_uo_rate is not None else None,
            )
            if d_stop < self._d_stop:
                d_stop = self._d_stop

        if faults:
            signature = frozenset((f.channel, f.kind) for f in faults)
            if signature != self._fault_signature:
                self._log_event(
                    EventKind.FAULT_DETECTED, self._state, None, Cause.INPUT_FAULT, faults=faults
                )
            self._fault_signature = signature
        elif self._fault_signature:
            self._fault_signature = frozenset()

        release = x.operator_release
        pressed = release is not None and not self._release_held
        self._release_held = release is not None

        state = self._state
        if state is _FALLING:
            # 2. Safe fall: left only by the operator. The released state is checked like any
            # other: a stop condition present at the release goes straight to stopping.
            if release is not None:
                if r <= self._r_high and not faults and release in OPERATIONAL_STATES:
                    new_events: set[StopEvent] | None = None
                    if d < d_stop:
                        new_events = {_E1}
                    if x.f_uc:
                        new_events = _add(new_events, StopEvent.E2)
                    if monitor.l_battery < self._b_low:
                        new_events = _add(new_events, StopEvent.E3)
                    if new_events is None:
                        self._go_operational(release, Behavior.SAFE_FALL, Cause.OPERATOR_RELEASE)
                    else:
                        self._enter_stopping(new_events, x, faults, previous=release)
                elif pressed:
                    self._log_event(
                        EventKind.RELEASE_REFUSED,
                        state,
                        Behavior.SAFE_FALL,
                        Cause.STOP_CONDITION_PRESENT,
                        faults=faults,
                    )
        elif r > self._r_high:
            self._enter_falling()
        else:
            # 3. Emergency stop triggers.
            new: set[StopEvent] | None = None
            if d < d_stop:
                new = {_E1}
            if x.f_uc:
                new = _add(new, StopEvent.E2)
            if monitor.l_battery < self._b_low:
                new = _add(new, StopEvent.E3)
            if faults:
                new = _add(new, StopEvent.INPUT_FAULT)
            margin = x.separation_margin
            if (
                margin is not None
                and margin < 0.0
                and (state is _LOCO or state is _MANIP)
                and self._holding is not Behavior.EVASION
            ):
                new = _add(new, _PROTECTIVE)
            if state is _STOPPING:
                stop = self._stop
                assert stop is not None
                speed = x.robot_speed
                if (
                    speed is not None
                    and speed > self._standstill_speed
                    and t - stop.started_at >= self._standstill_timeout
                ):
                    new = _add(new, StopEvent.MOTION_WHILE_STOPPED)
                if new is not None:
                    self._latch(stop, frozenset(new), x, faults)
                    if pressed:
                        self._log_event(
                            EventKind.RELEASE_REFUSED,
                            state,
                            Behavior.EMERGENCY_STOP,
                            Cause.STOP_CONDITION_PRESENT,
                            stop_events=frozenset(new),
                            faults=faults,
                        )
                else:
                    self._try_release(stop, x, d, d_stop, release, pressed)
            elif self._holding is Behavior.EVASION and not x.f_evasion:
                self._enter_stopping(_add(new, _EVASION_INFEASIBLE), x, faults)
            elif new is not None:
                self._enter_stopping(new, x, faults)
            else:
                # 4. State-changing proactive behaviors, 5. nominal task.
                self._proactive(x, d, r, d_stop)

        # 6. Self-loop proactive behaviors on the state reached this tick.
        state = self._state
        if self._tracking:
            if state is not _IDLE:
                self._end(Behavior.VISUAL_TRACKING, Cause.STATE_LEFT)
            elif d > self._d_track + self._hysteresis:
                self._end(Behavior.VISUAL_TRACKING, Cause.TRACK_AREA_LEFT)
        elif state is _IDLE and self._d_evasion < d < self._d_track:
            self._start(Behavior.VISUAL_TRACKING, Cause.TRACK_AREA_ENTERED)
        if self._footstep:
            if state is not _LOCO:
                self._end(Behavior.FOOTSTEP_ADAPTATION, Cause.STATE_LEFT)
            elif x.footsteps_adapted:
                self._end(Behavior.FOOTSTEP_ADAPTATION, Cause.FOOTSTEPS_ADAPTED)
            elif d > self._d_footstep + self._hysteresis:
                self._end(Behavior.FOOTSTEP_ADAPTATION, Cause.FOOTSTEP_AREA_LEFT)
        elif state is _LOCO and d < self._d_footstep and not x.footsteps_adapted:
            self._start(Behavior.FOOTSTEP_ADAPTATION, Cause.FOOTSTEP_AREA_ENTERED)
        d_moving = d if self._scale_static else _moving_distance(x.objects, d)
        if self._scaling:
            if state is not _MANIP and state is not _LOCO:
                self._end(Behavior.VELOCITY_FORCE_SCALING, Cause.STATE_LEFT)
            elif d_moving > self._d_scale + self._hysteresis:
                self._end(Behavior.VELOCITY_FORCE_SCALING, Cause.SCALE_AREA_LEFT)
        elif (state is _MANIP or state is _LOCO) and d_moving < self._d_scale:
            self._start(Behavior.VELOCITY_FORCE_SCALING, Cause.SCALE_AREA_ENTERED)

        # Requests to the task generators.
        factor = 1.0
        requests: tuple[Request, ...]
        if state is _FALLING:
            requests = (_SAFE_FALL_REQUEST,)
        elif state is _STOPPING:
            assert self._stop_request is not None
            requests = (self._stop_request,)
        elif not (self._tracking or self._footstep or self._scaling or self._holding):
            requests = ()
        else:
            out: list[Request] = []
            closest = x.closest_object()
            if self._tracking:
                out.append(HeadTarget(d, closest.position if closest is not None else None))
            if self._holding is Behavior.EVASION:
                out.append(EvasionRequest(d, closest))
            elif self._holding is Behavior.ADD_CONTACT:
                out.append(AddContactRequest(x.contact_surface))
            if self._footstep:
                d_fs = self._d_footstep
                out.append(
                    FootstepAdaptationRequest(tuple(o for o in x.objects if o.distance < d_fs))
                )
            if self._scaling:
                factor = scale_factor(d_moving, d_stop, self._d_scale, self._floor)
                out.append(ScaleRequest(factor))
            requests = tuple(out)
        return SupervisorOutput(
            t,
            state,
            self._behaviors(),
            requests,
            tuple(events) if events else (),
            d_stop,
            factor,
            faults,
        )

    # -------------------------------------------------------------------------- transitions
    def _proactive(self, x: SafetyInputs, d: float, r: float, d_stop: float) -> None:
        state = self._state
        holding = self._holding
        if holding is Behavior.EVASION:
            if d > self._d_evasion + self._hysteresis and not x.approach_predicted:
                self._release_holding(Cause.EVASION_AREA_LEFT)
            return
        if holding is Behavior.ADD_CONTACT:
            if x.contact_established:
                self._release_holding(Cause.CONTACT_ESTABLISHED)
            return
        if (
            (state is _IDLE or state is _MANIP)
            and self._r_low < r < self._r_high
            and x.f_cs
            and not x.contact_established
        ):
            self._start_holding(Behavior.ADD_CONTACT, _MANIP, state, Cause.CONTACT_NEEDED)
            return
        if state is _IDLE and d_stop < d < self._d_evasion:
            rate = self._monitor.d_uo_rate
            if rate is not None and rate < -self._approach_rate:
                if x.f_evasion:
                    self._start_holding(Behavior.EVASION, _LOCO, _IDLE, Cause.APPROACHING)
                else:  # the maneuver is already known to be infeasible: its release, a stop
                    self._enter_stopping({_EVASION_INFEASIBLE}, x, ())
                return
        if state is _IDLE and d_stop < d < self._d_track and x.approach_predicted and x.f_evasion:
            # the early trigger: an approach predicted that a feasible maneuver avoids
            self._start_holding(Behavior.EVASION, _LOCO, _IDLE, Cause.APPROACH_PREDICTED)
            return
        nominal = _NOMINAL.get(x.task, state)
        if nominal is not state:
            self._transition(nominal, None, Cause.TASK_CHANGED)

    def _start_holding(
        self, behavior: Behavior, target: RobotState, back: RobotState, cause: Cause
    ) -> None:
        previous = self._state
        self._holding = behavior
        self._holding_return = back
        if target is previous:
            self._log_event(EventKind.BEHAVIOR_STARTED, previous, behavior, cause)
        else:
            self._transition(target, behavior, cause)

    def _release_holding(self, cause: Cause) -> None:
        behavior = self._holding
        back = self._holding_return
        assert behavior is not None and back is not None
        self._holding = None
        self._holding_return = None
        if back is self._state:
            self._log_event(EventKind.BEHAVIOR_ENDED, back, behavior, cause)
        else:
            self._transition(back, behavior, cause)

    def _enter_falling(self) -> None:
        self._clear_proactive()
        self._stop = None
        self._stop_request = None
        self._transition(_FALLING, Behavior.SAFE_FALL, Cause.R_FALL_HIGH)

    def _enter_stopping(
        self,
        events: set[StopEvent],
        x: SafetyInputs,
        faults: tuple[InputFault, ...],
        previous: RobotState | None = None,
    ) -> None:
        """Latch a stop; ``previous`` is the state before it (default: the current state; the
        operator's state when a fall is released into a stop condition)."""
        if previous is None:
            previous = self._state
        latched = frozenset(events)
        action, chain = stop_action(previous, latched, x.contact_chain)
        self._stop = StopStatus(
            events=latched,
            action=action,
            previous_state=previous,
            started_at=self._time,
            previous_behavior=self._holding,
            previous_return=self._holding_return,
            compliant_chain=chain,
        )
        self._stop_request = StopRequest(action, latched, chain)
        self._clear_proactive()
        self._transition(
            _STOPPING,
            Behavior.EMERGENCY_STOP,
            Cause.STOP_EVENT,
            stop_events=latched,
            stop_action=action,
            faults=faults,
        )

    def _stands_like_idle(self, stop: StopStatus, x: SafetyInputs) -> bool:
        """Whether a contact latched now meets the robot as A2 expects it (idle): the stop
        came from idle, or from locomotion and the robot stands (its A4 is done: speed at
        most the standstill speed). A person who walks into a robot that has stopped walking
        then meets compliant arms, not the servos of the walking posture."""
        if stop.previous_state is _IDLE:
            return True
        speed = x.robot_speed
        return (
            stop.previous_state is _LOCO and speed is not None and speed <= self._standstill_speed
        )

    def _latch(
        self,
        stop: StopStatus,
        new: frozenset[StopEvent],
        x: SafetyInputs,
        faults: tuple[InputFault, ...],
    ) -> None:
        added = new - stop.events
        if not added:
            return
        latched = stop.events | added
        action, chain = stop.action, stop.compliant_chain
        if StopEvent.E2 in added and self._stands_like_idle(stop, x):
            action, chain = stop_action(_IDLE, latched, x.contact_chain)
        self._stop = StopStatus(
            events=latched,
            action=action,
            previous_state=stop.previous_state,
            started_at=stop.started_at,
            previous_behavior=stop.previous_behavior,
            previous_return=stop.previous_return,
            compliant_chain=chain,
        )
        self._stop_request = StopRequest(action, latched, chain)
        self._log_event(
            EventKind.STOP_EVENT_LATCHED,
            _STOPPING,
            Behavior.EMERGENCY_STOP,
            Cause.STOP_EVENT,
            stop_events=frozenset(added),
            stop_action=action,
            faults=faults,
        )

    def _try_release(
        self,
        stop: StopStatus,
        x: SafetyInputs,
        d: float,
        d_stop: float,
        release: RobotState | None,
        pressed: bool,
    ) -> None:
        latched = stop.events
        e1_clear = _E1 not in latched or d > d_stop + self._hysteresis
        if _PROTECTIVE in latched:
            margin = x.separation_margin
            e1_clear = e1_clear and (margin is None or margin > self._hysteresis)
        needs_operator = not (latched <= _AUTO_RELEASED) or (
            _EVASION_INFEASIBLE in latched and not d > self._d_evasion + self._hysteresis
        )
        if not needs_operator:
            if not e1_clear:
                return
            if _EVASION_INFEASIBLE in latched:
                self._go_operational(_IDLE, Behavior.EMERGENCY_STOP, Cause.STOP_CLEARED)
                return
            self._resume(stop, x, d)
            return
        if release is None:
            return
        if e1_clear and release in OPERATIONAL_STATES:
            self._go_operational(release, Behavior.EMERGENCY_STOP, Cause.OPERATOR_RELEASE)
        elif pressed:
            self._log_event(
                EventKind.RELEASE_REFUSED,
                _STOPPING,
                Behavior.EMERGENCY_STOP,
                Cause.STOP_CONDITION_PRESENT,
                stop_events=latched,
            )

    def _resume(self, stop: StopStatus, x: SafetyInputs, d: float) -> None:
        """E1 release: back to the state before the stop, the interrupted behavior resumed
        unless its own release condition holds now (evasion: ``d_uo > d_evasion`` and no
        approach predicted -> idle, ``f_evasion = FALSE`` -> the stop stays,
        evasion-infeasible latched; add contact: contact established -> its initial state)."""
        behavior = stop.previous_behavior
        if behavior is Behavior.EVASION:
            if d > self._d_evasion + self._hysteresis and not x.approach_predicted:
                self._go_operational(_IDLE, Behavior.EMERGENCY_STOP, Cause.STOP_CLEARED)
                return
            if not x.f_evasion:
                self._latch(stop, frozenset({_EVASION_INFEASIBLE}), x, ())
                return
        elif behavior is Behavior.ADD_CONTACT and x.contact_established:
            assert stop.previous_return is not None
            self._go_operational(stop.previous_return, Behavior.EMERGENCY_STOP, Cause.STOP_CLEARED)
            return
        self._stop = None
        self._stop_request = None
        self._holding = stop.previous_behavior
        self._holding_return = stop.previous_return
        self._transition(
            stop.previous_state, Behavior.EMERGENCY_STOP, Cause.STOP_CLEARED, stop.events
        )
        if stop.previous_behavior is not None:
            self._log_event(
                EventKind.BEHAVIOR_STARTED,
                self._state,
                stop.previous_behavior,
                Cause.STOP_CLEARED,
            )

    def _go_operational(self, target: RobotState, behavior: Behavior, cause: Cause) -> None:
        events = self._stop.events if self._stop is not None else frozenset()
        self._stop = None
        self._stop_request = None
        self._holding = None
        self._holding_return = None
        self._transition(target, behavior, cause, events)

    def _clear_proactive(self) -> None:
        # Self-loop behaviors are ended (and logged) by the tick once the state has changed.
        self._holding = None
        self._holding_return = None

    def _transition(
        self,
        target: RobotState,
        behavior: Behavior | None,
        cause: Cause,
        stop_events: frozenset[StopEvent] = frozenset(),
        stop_action: StopAction | None = None,
        faults: tuple[InputFault, ...] = (),
    ) -> None:
        source = self._state
        assert is_allowed(source, target, behavior), (source, target, behavior)
        self._state = target
        self._log_event(
            EventKind.STATE_CHANGED,
            source,
            behavior,
            cause,
            stop_events=stop_events,
            stop_action=stop_action,
            faults=faults,
        )

    def _start(self, behavior: Behavior, cause: Cause) -> None:
        self._set_self_loop(behavior, True)
        self._log_event(EventKind.BEHAVIOR_STARTED, self._state, behavior, cause)

    def _end(self, behavior: Behavior, cause: Cause) -> None:
        self._set_self_loop(behavior, False)
        self._log_event(EventKind.BEHAVIOR_ENDED, self._state, behavior, cause)

    def _set_self_loop(self, behavior: Behavior, active: bool) -> None:
        """Turn one of the state-keeping proactive behaviors (tracking, footstep adaptation,
        scaling) on or off."""
        if behavior is Behavior.VISUAL_TRACKING:
            self._tracking = active
        elif behavior is Behavior.FOOTSTEP_ADAPTATION:
            self._footstep = active
        else:
            self._scaling = active

    def _log_event(
        self,
        kind: EventKind,
        source: RobotState,
        behavior: Behavior | None,
        cause: Cause,
        *,
        stop_events: frozenset[StopEvent] = frozenset(),
        stop_action: StopAction | None = None,
        faults: tuple[InputFault, ...] = (),
    ) -> None:
        event = SupervisorEvent(
            time=self._time,
            kind=kind,
            from_state=source,
            to_state=self._state,
            behavior=behavior,
            cause=cause,
            stop_events=stop_events,
            stop_action=stop_action,
            faults=faults,
        )
        self._log.append(event)
        self._events.append(event)


def _add(events: set[StopEvent] | None, event: StopEvent) -> set[StopEvent]:
    if events is None:
        return {event}
    events.add(event)
    return events
