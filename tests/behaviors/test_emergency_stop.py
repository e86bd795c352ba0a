"""Emergency stop (sec. 5.3, 7.3): the three thesis cases and a stop at any phase of the gait,
each a walk with [emergency_stop] run through the one loop (:mod:`coexistence.sim.studies`)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coexistence.behaviors.emergency_stop import (
    EmergencyStop,
    EmergencyStopParameters,
    StopMode,
    StopReport,
)
from coexistence.errors import LifecycleError, ParameterError
from coexistence.gait.footsteps import Footstep, PhaseKind
from coexistence.gait.ismpc import IsMpc
from coexistence.gait.ismpc.recovery import RecoveryParameters
from coexistence.gait.ismpc.stance import HeldSwingTrajectory
from coexistence.gait.lipm import LipState, propagate
from coexistence.gait.locomotion import SolveStatus, VelocityReference
from coexistence.gait.support import signed_distance, support_polygon
from coexistence.robots.nao import NAO_MPC
from coexistence.safety.requests import StopRequest
from coexistence.safety.states import StopAction
from coexistence.sim.runner import RunResult, run_scenario
from coexistence.sim.scenario import load_scenario, resolve_scenario_path
from coexistence.sim.studies import walk_scenario

TOL = 1e-6
TOLERANCES = EmergencyStopParameters()


def shipped(name: str) -> RunResult:
    return run_scenario(load_scenario(resolve_scenario_path(name)))


def report_of(run: RunResult) -> StopReport:
    assert run.stops, "the stop did not reach static balance"
    return run.stops[0]


def _check_balanced_after_trigger(run: RunResult, trigger: float) -> None:
    foot = run.robot.foot
    for tick in run.ticks:
        if tick.t >= trigger:
            assert tick.output.status is not SolveStatus.FAILED
            polygon = support_polygon(tick.output.phase, foot)
            assert signed_distance(tick.state.zmp, polygon) >= -TOL
    final = run.ticks[-1].state
    assert np.linalg.norm(final.com_velocity) <= TOLERANCES.velocity_tolerance
    assert np.linalg.norm(final.com - final.zmp) <= TOLERANCES.position_tolerance


def _new_footsteps_after(run: RunResult, t: float) -> int:
    return int(np.count_nonzero(run.recording.footsteps[:, 0] > t + 1e-9))


def test_stop_in_double_support_takes_no_step() -> None:
    run = shipped("estop_double_support")
    r = report_of(run)
    assert r is not None
    assert r.trigger_phase is PhaseKind.DOUBLE_SUPPORT and r.capture_point_inside
    assert r.steps_taken == 0 and not r.swing_held
    assert r.hold_time == pytest.approx(5.0)
    assert r.reached_static_balance and r.zmp_margin > 0.0 and r.capture_point_margin > 0.0
    assert _new_footsteps_after(run, 5.0) == 0
    assert r.time_to_stop < 2.0
    _check_balanced_after_trigger(run, 5.0)


def test_stop_in_single_support_holds_the_swing_foot_then_puts_it_back() -> None:
    run = shipped("estop_single_support")
    r = report_of(run)
    assert r.trigger_phase is PhaseKind.SINGLE_SUPPORT and r.capture_point_inside
    assert r.steps_taken == 0 and r.swing_held and r.held_phase is PhaseKind.SINGLE_SUPPORT
    assert r.hold_time == pytest.approx(7.0)
    assert r.static_time < r.end_time  # static on one foot first, then the foot comes down
    assert _new_footsteps_after(run, 7.0) == 0
    # the swing foot is in the air while held, and lands where it lifted off
    held = [k for k in run.ticks if isinstance(k.output.swing, HeldSwingTrajectory)]
    swing = held[0].output.swing
    assert isinstance(swing, HeldSwingTrajectory)
    assert swing.held_position[2] > 0.0
    static = [k for k in held if k.t <= r.static_time]
    for k in static:
        assert isinstance(k.output.swing, HeldSwingTrajectory)
        np.testing.assert_allclose(k.output.swing.evaluate(k.t)[0], swing.held_position)
    last = held[-1].output.swing
    assert isinstance(last, HeldSwingTrajectory)
    landed, _ = last.evaluate(last.landing_time)
    np.testing.assert_allclose(landed, [swing.lift_off.x, swing.lift_off.y, 0.0], atol=1e-12)
    assert swing.lift_off in r.final_support
    assert r.reached_static_balance
    _check_balanced_after_trigger(run, 7.0)


def test_fast_walk_takes_exactly_one_more_step() -> None:
    run = shipped("estop_fast")
    r = report_of(run)
    assert not r.capture_point_inside
    assert r.steps_taken == 1
    assert _new_footsteps_after(run, 5.0) == 1
    assert r.held_phase is PhaseKind.DOUBLE_SUPPORT and r.reached_static_balance
    _check_balanced_after_trigger(run, 5.0)


NAO = NAO_MPC
_PERIOD = 2 * NAO.step_duration  # a gait period: a left and a right step


@pytest.mark.parametrize("k", range(50))
def test_stop_at_any_phase_reaches_static_balance(k: int) -> None:
    """Property over the gait phase: 50 triggers evenly spread over one gait period."""
    trigger = 1.5 + k * _PERIOD / 50
    scenario = walk_scenario(
        "nao", duration=trigger + 3.0, reference=VelocityReference(0.1), stop_time=trigger
    )
    run = run_scenario(scenario)
    assert run.stops, f"no static balance after a stop at t = {trigger:.3f} s"
    r = run.stops[0]
    assert r.reached_static_balance and r.zmp_margin >= 0.0
    assert r.steps_taken <= 2
    _check_balanced_after_trigger(run, trigger)


def test_supervisor_request_and_lifecycle() -> None:
    stop = EmergencyStop(IsMpc.standing(NAO))
    assert stop.mode is StopMode.WALKING and stop.report is None
    with pytest.raises(LifecycleError, match="A4"):
        stop.handle(StopRequest(StopAction.A3, frozenset()), 1.0)
    stop.handle(StopRequest(StopAction.A4, frozenset()), 1.0)
    stop.request_stop(2.0)  # repeated requests keep the first
    assert stop.requested_time == 1.0
    with pytest.raises(ParameterError):
        EmergencyStopParameters(velocity_tolerance=0.0)


def test_a_push_beyond_the_ladder_while_stepping_to_a_stop_raises_the_fall_condition() -> None:
    """The stop steps with the IS-MPC (zero reference): its recovery ladder runs there too,
    and its fall condition is the stop's (:attr:`EmergencyStop.fall_requested`)."""
    mpc = IsMpc.standing(NAO, recovery=RecoveryParameters(fall_slack=0.0, fall_after=3))
    stop = EmergencyStop(mpc)
    state = LipState.at_rest([0.0, 0.0])
    push = round(2.2 / NAO.delta)
    stop.request_stop(push * NAO.delta)
    raised = []
    for k in range(push + 4):
        if k == push:  # 1.1 m/s from behind at the stop's first cycle
            state = LipState(state.com, state.com_velocity + np.array([1.1, 0.0]), state.zmp)
        out = stop.step(k * NAO.delta, state, VelocityReference(0.1))
        raised.append(stop.fall_requested)
        state = propagate(state, NAO.lip, out.zmp_velocity, NAO.delta)
    assert stop.mode is StopMode.STEPPING
    assert raised[push + 1] is False and raised[push + 2] is True and raised[-1] is True
    ladder = mpc.recovery
    assert ladder is not None and ladder.counts.softened_cycles == 4


