"""Invariants of sec. 4.3.1 checked on one tick (shared by the exhaustive and property tests)."""

from __future__ import annotations

from coexistence.safety import (
    OPERATIONAL_STATES,
    OPERATOR_RELEASED_EVENTS,
    Behavior,
    EventKind,
    RobotState,
    SafetyInputs,
    StopAction,
    StopEvent,
    StopRequest,
    SupervisorOutput,
    SupervisorState,
    Thresholds,
    is_allowed,
)

ID, M, L = RobotState.IDLE, RobotState.MANIPULATION, RobotState.LOCOMOTION
F, S = RobotState.FALLING, RobotState.STOPPING
EV, AC = Behavior.EVASION, Behavior.ADD_CONTACT
TR, FS, SC = Behavior.VISUAL_TRACKING, Behavior.FOOTSTEP_ADAPTATION, Behavior.VELOCITY_FORCE_SCALING

#: Thresholds of the checks (d_evasion < d_footstep so that every area is distinct).
TH = Thresholds(d_stop=0.5, d_evasion=1.2, d_footstep=1.5, d_track=3.0)


def expected_action(previous: RobotState, x: SafetyInputs) -> StopAction:
    if previous is ID:
        return StopAction.A2 if x.f_uc else StopAction.A1
    return StopAction.A3 if previous is M else StopAction.A4


def check_case(
    snap: SupervisorState, x: SafetyInputs, out: SupervisorOutput, after: SupervisorState
) -> None:
    d, r = x.d_uo, x.r_fall
    assert d is not None and r is not None and x.l_battery is not None
    pre, post = snap.state, out.state
    stop_condition = d < TH.d_stop or x.f_uc or x.l_battery < TH.l_battery_low

    # Structure of the output.
    assert out.behaviors == after.behaviors
    if post is F:
        assert out.behaviors == {Behavior.SAFE_FALL}
    if post is S:
        assert out.behaviors == {Behavior.EMERGENCY_STOP}
        assert isinstance(out.requests[0], StopRequest)
    if TR in out.behaviors:
        assert post is ID, "visual tracking is never active in manipulation or locomotion"
    if SC in out.behaviors:
        assert post in (M, L)
        assert 0.0 <= out.scale_factor <= 1.0
        assert (out.scale_factor < 1.0) == (d < TH.scale_distance)
    else:
        assert out.scale_factor == 1.0
    if FS in out.behaviors:
        assert post is L
    if EV in out.behaviors:
        assert post is L
    if AC in out.behaviors:
        assert post is M

    # Safe fall: any state, r_fall > r_fall_high; left only by the operator.
    if r > TH.r_fall_high:
        assert post is F
    if pre is F:
        if x.operator_release is not None and r <= TH.r_fall_high:
            assert post is x.operator_release
        else:
            assert post is F, "falling is left only by the operator"

    # Emergency stop: from any state but falling, in the same tick.
    if pre is not F and stop_condition:
        assert post in (S, F), "E1/E2/E3 lead to stopping (or falling) in the same tick"
    if pre in OPERATIONAL_STATES and post is S:
        assert after.stop is not None
        assert after.stop.previous_state is pre
        if stop_condition:
            assert after.stop.action is expected_action(pre, x)
        if pre is ID and x.f_uc:
            chain = x.contact_chain
            expected_chain = chain if chain is not None and chain.is_upper_body else None
            assert after.stop.compliant_chain is expected_chain
    if pre is S:
        assert snap.stop is not None
        latched = snap.stop.events
        if post is S:
            assert after.stop is not None and after.stop.events >= latched, "stops are latched"
        elif post is not F:
            if latched & OPERATOR_RELEASED_EVENTS:
                assert post is x.operator_release, "an E2/E3 stop is left only by the operator"
            elif latched == {StopEvent.E1}:
                assert d > TH.d_stop
                assert post is snap.stop.previous_state
                if snap.stop.previous_behavior is not None:
                    assert snap.stop.previous_behavior in out.behaviors
            elif latched == {StopEvent.EVASION_INFEASIBLE}:
                assert post is ID or post is x.operator_release
            assert not stop_condition
        if latched == {StopEvent.E1} and d > TH.d_stop and not stop_condition and r <= 0.7:
            assert post is snap.stop.previous_state, "E1 released when d_uo > d_stop"

    # Evasion: only from idle (or resumed by an E1 release), with its event.
    if EV in out.behaviors and EV not in snap.behaviors:
        resumed = pre is S and snap.stop is not None and snap.stop.previous_behavior is EV
        assert pre is ID or resumed, "evasion starts only from idle"
        if pre is ID:
            assert TH.d_stop < d < TH.d_evasion and x.d_uo_rate is not None and x.d_uo_rate < 0
    if EV in snap.behaviors and pre is L and post is not F:
        if not x.f_evasion:
            assert post is S, "f_evasion = FALSE leads to stopping"
        elif d > TH.d_evasion and not stop_condition:
            assert post is ID, "evasion is released to idle when d_uo > d_evasion"

    # Add contact: from idle or manipulation only, state during action manipulation.
    if AC in out.behaviors and AC not in snap.behaviors:
        resumed = pre is S and snap.stop is not None and snap.stop.previous_behavior is AC
        assert pre in (ID, M) or resumed, "add contact never starts in locomotion"
        if not resumed:
            assert TH.r_fall_low < r < TH.r_fall_high and x.f_cs
    if AC in snap.behaviors and x.contact_established and not stop_condition and r <= 0.7:
        assert post is snap.holding_return, "add contact returns to its initial state"

    # Exactly one logged transition per state change, and it is an allowed edge.
    changes = [e for e in out.events if e.kind is EventKind.STATE_CHANGED]
    if pre is post:
        assert not changes
    else:
        assert len(changes) == 1
        (event,) = changes
        assert (event.from_state, event.to_state) == (pre, post)
        assert is_allowed(pre, post, event.behavior)
