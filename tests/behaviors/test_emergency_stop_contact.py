"""The emergency stop fed by a measured support (issue 14): a swing foot measured on the
ground is a stance foot; a stop on one foot needs the capture point well inside the sole; a
held-clock QP infeasible on one foot puts the held foot straight down. The LIP closed loop
(exact LIP motion under the commanded ZMP velocity) with the NAO-class set."""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.behaviors.emergency_stop import (
    EmergencyStop,
    EmergencyStopParameters,
    StopMode,
)
from coexistence.errors import ParameterError
from coexistence.gait.footsteps import Footstep, PhaseKind, Side
from coexistence.gait.ismpc import IsMpc
from coexistence.gait.ismpc.stance import HeldSwingTrajectory
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import (
    LocomotionGenerator,
    LocomotionOutput,
    SolveStatus,
    VelocityReference,
)
from coexistence.gait.support import signed_distance
from coexistence.plants.reduced import step_lip
from coexistence.robots.nao import NAO_MPC

P = NAO_MPC
DT = P.delta
WALK = VelocityReference(0.1, 0.0, 0.0)


def _tick(
    generator: LocomotionGenerator, t: float, state: LipState, reference: VelocityReference = WALK
) -> tuple[float, LipState, LocomotionOutput]:
    """One control period of ``generator`` on the exact LIP: the next time (s), state and the
    period's output."""
    out = generator.step(t, state, reference)
    return round(t + DT, 9), step_lip(state, P.lip, out.zmp_velocity, t, DT, (), 1.0), out


def _walk_to(t_end: float, stop: EmergencyStop) -> tuple[float, LipState, LocomotionOutput]:
    """Walk at 0.1 m/s up to ``t_end`` (s); returns the time, state and last output."""
    state = LipState(np.zeros(2), np.zeros(2), np.zeros(2))
    t, out = 0.0, None
    while t < t_end - 1e-9:
        t, state, out = _tick(stop, t, state)
    assert out is not None
    return t, state, out


def _run(stop: EmergencyStop, t: float, state: LipState, until: float, down=None):
    outs = []
    while t < until - 1e-9 and stop.mode is not StopMode.STOPPED:
        if down is not None:
            stop.sense_contact(down(t, stop))
        t_next, state_next, out = _tick(stop, t, state)
        outs.append((t, state, out))
        t, state = t_next, state_next
    return outs


def test_a_swing_foot_measured_down_is_a_stance_foot() -> None:
    """Stop 20 ms before a touch-down with the swing foot measured on the ground (it landed
    early): the stop holds in double support on the stance foot and that foot where it is,
    never holding it in the air, and takes it as the step it is."""
    probe = EmergencyStop(IsMpc.standing(P))
    t, state, out = _walk_to(1.2, probe)
    while out.phase.kind is not PhaseKind.SINGLE_SUPPORT or out.swing.t_touch - t > 0.02 + 1e-9:
        t, state, out = _tick(probe, t, state)
    trigger = t
    stop = EmergencyStop(IsMpc.standing(P))
    t, state, before = _walk_to(trigger, stop)
    stop.request_stop(trigger)
    both = frozenset({Side.LEFT, Side.RIGHT})
    outs = _run(stop, t, state, trigger + 3.0, down=lambda t, s: both)
    assert stop.mode is StopMode.STOPPED
    first = outs[0][2]
    # the zero-reference IS-MPC's swing at the trigger, reproduced on a bare IS-MPC
    bare = IsMpc.standing(P)
    tt, st = 0.0, LipState(np.zeros(2), np.zeros(2), np.zeros(2))
    while tt < trigger - 1e-9:
        tt, st, _ = _tick(bare, tt, st)
    swing = bare.step(tt, st, VelocityReference()).swing
    assert swing is not None and before.swing is not None
    assert first.phase.kind is PhaseKind.DOUBLE_SUPPORT and first.swing is None
    landed = next(f for f in first.phase.support if f.side is swing.touch_down.side)
    position, _ = swing.evaluate(trigger)
    np.testing.assert_allclose(landed.position, position[:2], atol=1e-12)
    assert not any(isinstance(o.swing, HeldSwingTrajectory) for _, _, o in outs)
    r = stop.report
    assert r is not None and r.trigger_phase is PhaseKind.DOUBLE_SUPPORT
    assert r.steps_taken == 1 and not r.swing_held and r.reached_static_balance
    assert landed in r.final_support


