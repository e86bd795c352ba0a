"""Behavior-by-behavior tests of the supervisor, one per sentence of thesis sec. 4.3.1.

docs/supervisor.md maps each sentence to the test that checks it.
"""

from __future__ import annotations

import itertools

import pytest

from coexistence.errors import ParameterError
from coexistence.safety import (
    AddContactRequest,
    Behavior,
    Cause,
    EvasionRequest,
    EventKind,
    KinematicChain,
    RobotState,
    SafeFallRequest,
    SafetyInputs,
    SafetySupervisor,
    ScaleRequest,
    StopAction,
    StopEvent,
    StopRequest,
    SupervisorConfig,
    SupervisorOutput,
    SupervisorState,
    TaskKind,
    Thresholds,
    UnexpectedObject,
    scale_factor,
)

TH = Thresholds(d_stop=0.5, d_evasion=1.2, d_footstep=1.5, d_track=3.0)
IDLE, MANIP, LOCO = RobotState.IDLE, RobotState.MANIPULATION, RobotState.LOCOMOTION
FALLING, STOPPING = RobotState.FALLING, RobotState.STOPPING


class Driver:
    """Feeds a supervisor at 100 Hz with defaults for every input not given."""

    def __init__(self, config: SupervisorConfig | None = None) -> None:
        self.sup = SafetySupervisor(config or SupervisorConfig(thresholds=TH))
        self.t = 0.0

    def tick(self, **kw: object) -> SupervisorOutput:
        values: dict[str, object] = {"d_uo": 5.0, "r_fall": 0.0, "l_battery": 1.0}
        values.update(kw)
        out = self.sup.tick(SafetyInputs(timestamp=self.t, **values))  # type: ignore[arg-type]
        self.t += 0.01
        return out

    def hold(self, n: int, **kw: object) -> SupervisorOutput:
        out = self.tick(**kw)
        for _ in range(n - 1):
            out = self.tick(**kw)
        return out


@pytest.fixture
def drv() -> Driver:
    return Driver()


def to_state(drv: Driver, state: RobotState) -> None:
    task = {IDLE: TaskKind.NONE, MANIP: TaskKind.MANIPULATION, LOCO: TaskKind.WALKING_GOAL}[state]
    assert drv.hold(2, task=task).state is state


# ---------------------------------------------------------------------------- safe fall
@pytest.mark.parametrize("start", [IDLE, MANIP, LOCO, STOPPING])
def test_safe_fall_triggers_from_any_state(drv: Driver, start: RobotState) -> None:
    if start is STOPPING:
        assert drv.tick(d_uo=0.2).state is STOPPING
    else:
        to_state(drv, start)
    out = drv.tick(r_fall=0.71, d_uo=0.2 if start is STOPPING else 5.0)
    assert out.state is FALLING
    assert out.behaviors == {Behavior.SAFE_FALL}
    assert out.requests == (SafeFallRequest(),)


def test_safe_fall_not_triggered_at_or_below_threshold(drv: Driver) -> None:
    assert drv.tick(r_fall=0.7).state is IDLE


def test_safe_fall_released_only_by_operator_to_the_state_given(drv: Driver) -> None:
    drv.tick(r_fall=0.9)
    # Risk gone, task changes, obstacle gone: still falling.
    assert drv.hold(50, r_fall=0.0, task=TaskKind.MANIPULATION).state is FALLING
    out = drv.tick(operator_release=LOCO, task=TaskKind.MANIPULATION)
    assert out.state is LOCO
    (event,) = [e for e in out.events if e.kind is EventKind.STATE_CHANGED]
    assert event.cause is Cause.OPERATOR_RELEASE and event.behavior is Behavior.SAFE_FALL


@pytest.mark.parametrize(("release", "action"), [(IDLE, StopAction.A1), (LOCO, StopAction.A4)])
def test_fall_release_with_a_person_inside_d_stop_goes_straight_to_stopping(
    drv: Driver, release: RobotState, action: StopAction
) -> None:
    """Regression (issue 20, first release gap): an operator release of falling while
    d_uo < d_stop went to idle, or to locomotion with footstep adaptation and scaling, and the
    stop came a tick later. The released state is checked like any other."""
    drv.tick(r_fall=0.9)
    out = drv.tick(operator_release=release, d_uo=0.3, task=TaskKind.WALKING_GOAL)
    assert out.state is STOPPING
    assert out.behaviors == {Behavior.EMERGENCY_STOP}
    request = out.request(StopRequest)
    assert request is not None and request.events == {StopEvent.E1}
    assert request.action is action, "the action of the operator's state"
    (event,) = [e for e in out.events if e.kind is EventKind.STATE_CHANGED]
    assert (event.from_state, event.to_state) == (FALLING, STOPPING)
    assert event.behavior is Behavior.EMERGENCY_STOP
    snap = drv.sup.snapshot()
    assert snap.stop is not None and snap.stop.previous_state is release
    # E1 released: back to the operator's state.
    assert drv.tick(d_uo=5.0, task=TaskKind.WALKING_GOAL).state is release