def test_without_holds_on_one_foot_the_stop_finishes_the_step() -> None:
    """``hold_single_support = False`` (the JVRC-1 full body): the single-support stop of
    ``estop_single_support``, which holds the swing foot above, finishes the step instead and
    stops at its touch-down, balanced."""
    import dataclasses

    from coexistence.sim.build import build_run
    from coexistence.sim.runner import _tick
    from coexistence.sim.scenario import robot_of

    scenario = load_scenario(resolve_scenario_path("estop_single_support"))
    setup = build_run(scenario, robot_of(scenario))
    walking = setup.loop.walking
    assert walking is not None
    no_hold = dataclasses.replace(walking.stop, hold_single_support=False)
    setup.loop.walking = dataclasses.replace(walking, stop=no_hold)
    _tick(setup, scenario, None)
    (report,) = setup.loop.stats.stops
    assert report.trigger_phase is PhaseKind.SINGLE_SUPPORT and report.capture_point_inside
    assert not report.swing_held and report.held_phase is PhaseKind.DOUBLE_SUPPORT
    assert report.steps_taken == 1 and report.reached_static_balance
    with pytest.raises(ParameterError, match="hold_single_support"):
        EmergencyStopParameters(hold_single_support=1)  # type: ignore[arg-type]


def _walk_to_stop(
    finish_within: float, request: float, duration: float
) -> tuple[EmergencyStop, IsMpc, dict[int, Footstep]]:
    """A NAO-set LIP walk at 0.15 m/s with a stop requested at ``request`` (s); alongside, a
    twin IS-MPC that never stops, stepped with the same states up to the request."""
    parameters = EmergencyStopParameters(finish_step_within=finish_within)
    stop = EmergencyStop(IsMpc.standing(NAO), parameters)
    twin = IsMpc.standing(NAO)
    stop.request_stop(request)
    state = LipState.at_rest([0.0, 0.0])
    reference = VelocityReference(0.15)
    for k in range(round(duration / NAO.delta)):
        t = k * NAO.delta
        out = stop.step(t, state, reference)
        if t < request + 0.2:
            twin.step(t, state, reference)
        state = propagate(state, NAO.lip, out.zmp_velocity, NAO.delta)
    return stop, twin, stop.mpc.fixed_footsteps