def test_a_held_foot_that_lands_ends_its_hold() -> None:
    """A stop on one foot (capture point inside right after a lift-off), the held foot then
    measured on the ground: the support becomes the double support with that foot where it
    is held, and the stop ends without the descent to the lift-off placement."""
    probe = EmergencyStop(IsMpc.standing(P))
    t, state, out = _walk_to(1.2, probe)
    while out.phase.kind is not PhaseKind.SINGLE_SUPPORT or t - out.swing.t_lift < 0.02 - 1e-9:
        t, state, out = _tick(probe, t, state)
    trigger = t
    stop = EmergencyStop(IsMpc.standing(P))
    t, state, _ = _walk_to(trigger, stop)
    stop.request_stop(trigger)
    landing = trigger + 0.05

    def down(now, s):
        held = s._held
        if held is None or held.swing is None:
            return None
        stance = held.phase.support[0].side
        return frozenset({stance}) if now < landing - 1e-9 else frozenset(Side)

    outs = _run(stop, t, state, trigger + 3.0, down=down)
    held = [o for _, _, o in outs if isinstance(o.swing, HeldSwingTrajectory)]
    assert held, "the stop did not hold on one foot (capture point not inside after lift-off)"
    swing = held[0].swing
    after = [o for tt, _, o in outs if tt >= landing + DT - 1e-9]
    assert after and all(o.phase.kind is PhaseKind.DOUBLE_SUPPORT for o in after)
    foot = next(f for f in after[0].phase.support if f.side is swing.lift_off.side)
    np.testing.assert_allclose(foot.position, swing.held_position[:2], atol=1e-12)
    assert stop.mode is StopMode.STOPPED and stop.report.swing_held


def test_single_support_margin_keeps_stepping_to_the_touch_down() -> None:
    """20 ms after a lift-off the default stop holds on one foot (the test above); with the
    capture point required 10 cm inside the sole (more than NAO's sole allows) it steps on
    and holds in double support at the touch-down, one step later."""
    probe = EmergencyStop(IsMpc.standing(P))
    t, state, out = _walk_to(1.2, probe)
    while out.phase.kind is not PhaseKind.SINGLE_SUPPORT or t - out.swing.t_lift < 0.02 - 1e-9:
        t, state, out = _tick(probe, t, state)
    trigger = t
    reports = []
    for margin in (0.0, 0.1):
        stop = EmergencyStop(
            IsMpc.standing(P), EmergencyStopParameters(single_support_margin=margin)
        )
        t, state, _ = _walk_to(trigger, stop)
        stop.request_stop(trigger)
        _run(stop, t, state, trigger + 2.5)
        assert stop.report is not None
        reports.append(stop.report)
    default, strict = reports
    assert default.swing_held and default.steps_taken == 0
    assert not strict.swing_held and strict.held_phase is PhaseKind.DOUBLE_SUPPORT
    assert strict.steps_taken == 1 and strict.reached_static_balance