@pytest.mark.parametrize(
    ("kw", "event"), [({"f_uc": True}, StopEvent.E2), ({"l_battery": 0.05}, StopEvent.E3)]
)
def test_fall_release_with_e2_or_e3_present_goes_to_stopping(
    drv: Driver, kw: dict[str, object], event: StopEvent
) -> None:
    drv.tick(r_fall=0.9)
    out = drv.tick(operator_release=MANIP, **kw)
    assert out.state is STOPPING
    request = out.request(StopRequest)
    assert request is not None and request.events == {event}
    assert request.action is StopAction.A3
    assert drv.hold(3).state is STOPPING, "E2/E3 wait for the operator"


def test_safe_fall_release_refused_while_risk_still_high(drv: Driver) -> None:
    drv.tick(r_fall=0.9)
    out = drv.tick(r_fall=0.9, operator_release=IDLE)
    assert out.state is FALLING
    assert [e.kind for e in out.events] == [EventKind.RELEASE_REFUSED]


def test_safe_fall_preempts_emergency_stop_in_the_same_tick(drv: Driver) -> None:
    out = drv.tick(r_fall=0.9, d_uo=0.1, f_uc=True, l_battery=0.0)
    assert out.state is FALLING


def test_no_emergency_stop_while_falling(drv: Driver) -> None:
    drv.tick(r_fall=0.9)
    out = drv.hold(5, r_fall=0.9, d_uo=0.1, f_uc=True)
    assert out.state is FALLING and out.behaviors == {Behavior.SAFE_FALL}


# ------------------------------------------------------------------------ emergency stop
@pytest.mark.parametrize(
    ("kw", "event"),
    [
        ({"d_uo": 0.49}, StopEvent.E1),
        ({"f_uc": True}, StopEvent.E2),
        ({"l_battery": 0.1}, StopEvent.E3),
    ],
)
@pytest.mark.parametrize("start", [IDLE, MANIP, LOCO])
def test_each_event_independently_triggers_a_stop(
    drv: Driver, start: RobotState, kw: dict[str, object], event: StopEvent
) -> None:
    to_state(drv, start)
    task = drv.sup.snapshot().state
    out = drv.tick(
        **kw,
        task={IDLE: TaskKind.NONE, MANIP: TaskKind.MANIPULATION}.get(task, TaskKind.WALKING_GOAL),
    )
    assert out.state is STOPPING
    request = out.request(StopRequest)
    assert request is not None and request.events == {event}


def test_e1_needs_d_uo_strictly_below_d_stop(drv: Driver) -> None:
    assert drv.tick(d_uo=0.5).state is IDLE


@pytest.mark.parametrize(
    ("start", "kw", "action"),
    [
        (IDLE, {"d_uo": 0.3}, StopAction.A1),
        (IDLE, {"l_battery": 0.1}, StopAction.A1),
        (IDLE, {"f_uc": True}, StopAction.A2),
        (MANIP, {"d_uo": 0.3}, StopAction.A3),
        (MANIP, {"f_uc": True}, StopAction.A3),
        (MANIP, {"l_battery": 0.1}, StopAction.A3),
        (LOCO, {"d_uo": 0.3}, StopAction.A4),
        (LOCO, {"f_uc": True}, StopAction.A4),
        (LOCO, {"l_battery": 0.1}, StopAction.A4),
    ],
)
def test_stop_action_depends_on_previous_state_and_event(
    drv: Driver, start: RobotState, kw: dict[str, object], action: StopAction
) -> None:
    to_state(drv, start)
    task = {IDLE: TaskKind.NONE, MANIP: TaskKind.MANIPULATION, LOCO: TaskKind.WALKING_GOAL}[start]
    request = drv.tick(task=task, **kw).request(StopRequest)
    assert request is not None and request.action is action