def test_a_stop_close_to_a_touch_down_lets_the_step_land_where_it_was_planned() -> None:
    """``finish_step_within``: a stop requested 30 ms before a touch-down keeps the walking
    reference until that touch-down, so the landing footstep is the one a generator that
    never stops places (the twin); without it the zero reference moves that footstep."""
    probe = IsMpc.standing(NAO)
    t_request = None
    state = LipState.at_rest([0.0, 0.0])
    for k in range(400):  # find a touch-down after 2 s of walking
        t = k * NAO.delta
        remaining = probe.time_to_touchdown(t)
        if t > 2.0 and remaining is not None and abs(remaining - 0.03) < 1e-9:
            t_request = t
            break
        out = probe.step(t, state, VelocityReference(0.15))
        state = propagate(state, NAO.lip, out.zmp_velocity, NAO.delta)
    assert t_request is not None
    for finish_within, same in ((0.05, True), (0.0, False)):
        stop, twin, feet = _walk_to_stop(finish_within, t_request, t_request + 3.0)
        j = max(twin.fixed_footsteps)  # the step in progress at the request, now landed
        assert j in feet and j - 1 in twin.fixed_footsteps
        landed, planned = feet[j], twin.fixed_footsteps[j]
        gap = math.hypot(landed.x - planned.x, landed.y - planned.y)
        assert (gap < 1e-9) is same, gap
        report = stop.report
        assert report is not None and report.reached_static_balance
        assert report.trigger_time == pytest.approx(t_request)
        if same:
            assert report.steps_taken == 1 and report.trigger_phase is PhaseKind.DOUBLE_SUPPORT
    with pytest.raises(ParameterError, match="finish_step_within"):
        EmergencyStopParameters(finish_step_within=-0.1)