def test_infeasible_hold_on_one_foot_puts_the_foot_down_where_it_is() -> None:
    """Held on one foot, then pushed (the CoM velocity jumps by 1 m/s forwards, its capture
    point beyond the toe): the held-clock QP is infeasible; the held foot goes straight down
    below where it is held (no repeated silent fallbacks), that cycle's status FALLBACK."""
    probe = EmergencyStop(IsMpc.standing(P))
    t, state, out = _walk_to(1.2, probe)
    while out.phase.kind is not PhaseKind.SINGLE_SUPPORT or t - out.swing.t_lift < 0.02 - 1e-9:
        t, state, out = _tick(probe, t, state)
    stop = EmergencyStop(IsMpc.standing(P))
    t, state, _ = _walk_to(t, stop)
    stop.request_stop(t)
    out = stop.step(t, state, WALK)
    assert stop.mode is StopMode.HOLDING and isinstance(out.swing, HeldSwingTrajectory)
    held = out.swing
    pushed = LipState(state.com, state.com_velocity + np.array([1.0, 0.0]), state.zmp)
    out = stop.step(round(t + DT, 9), pushed, WALK)
    assert out.status is SolveStatus.FALLBACK
    assert stop.mode is StopMode.LOWERING
    assert isinstance(out.swing, HeldSwingTrajectory)
    np.testing.assert_allclose(out.swing.lift_off.position, held.held_position[:2])
    end, _ = out.swing.evaluate(out.swing.landing_time)
    np.testing.assert_allclose(end, [*held.held_position[:2], 0.0], atol=1e-12)
    region_cp = signed_distance(pushed.capture_point(P.lip), stop._region(out.phase.support))
    assert region_cp < 0.0


def test_sense_contact_is_validated() -> None:
    stop = EmergencyStop(IsMpc.standing(P))
    with pytest.raises(ParameterError, match="frozenset of Side"):
        stop.sense_contact(frozenset({"left"}))  # type: ignore[arg-type]
    stop.sense_contact(None)
    stop.sense_contact(frozenset({Side.LEFT}))


def test_a_landed_foot_stands_where_its_sole_is_measured() -> None:
    """With the soles measured, the landed swing foot is the measured sole (not its commanded
    pose: a foot that landed early stops while its command would still move on)."""
    stop = EmergencyStop(IsMpc.standing(P))
    t, state, out = _walk_to(1.2, stop)
    while out.phase.kind is not PhaseKind.SINGLE_SUPPORT or out.swing.t_touch - t > 0.02 + 1e-9:
        t, state, out = _tick(stop, t, state)
    side = out.swing.touch_down.side
    sole = Footstep(0.123, -0.045 if side is Side.RIGHT else 0.045, 0.01, side)
    stop.request_stop(t)
    stop.sense_contact(frozenset(Side), (sole,))
    held = stop.step(t, state, WALK)
    assert held.phase.kind is PhaseKind.DOUBLE_SUPPORT and sole in held.phase.support
    with pytest.raises(ParameterError, match="Footsteps"):
        stop.sense_contact(frozenset(Side), ((0.1, 0.0),))  # type: ignore[arg-type]


def _before_touchdown(stop: EmergencyStop, soles) -> tuple[float, LipState, LocomotionOutput]:
    """Walk ``stop`` to 20 ms before a touch-down, sensing both feet down and ``soles``."""
    t, state, out = _walk_to(1.2, stop)
    while out.phase.kind is not PhaseKind.SINGLE_SUPPORT or out.swing.t_touch - t > 0.02 + 1e-9:
        stop.sense_contact(frozenset(Side), soles)
        t, state, out = _tick(stop, t, state)
    return t, state, out


def test_measured_soles_are_read_only_when_a_landed_foot_is_looked_up() -> None:
    """Soles given as a function (the full body measures them from the simulation): never
    called while the robot walks, called once when a stop looks the landed foot up, and its
    result is the landed foot, as with the soles given directly; a bad result is refused."""
    calls: list[float] = []
    stop = EmergencyStop(IsMpc.standing(P))
    t, state, out = _before_touchdown(stop, lambda: calls.append(0.0) or ())
    assert calls == []
    side = out.swing.touch_down.side
    sole = Footstep(0.123, -0.045 if side is Side.RIGHT else 0.045, 0.01, side)
    stop.request_stop(t)
    stop.sense_contact(frozenset(Side), lambda: calls.append(t) or (sole,))
    held = stop.step(t, state, WALK)
    assert calls == [t]
    assert held.phase.kind is PhaseKind.DOUBLE_SUPPORT and sole in held.phase.support
    stop = EmergencyStop(IsMpc.standing(P))
    t, state, out = _before_touchdown(stop, ())
    stop.request_stop(t)
    stop.sense_contact(frozenset(Side), lambda: ((0.1, 0.0),))
    with pytest.raises(ParameterError, match="Footsteps"):
        stop.step(t, state, WALK)