def test_a2_lowers_stiffness_on_upper_body_chain_else_holds_pose(drv: Driver) -> None:
    request = drv.tick(f_uc=True, contact_chain=KinematicChain.RIGHT_ARM).request(StopRequest)
    assert request == StopRequest(
        StopAction.A2, frozenset({StopEvent.E2}), KinematicChain.RIGHT_ARM
    )
    other = Driver()
    request = other.tick(f_uc=True, contact_chain=KinematicChain.LEFT_LEG).request(StopRequest)
    assert request is not None and request.compliant_chain is None


@pytest.mark.parametrize("start", [IDLE, MANIP, LOCO])
def test_e1_released_when_d_uo_above_d_stop_to_previous_state(
    drv: Driver, start: RobotState
) -> None:
    to_state(drv, start)
    task = {IDLE: TaskKind.NONE, MANIP: TaskKind.MANIPULATION, LOCO: TaskKind.WALKING_GOAL}[start]
    drv.tick(d_uo=0.3, task=task)
    assert drv.tick(d_uo=0.5, task=task).state is STOPPING  # at the threshold: still latched
    assert drv.tick(d_uo=0.51, task=task).state is start


@pytest.mark.parametrize("kw", [{"f_uc": True}, {"l_battery": 0.1}])
def test_e2_e3_released_only_by_operator(drv: Driver, kw: dict[str, object]) -> None:
    drv.tick(**kw)
    out = drv.hold(100, d_uo=5.0)  # condition gone: still latched
    assert out.state is STOPPING
    refused = drv.tick(operator_release=MANIP, **kw)  # condition still present
    assert refused.state is STOPPING
    assert [e.kind for e in refused.events] == [EventKind.RELEASE_REFUSED]
    drv.tick()
    assert drv.tick(operator_release=MANIP, task=TaskKind.MANIPULATION).state is MANIP


def test_stop_latches_further_events(drv: Driver) -> None:
    drv.tick(d_uo=0.3)
    out = drv.tick(d_uo=0.3, f_uc=True, contact_chain=KinematicChain.HEAD)
    assert [e.kind for e in out.events] == [EventKind.STOP_EVENT_LATCHED]
    request = out.request(StopRequest)
    assert request is not None
    assert request.events == {StopEvent.E1, StopEvent.E2}
    assert request.action is StopAction.A2  # idle + E2
    assert drv.hold(10, d_uo=5.0).state is STOPPING  # E1 cleared, E2 still needs the operator
    assert drv.tick(operator_release=IDLE).state is IDLE


# ------------------------------------------------------------------------------ evasion
def test_evasion_triggers_in_idle_on_approach(drv: Driver) -> None:
    drv.tick(d_uo=2.0)
    out = drv.tick(d_uo=1.1)  # rate estimated from the history: negative
    assert out.state is LOCO and Behavior.EVASION in out.behaviors
    assert isinstance(out.request(EvasionRequest), EvasionRequest)


def test_evasion_needs_a_negative_rate(drv: Driver) -> None:
    assert drv.tick(d_uo=1.0, d_uo_rate=0.0).state is IDLE
    assert drv.tick(d_uo=1.0, d_uo_rate=0.2).state is IDLE
    assert drv.tick(d_uo=1.0, d_uo_rate=-0.2).state is LOCO


def test_evasion_needs_d_uo_in_the_evasion_area(drv: Driver) -> None:
    assert drv.tick(d_uo=1.2, d_uo_rate=-1.0).state is IDLE  # at d_evasion
    assert drv.tick(d_uo=0.5, d_uo_rate=-1.0).state is IDLE  # at d_stop: neither E1 nor evasion


@pytest.mark.parametrize("start", [MANIP, LOCO])
def test_evasion_never_starts_outside_idle(drv: Driver, start: RobotState) -> None:
    to_state(drv, start)
    task = TaskKind.MANIPULATION if start is MANIP else TaskKind.WALKING_GOAL
    out = drv.tick(d_uo=1.0, d_uo_rate=-1.0, task=task)
    assert out.state is start and Behavior.EVASION not in out.behaviors


def test_evasion_released_to_idle_when_out_of_area(drv: Driver) -> None:
    drv.tick(d_uo=1.0, d_uo_rate=-1.0)
    assert drv.tick(d_uo=1.2, d_uo_rate=1.0).state is LOCO  # at d_evasion: not released
    out = drv.tick(d_uo=1.21, d_uo_rate=1.0)
    assert out.state is IDLE and Behavior.EVASION not in out.behaviors


def test_evasion_infeasible_invokes_emergency_stop(drv: Driver) -> None:
    drv.tick(d_uo=1.0, d_uo_rate=-1.0)
    out = drv.tick(d_uo=1.0, d_uo_rate=-1.0, f_evasion=False)
    assert out.state is STOPPING
    request = out.request(StopRequest)
    assert request is not None and request.events == {StopEvent.EVASION_INFEASIBLE}
    assert request.action is StopAction.A4
    assert drv.tick(d_uo=1.1).state is STOPPING
    assert drv.tick(d_uo=1.3).state is IDLE


def test_e1_interrupting_evasion_resumes_it_on_release(drv: Driver) -> None:
    drv.tick(d_uo=1.0, d_uo_rate=-1.0)
    assert drv.tick(d_uo=0.3, d_uo_rate=-1.0).state is STOPPING
    out = drv.tick(d_uo=0.8, d_uo_rate=1.0)
    assert out.state is LOCO and Behavior.EVASION in out.behaviors


def test_evasion_not_resumed_after_e1_release_when_outside_the_evasion_area(
    drv: Driver,
) -> None:
    """Regression (issue 20, second release gap): the E1 release resumed the interrupted
    evasion although d_uo > d_evasion already held, a behavior active while released."""
    drv.tick(d_uo=1.0, d_uo_rate=-1.0)
    assert drv.tick(d_uo=0.3, d_uo_rate=-1.0).state is STOPPING
    out = drv.tick(d_uo=2.0, d_uo_rate=1.0)  # E1 cleared and out of the evasion area
    assert out.state is IDLE
    assert Behavior.EVASION not in out.behaviors
    (event,) = [e for e in out.events if e.kind is EventKind.STATE_CHANGED]
    assert (event.from_state, event.to_state) == (STOPPING, IDLE)
    assert event.cause is Cause.STOP_CLEARED


def test_evasion_not_resumed_after_e1_release_when_infeasible(drv: Driver) -> None:
    """The resumption reads the evasion's other release, f_evasion = FALSE: the stop stays,
    evasion-infeasible latched, released to idle once d_uo > d_evasion."""
    drv.tick(d_uo=1.0, d_uo_rate=-1.0)
    drv.tick(d_uo=0.3, d_uo_rate=-1.0)
    out = drv.tick(d_uo=1.0, d_uo_rate=1.0, f_evasion=False)
    assert out.state is STOPPING
    request = out.request(StopRequest)
    assert request is not None
    assert request.events == {StopEvent.E1, StopEvent.EVASION_INFEASIBLE}
    assert drv.tick(d_uo=1.1).state is STOPPING
    assert drv.tick(d_uo=1.3).state is IDLE


def test_evasion_not_started_when_already_infeasible(drv: Driver) -> None:
    """Regression (found by the property streams after the model check widened its inputs):
    the evasion trigger with f_evasion = FALSE in the same tick started an evasion whose
    release already held. Its release state, stopping, comes instead."""
    out = drv.tick(d_uo=1.0, d_uo_rate=-1.0, f_evasion=False)
    assert out.state is STOPPING and Behavior.EVASION not in out.behaviors
    request = out.request(StopRequest)
    assert request is not None and request.events == {StopEvent.EVASION_INFEASIBLE}
    assert request.action is StopAction.A1
    assert drv.tick(d_uo=1.1).state is STOPPING
    assert drv.tick(d_uo=1.3).state is IDLE, "released like the evasion: d_uo > d_evasion"


def test_early_evasion_on_a_predicted_approach_inside_d_track(drv: Driver) -> None:
    """The early trigger: idle, d_stop < d_uo < d_track, an approach predicted and a feasible
    maneuver start the evasion, whatever the rate; beyond d_track or infeasible it does not."""
    assert drv.tick(d_uo=3.1, approach_predicted=True).state is IDLE  # beyond d_track
    assert drv.tick(d_uo=2.5, approach_predicted=True, f_evasion=False).state is IDLE
    out = drv.tick(d_uo=2.5, d_uo_rate=0.0, approach_predicted=True)
    assert out.state is LOCO and Behavior.EVASION in out.behaviors
    (event,) = [e for e in out.events if e.kind is EventKind.STATE_CHANGED]
    assert event.cause is Cause.APPROACH_PREDICTED


def test_early_evasion_released_once_no_approach_is_predicted(drv: Driver) -> None:
    drv.tick(d_uo=2.5, approach_predicted=True)
    assert drv.tick(d_uo=2.4, approach_predicted=True).state is LOCO  # held beyond d_evasion
    out = drv.tick(d_uo=2.4)
    assert out.state is IDLE and Behavior.EVASION not in out.behaviors
    drv.tick(d_uo=2.0, approach_predicted=True)
    assert drv.tick(d_uo=1.0).state is LOCO, "inside d_evasion the thesis release holds it"
    assert drv.tick(d_uo=1.3).state is IDLE


def test_early_evasion_never_starts_outside_idle(drv: Driver) -> None:
    to_state(drv, LOCO)
    out = drv.tick(d_uo=2.5, approach_predicted=True, task=TaskKind.WALKING_GOAL)
    assert Behavior.EVASION not in out.behaviors


def test_evasion_resumed_after_e1_while_an_approach_is_predicted(drv: Driver) -> None:
    drv.tick(d_uo=2.5, approach_predicted=True)
    assert drv.tick(d_uo=0.3, approach_predicted=True).state is STOPPING
    out = drv.tick(d_uo=2.0, approach_predicted=True)
    assert out.state is LOCO and Behavior.EVASION in out.behaviors
    drv.tick(d_uo=0.3)
    assert drv.tick(d_uo=2.0).state is IDLE, "no approach predicted: released to idle"


def test_a_bad_approach_prediction_is_an_input_fault(drv: Driver) -> None:
    out = drv.tick(d_uo=2.5, approach_predicted=None)
    assert out.state is STOPPING and out.faults
    assert out.faults[0].channel.value == "approach_predicted"


def test_add_contact_not_resumed_after_e1_release_when_established(drv: Driver) -> None:
    """The add-contact resumption reads its release: with the contact in place, back to the
    initial state."""
    out = drv.tick(r_fall=0.5, f_cs=True)
    assert out.state is MANIP and Behavior.ADD_CONTACT in out.behaviors
    assert drv.tick(d_uo=0.3, r_fall=0.5, f_cs=True).state is STOPPING
    out = drv.tick(d_uo=5.0, r_fall=0.5, f_cs=True, contact_established=True)
    assert out.state is IDLE and Behavior.ADD_CONTACT not in out.behaviors


# ----------------------------------------------------------------------- visual tracking
def test_visual_tracking_in_idle_within_the_tracking_area(drv: Driver) -> None:
    assert Behavior.VISUAL_TRACKING not in drv.tick(d_uo=3.0).behaviors  # at d_track
    out = drv.tick(d_uo=2.9)
    assert Behavior.VISUAL_TRACKING in out.behaviors and out.state is IDLE
    # Inside the evasion area without approaching: no evasion, tracking is kept.
    assert Behavior.VISUAL_TRACKING in drv.tick(d_uo=1.0, d_uo_rate=0.0).behaviors
    # Released only when d_uo > d_track.
    assert Behavior.VISUAL_TRACKING in drv.tick(d_uo=3.0).behaviors
    assert Behavior.VISUAL_TRACKING not in drv.tick(d_uo=3.01).behaviors


@pytest.mark.parametrize("start", [MANIP, LOCO])
def test_visual_tracking_never_in_manipulation_or_locomotion(
    drv: Driver, start: RobotState
) -> None:
    to_state(drv, start)
    task = TaskKind.MANIPULATION if start is MANIP else TaskKind.WALKING_GOAL
    out = drv.tick(d_uo=2.0, task=task)
    assert Behavior.VISUAL_TRACKING not in out.behaviors


def test_visual_tracking_ends_when_idle_is_left(drv: Driver) -> None:
    drv.tick(d_uo=2.0)
    out = drv.tick(d_uo=2.0, task=TaskKind.MANIPULATION)
    assert out.state is MANIP and Behavior.VISUAL_TRACKING not in out.behaviors
    assert any(e.cause is Cause.STATE_LEFT for e in out.events)


# ---------------------------------------------------------------------- footstep adaptation
def test_footstep_adaptation_in_locomotion_below_d_footstep(drv: Driver) -> None:
    to_state(drv, LOCO)
    walk = TaskKind.WALKING_GOAL
    assert Behavior.FOOTSTEP_ADAPTATION not in drv.tick(d_uo=1.5, task=walk).behaviors
    assert Behavior.FOOTSTEP_ADAPTATION in drv.tick(d_uo=1.4, task=walk).behaviors
    out = drv.tick(d_uo=1.51, task=walk)
    assert Behavior.FOOTSTEP_ADAPTATION not in out.behaviors and out.state is LOCO


def test_footstep_adaptation_released_when_adapted(drv: Driver) -> None:
    to_state(drv, LOCO)
    walk = TaskKind.WALKING_GOAL
    drv.tick(d_uo=1.4, task=walk)
    out = drv.tick(d_uo=1.4, task=walk, footsteps_adapted=True)
    assert Behavior.FOOTSTEP_ADAPTATION not in out.behaviors and out.state is LOCO


@pytest.mark.parametrize("start", [IDLE, MANIP])
def test_footstep_adaptation_only_in_locomotion(drv: Driver, start: RobotState) -> None:
    to_state(drv, start)
    task = TaskKind.MANIPULATION if start is MANIP else TaskKind.NONE
    assert Behavior.FOOTSTEP_ADAPTATION not in drv.tick(d_uo=1.4, task=task).behaviors


# -------------------------------------------------------------------- velocity/force scaling
@pytest.mark.parametrize("start", [MANIP, LOCO])
def test_scaling_in_manipulation_or_locomotion(drv: Driver, start: RobotState) -> None:
    to_state(drv, start)
    task = TaskKind.MANIPULATION if start is MANIP else TaskKind.WALKING_GOAL
    out = drv.tick(d_uo=1.0, task=task)
    assert out.state is start and Behavior.VELOCITY_FORCE_SCALING in out.behaviors
    request = out.request(ScaleRequest)
    assert request is not None and request.factor == pytest.approx(0.5)
    out = drv.tick(d_uo=1.51, task=task)
    assert Behavior.VELOCITY_FORCE_SCALING not in out.behaviors and out.scale_factor == 1.0


def _objects(*items: tuple[float, bool]) -> tuple[UnexpectedObject, ...]:
    """Objects at the given (distance m, static) on the x axis, closest first."""
    return tuple(UnexpectedObject(d, (d, 0.0, 0.0), static=s) for d, s in sorted(items))


@pytest.mark.parametrize("start", [MANIP, LOCO])
def test_scaling_reads_the_closest_object_not_marked_static(drv: Driver, start: RobotState) -> None:
    to_state(drv, start)
    task = TaskKind.MANIPULATION if start is MANIP else TaskKind.WALKING_GOAL
    # a static object at 0.8 m (would give 0.3) and a person at 1.25 m: (1.25 - 0.5) / 1.0
    out = drv.tick(d_uo=0.8, task=task, objects=_objects((0.8, True), (1.25, False)))
    assert out.state is start and Behavior.VELOCITY_FORCE_SCALING in out.behaviors
    assert out.scale_factor == pytest.approx(0.75)
    # only the static object inside d_scale: no scaling, but footstep adaptation/E1 still see it
    out = drv.tick(d_uo=0.8, task=task, objects=_objects((0.8, True), (2.0, False)))
    assert Behavior.VELOCITY_FORCE_SCALING not in out.behaviors and out.scale_factor == 1.0
    out = drv.tick(d_uo=0.4, task=task, objects=_objects((0.4, True)))
    assert out.state is STOPPING  # E1 acts on a static object too


def test_scaling_on_static_objects_when_configured() -> None:
    drv = Driver(SupervisorConfig(thresholds=TH, scale_static_objects=True))
    to_state(drv, LOCO)
    out = drv.tick(d_uo=0.8, task=TaskKind.WALKING_GOAL, objects=_objects((0.8, True)))
    assert out.scale_factor == pytest.approx(0.3)


def test_scale_static_objects_must_be_a_bool() -> None:
    with pytest.raises(ParameterError, match="scale_static_objects must be a bool"):
        SupervisorConfig(scale_static_objects=1)  # type: ignore[arg-type]


def test_no_scaling_in_idle(drv: Driver) -> None:
    out = drv.tick(d_uo=1.3, d_uo_rate=0.0)
    assert Behavior.VELOCITY_FORCE_SCALING not in out.behaviors and out.scale_factor == 1.0


def test_scale_law_is_continuous_and_one_outside_d_scale() -> None:
    assert scale_factor(2.0, 0.5, 1.5) == 1.0
    assert scale_factor(1.5, 0.5, 1.5) == 1.0
    assert scale_factor(1.0, 0.5, 1.5) == pytest.approx(0.5)
    assert scale_factor(0.5, 0.5, 1.5, floor=0.2) == 0.2
    assert scale_factor(1.5 - 1e-9, 0.5, 1.5) == pytest.approx(1.0)
    values = [scale_factor(0.4 + 0.001 * k, 0.5, 1.5, 0.1) for k in range(1300)]
    assert all(0.1 <= v <= 1.0 for v in values)
    assert max(abs(a - b) for a, b in itertools.pairwise(values)) < 0.002


# ----------------------------------------------------------------------------- add contact
@pytest.mark.parametrize("start", [IDLE, MANIP])
def test_add_contact_from_idle_or_manipulation_back_to_initial_state(
    drv: Driver, start: RobotState
) -> None:
    to_state(drv, start)
    task = TaskKind.MANIPULATION if start is MANIP else TaskKind.NONE
    out = drv.tick(r_fall=0.5, f_cs=True, task=task)
    assert out.state is MANIP and Behavior.ADD_CONTACT in out.behaviors
    assert isinstance(out.request(AddContactRequest), AddContactRequest)
    assert drv.hold(20, r_fall=0.1, task=task).state is MANIP  # held until established
    out = drv.tick(r_fall=0.5, f_cs=True, task=task, contact_established=True)
    assert out.state is start and Behavior.ADD_CONTACT not in out.behaviors


def test_add_contact_needs_moderate_risk_and_surface(drv: Driver) -> None:
    assert drv.tick(r_fall=0.5, f_cs=False).state is IDLE
    assert drv.tick(r_fall=0.3, f_cs=True).state is IDLE  # at r_fall_low
    assert drv.tick(r_fall=0.7, f_cs=True).state is IDLE  # at r_fall_high


def test_add_contact_never_in_locomotion(drv: Driver) -> None:
    to_state(drv, LOCO)
    out = drv.tick(r_fall=0.5, f_cs=True, task=TaskKind.WALKING_GOAL)
    assert out.state is LOCO and Behavior.ADD_CONTACT not in out.behaviors


def test_add_contact_has_priority_over_evasion(drv: Driver) -> None:
    out = drv.tick(r_fall=0.5, f_cs=True, d_uo=1.0, d_uo_rate=-1.0)
    assert out.state is MANIP and Behavior.ADD_CONTACT in out.behaviors


# --------------------------------------------------------------------------- nominal task
def test_state_follows_the_task_when_no_behavior_holds_it(drv: Driver) -> None:
    assert drv.tick(task=TaskKind.WALKING_GOAL).state is LOCO
    assert drv.tick(task=TaskKind.REFERENCE_VELOCITY).state is LOCO
    assert drv.tick(task=TaskKind.MANIPULATION).state is MANIP
    out = drv.tick(task=TaskKind.NONE)
    assert out.state is IDLE
    (event,) = out.events
    assert event.behavior is None and event.cause is Cause.TASK_CHANGED


def test_task_change_waits_for_a_holding_behavior(drv: Driver) -> None:
    drv.tick(d_uo=1.0, d_uo_rate=-1.0)
    assert drv.tick(d_uo=1.0, task=TaskKind.MANIPULATION).state is LOCO  # evading
    assert drv.tick(d_uo=2.0, task=TaskKind.MANIPULATION).state is IDLE  # release state
    assert drv.tick(d_uo=2.0, task=TaskKind.MANIPULATION).state is MANIP  # then the task


# ------------------------------------------------------------------- standstill and logging
def test_motion_while_stopped_is_a_fault_needing_the_operator() -> None:
    drv = Driver(SupervisorConfig(thresholds=TH, standstill_timeout=0.5))
    drv.tick(task=TaskKind.WALKING_GOAL)
    drv.tick(d_uo=0.3, robot_speed=0.3, task=TaskKind.WALKING_GOAL)
    out = drv.hold(49, d_uo=0.3, robot_speed=0.3, task=TaskKind.WALKING_GOAL)
    assert not out.events  # within the allowed stopping time
    out = drv.tick(d_uo=0.3, robot_speed=0.3, task=TaskKind.WALKING_GOAL)
    assert [e.kind for e in out.events] == [EventKind.STOP_EVENT_LATCHED]
    assert drv.hold(5, d_uo=5.0, robot_speed=0.0, task=TaskKind.WALKING_GOAL).state is STOPPING
    assert drv.tick(operator_release=LOCO, task=TaskKind.WALKING_GOAL).state is LOCO


def test_standstill_reached_in_time_is_not_a_fault() -> None:
    drv = Driver(SupervisorConfig(thresholds=TH, standstill_timeout=0.5))
    drv.tick(d_uo=0.3, robot_speed=0.3)
    drv.hold(30, d_uo=0.3, robot_speed=0.3)
    out = drv.hold(100, d_uo=0.3, robot_speed=0.01)
    assert not out.events
    assert drv.tick(d_uo=1.0).state is IDLE


def test_log_only_on_transitions(drv: Driver) -> None:
    drv.tick(d_uo=2.0)
    n = len(drv.sup.event_log)
    out = drv.hold(100, d_uo=2.0)
    assert not out.events and len(drv.sup.event_log) == n


def test_every_transition_has_its_cause(drv: Driver) -> None:
    drv.tick(d_uo=0.3)
    (event,) = [e for e in drv.sup.event_log if e.kind is EventKind.STATE_CHANGED]
    assert event.cause is Cause.STOP_EVENT
    assert event.stop_events == {StopEvent.E1} and event.stop_action is StopAction.A1
    assert "E1" in event.describe() and "A1" in event.describe()


# ------------------------------------------------------------------------- memory snapshot
def test_restore_rejects_inconsistent_memory() -> None:
    with pytest.raises(ParameterError, match="visual_tracking"):
        SupervisorState(LOCO, frozenset({Behavior.VISUAL_TRACKING}))
    with pytest.raises(ParameterError, match="stop must be given"):
        SupervisorState(STOPPING, frozenset({Behavior.EMERGENCY_STOP}))
    with pytest.raises(ParameterError, match="holding_return"):
        SupervisorState(LOCO, frozenset({Behavior.EVASION}))


def test_snapshot_round_trip(drv: Driver) -> None:
    drv.tick(d_uo=1.0, d_uo_rate=-1.0)
    snap = drv.sup.snapshot()
    other = SafetySupervisor(SupervisorConfig(thresholds=TH), initial=snap)
    assert other.snapshot() == snap
    assert other.state is LOCO and Behavior.EVASION in other.behaviors


# ------------------------------------------------------------------ inputs of the wrong type
@pytest.mark.parametrize(
    "kw",
    [
        {"d_uo": "far"},
        {"d_uo": [2.0]},
        {"d_uo": {"d": 2.0}},
        {"d_uo": True},
        {"r_fall": "low"},
        {"l_battery": [0.9]},
        {"d_uo_rate": {}},
        {"f_uc": None},
        {"f_cs": "no"},
        {"f_evasion": None},
        {"contact_established": None},
        {"footsteps_adapted": "yes"},
        {"operator_release": [IDLE]},
        {"task": {"kind": "walk"}},
        {"objects": ["person"]},
        {"contact_surface": 3.0},
        {"robot_speed": "fast"},
    ],
    ids=lambda kw: ",".join(f"{k}={v!r}" for k, v in kw.items()),
)
@pytest.mark.parametrize("start", [IDLE, MANIP, LOCO])
def test_wrong_type_inputs_stop_logged_once_and_never_raise(
    drv: Driver, start: RobotState, kw: dict[str, object]
) -> None:
    to_state(drv, start)
    task = {IDLE: TaskKind.NONE, MANIP: TaskKind.MANIPULATION, LOCO: TaskKind.WALKING_GOAL}[start]
    values = {"task": task, **kw}
    outs = [drv.tick(**values) for _ in range(5)]
    assert all(out.state is STOPPING and out.faults for out in outs)
    request = outs[0].request(StopRequest)
    assert request is not None and StopEvent.INPUT_FAULT in request.events
    expected = {IDLE: StopAction.A1, MANIP: StopAction.A3, LOCO: StopAction.A4}[start]
    assert request.action is expected
    logged = [e for out in outs for e in out.events if e.kind is EventKind.FAULT_DETECTED]
    assert len(logged) == 1, "a persisting fault is logged once"
    # Fault gone: still stopped until the operator releases.
    assert drv.hold(3, task=task).state is STOPPING
    assert drv.tick(operator_release=start, task=task).state is start


def test_a_bool_distance_is_not_one_metre(drv: Driver) -> None:
    """d_uo = True was read as 1.0 m (inside the evasion area, outside d_stop)."""
    out = drv.tick(d_uo=True, d_uo_rate=-1.0)
    assert out.state is STOPPING and Behavior.EVASION not in out.behaviors
    assert out.request(EvasionRequest) is None


def test_a_missing_contact_flag_is_a_fault_not_no_contact(drv: Driver) -> None:
    out = drv.tick(f_uc=None)
    assert out.state is STOPPING
    assert [f.kind.value for f in out.faults] == ["missing"]


def test_a_faulty_fall_release_is_refused_without_raising(drv: Driver) -> None:
    drv.tick(r_fall=0.9)
    out = drv.tick(operator_release={"state": "idle"})
    assert out.state is FALLING and out.faults


def test_tick_rejects_what_is_not_a_sample(drv: Driver) -> None:
    with pytest.raises(ParameterError, match="SafetyInputs"):
        drv.sup.tick({"d_uo": 1.0})  # type: ignore[arg-type]
