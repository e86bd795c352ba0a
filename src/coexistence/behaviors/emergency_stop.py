"""Emergency stop of a walking humanoid with the capture point (thesis sec. 5.3, 7.3, eq. 5.15).

:class:`EmergencyStop` wraps an :class:`~coexistence.gait.ismpc.IsMpc` and is itself a
:class:`~coexistence.gait.locomotion.LocomotionGenerator`. Its fallback order, every cycle:

1. ``WALKING`` (no stop requested, or its time not reached): the IS-MPC, unchanged.
   A stop requested while the swing foot is due to touch down within ``finish_step_within``
   (a full-body robot whose foot, that near the floor, cannot be redirected) lets that step
   finish as planned: the IS-MPC keeps the last walking reference until the touch-down.
2. ``STEPPING`` (stop requested): the IS-MPC with the reference velocities set to zero; the
   capture point x_cp = x_c + x_c'/eta (eq. 5.15) of the measured state is checked against the
   current *stance region*: the support polygon (the support sole in single support, the hull
   of both soles in double support) shrunk by ``sole_margin`` (or, optionally, the walking ZMP
   boxes of eq. 3.13). Inside (0-step capturable): the gait clock is held (3). Outside: the
   zero-reference MPC steps on, which places the next footstep to slow the CoM down
   (thesis: "setting to zero the reference velocity leads to a choice of the next step such
   that the robot will reduce as much as possible its CoM velocity"); checked again next cycle.
   If the held-clock QP is infeasible although the capture point is inside, the robot keeps
   stepping.
3. ``HOLDING``: the held-clock IS-MPC (:class:`~coexistence.gait.ismpc.stance.StanceStage`)
   stops the CoM over the stance region; a swing foot in the air is held where it was.
4. ``LOWERING``: once static, a held swing foot goes back down to its lift-off placement in
   ``descent_duration`` (default: the single-support duration), the CoM kept static.
5. ``STOPPED``: static with both feet down; the :class:`StopReport` is available. The
   held-clock QP keeps running (it rejects small disturbances within the stance region).

Measured support. The gait clock says when the swing foot should be on the ground; a robot
with sole force sensing says when it is (:meth:`EmergencyStop.sense_contact`, fed by
:mod:`coexistence.control.gait_phase`). A swing foot measured on the ground (landed before
its planned touch-down, or not yet lifted off at the planned lift-off) is a stance foot: the
support is then the double support of the stance foot and that foot where it is (its
measured sole, given with the contacts; else its commanded pose now), in the capture-point test
(2) and once held (3, 4: a held foot that lands ends its hold; it is not held in the air against
the floor, which lifted the stance foot and fell the NAO-class full body when the stop came
10-20 ms before a touch-down). Without sensing (``sense_contact`` never called, or None) the
gait clock alone decides.

Static balance: |x_c'| <= ``velocity_tolerance``, |x_c - x_z| <= ``position_tolerance`` (the CoM
acceleration eta^2 (x_c - x_z) is then below eta^2 times it) and the ZMP in the stance region.
A step is a touch-down of a new footstep after the stop request (a swing foot measured on the
ground nearer its touch-down than its lift-off placement counts); the held foot returning to
its lift-off placement is not a step. A stop is final: to walk again build a new generator from
the final feet.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import (
    LifecycleError,
    ParameterError,
    require_non_negative,
    require_positive,
)
from coexistence.gait.footsteps import Footstep, GaitPhase, PhaseKind, Side
from coexistence.gait.ismpc import IsMpc, MpcParameters, OrientationCost
from coexistence.gait.ismpc.problem import FootstepHalfPlane
from coexistence.gait.ismpc.stance import (
    HeldSwingTrajectory,
    StancePlan,
    StanceRegionKind,
    StanceStage,
    stance_region,
)
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import LocomotionOutput, SolveStatus, VelocityReference
from coexistence.gait.support import signed_distance, support_polygon
from coexistence.gait.swing import SwingTrajectory
from coexistence.safety.requests import StopRequest
from coexistence.safety.states import StopAction

FloatArray = NDArray[np.float64]
_log = logging.getLogger(__name__)
_ZERO = VelocityReference(0.0, 0.0, 0.0)


class StopMode(Enum):
    """Where the emergency stop is (module docstring)."""

    WALKING = "walking"
    STEPPING = "stepping"
    HOLDING = "holding"
    LOWERING = "lowering"
    STOPPED = "stopped"


@dataclass(frozen=True)
class EmergencyStopParameters:
    """Parameters of the emergency stop, SI units.

    Attributes:
        velocity_tolerance: |x_c'| below which the CoM is stationary (m/s).
        position_tolerance: |x_c - x_z| below which the CoM is over the ZMP (m).
        capture_margin: the capture point must be this far inside the stance region (m).
        descent_duration: time to bring a held swing foot back down (s); None: the
            single-support duration of the gait.
        region: the stance region the ZMP may use once the clock is held (and in which the
            capture point is tested): the soles shrunk by ``sole_margin`` (default, the
            thesis's support polygon) or the walking ZMP boxes.
        sole_margin: margin of the ``SOLE`` region from the sole edges (m).
        single_support_margin: to hold the clock in single support (stopping on one foot) the
            capture point must be this much further inside the region (m); else the robot
            finishes the step and stops at its touch-down. 0 on the reduced model (the
            thesis); on the full body the measured capture point wanders by millimetres
            about the LIP's and a hold on the sole's edge did not reach static balance.
        hold_single_support: False: a stop requested in single support never holds the
            clock on one foot; the robot finishes the step and stops at its touch-down (the
            JVRC-1 full body: holds late in a single support at 0.15 m/s fell, the measured
            capture point leaving the sole while the held foot came down).
        finish_step_within: a stop requested when the swing foot is due to touch down within
            this time (s) acts from that touch-down; until then the IS-MPC walks on with the
            last reference before the request (the trigger time of the report is still the
            first cycle after the request). 0 (default, the reduced model and the thesis): the
            stop acts at once. On the JVRC-1 full body a zero reference 50 ms before a
            touch-down moved the landing footstep back by 10 cm: the foot, 4 mm above the
            floor, landed where it was headed, the plan had it 10 cm behind, and the robot
            fell (0.15 m/s, triggers 6.91-6.95 s of the 10 ms phase sweep).
    """

    velocity_tolerance: float = 1e-3
    position_tolerance: float = 1e-3
    capture_margin: float = 0.0
    descent_duration: float | None = None
    region: StanceRegionKind = StanceRegionKind.SOLE
    sole_margin: float = 0.005
    single_support_margin: float = 0.0
    hold_single_support: bool = True
    finish_step_within: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.hold_single_support, bool):
            raise ParameterError(
                f"hold_single_support must be a bool, got {self.hold_single_support!r}"
            )
        require_positive("velocity_tolerance (m/s)", self.velocity_tolerance)
        require_positive("position_tolerance (m)", self.position_tolerance)
        if not math.isfinite(self.capture_margin):
            raise ParameterError(f"capture_margin must be finite, got {self.capture_margin}")
        if self.descent_duration is not None:
            require_positive("descent_duration (s)", self.descent_duration)
        require_non_negative("sole_margin (m)", self.sole_margin)
        require_non_negative("single_support_margin (m)", self.single_support_margin)
        require_non_negative("finish_step_within (s)", self.finish_step_within)
        if not isinstance(self.region, StanceRegionKind):
            raise ParameterError(
                f"region must be a StanceRegionKind ({list(StanceRegionKind)}), got {self.region!r}"
            )


@dataclass(frozen=True)
class StopReport:
    """Outcome of an emergency stop (times in s, distances in m, world frame).

    Attributes:
        trigger_time: first cycle at or after the requested time (the stop acted then, or
            let the step in progress finish: ``finish_step_within``).
        trigger_phase: single or double support at the first cycle the stop acted in.
        capture_point_inside: whether the capture point was in the stance region at the trigger.
        steps_taken: footsteps touched down after the trigger before the clock was held.
        hold_time: when the gait clock was held.
        held_phase: single or double support when the clock was held.
        swing_held: the robot stopped with a foot in the air (single support).
        static_time: first time static balance was reached.
        end_time: static with both feet down (``static_time`` + the descent if a foot was held).
        capture_point_margin: signed distance of the final capture point to the final support
            polygon (soles; positive inside).
        zmp_margin: the same for the final ZMP.
        reached_static_balance: static and the ZMP inside the support polygon.
        final_support: the feet on the ground at the end.
    """

    trigger_time: float
    trigger_phase: PhaseKind
    capture_point_inside: bool
    steps_taken: int
    hold_time: float
    held_phase: PhaseKind
    swing_held: bool
    static_time: float
    end_time: float
    capture_point_margin: float
    zmp_margin: float
    reached_static_balance: bool
    final_support: tuple[Footstep, ...]

    @property
    def time_to_stop(self) -> float:
        """end_time - trigger_time (s)."""
        return self.end_time - self.trigger_time


@dataclass
class _Held:
    """Mutable bookkeeping of the held clock (internal)."""

    phase: GaitPhase
    swing: HeldSwingTrajectory | None
    start: float
    plan: StancePlan
    plan_time: float
    static_time: float = math.nan


class EmergencyStop:
    """The emergency-stop controller around an IS-MPC (module docstring for the modes).

    Args:
        mpc: the gait generator (its parameters give the LIP, timing and ZMP boxes).
        parameters: tolerances of the stop.
    """

    def __init__(self, mpc: IsMpc, parameters: EmergencyStopParameters | None = None) -> None:
        self.mpc = mpc
        self.parameters = parameters or EmergencyStopParameters()
        p: MpcParameters = mpc.parameters
        self._descent = self.parameters.descent_duration or p.timing.single_support
        self._stance = StanceStage(p, mpc.prediction)
        self._mode = StopMode.WALKING
        self._request: float | None = None
        self._first_cycle: float | None = None  # first cycle at or after the request (s)
        self._first_fixed: int | None = None  # the last touched-down footstep then
        self._walking_reference = _ZERO
        self._trigger: tuple[float, PhaseKind, bool, int] | None = None
        self._held: _Held | None = None
        self._steps = 0
        self._report: StopReport | None = None
        self._down: frozenset[Side] | None = None
        self._soles: dict[Side, Footstep] | Callable[[], Sequence[Footstep]] = {}

    # ----------------------------------------------------------------------------------------
    @property
    def mode(self) -> StopMode:
        return self._mode

    @property
    def fall_requested(self) -> bool:
        """The IS-MPC's fall condition (:attr:`IsMpc.fall_requested`): its recovery ladder
        had no plan within ``fall_slack`` of the widened ZMP box for ``fall_after`` cycles in
        a row (walking, or stepping to a stop); the framework turns it into the safe fall."""
        return self.mpc.fall_requested

    @property
    def requested_time(self) -> float | None:
        """Time the stop was requested for (s), None if never."""
        return self._request

    @property
    def report(self) -> StopReport | None:
        """The stop's outcome, available once ``mode`` is STOPPED (None before)."""
        return self._report

    def request_stop(self, t: float) -> None:
        """Stop from time ``t`` (s) on (acts at the first cycle with time >= t). A second
        request while a stop is pending or running keeps the first (idempotent, as the
        supervisor repeats its StopRequest every tick)."""
        if not math.isfinite(t):
            raise ParameterError(f"stop time must be finite, got {t}")
        if self._request is None:
            self._request = float(t)

    def sense_contact(
        self,
        down: frozenset[Side] | None,
        soles: Sequence[Footstep] | Callable[[], Sequence[Footstep]] = (),
    ) -> None:
        """The feet measured on the ground now (e.g. :attr:`coexistence.control.gait_phase.
        FootContactState.down`), read by the next :meth:`step`; None: not measured (the gait
        clock alone). ``soles``: the measured sole poses (m, rad; frame of the plan), where a
        landed foot stands (none given: its commanded pose), or a function that measures them
        now (called only when a landed foot is looked up, i.e. while stopping). See "Measured
        support" in the module docstring."""
        if down is not None and not all(isinstance(side, Side) for side in down):
            raise ParameterError(f"down must be a frozenset of Side, got {down!r}")
        self._down = down
        self._soles = soles if callable(soles) else _by_side(soles)

    def handle(self, request: StopRequest, t: float) -> None:
        """Take a supervisor :class:`StopRequest` at time ``t`` (s): action A4 (stop walking
        as soon as possible, keeping balance) is the locomotion stop."""
        if request.action is not StopAction.A4:
            raise LifecycleError(
                f"the locomotion emergency stop performs action A4, got {request.action.name} "
                f"(valid: {StopAction.A4.name}; A1-A3 are not locomotion actions)"
            )
        self.request_stop(t)

    # ----------------------------------------------------------------------------------------
    def step(
        self,
        t: float,
        state: LipState,
        reference: VelocityReference,
        *,
        orientation_costs: Sequence[OrientationCost] = (),
        half_planes: Sequence[FootstepHalfPlane] = (),
    ) -> LocomotionOutput:
        """One control period (see the module docstring for the order)."""
        eps = 1e-9
        if self._mode is StopMode.WALKING:
            requested = self._request is not None and t >= self._request - eps
            if requested and self._first_cycle is None:
                self._first_cycle = t
            remaining = self.mpc.time_to_touchdown(t) if requested else None
            finishing = remaining is not None and remaining <= self.parameters.finish_step_within
            if not requested or finishing:
                if remaining is not None and finishing and self._first_fixed is None:
                    _log.info(
                        "emergency stop at t = %.3f s: the swing foot touches down in %.0f ms, "
                        "the step finishes as planned",
                        t,
                        1e3 * remaining,
                    )
                if not requested:
                    self._walking_reference = reference
                out = self.mpc.step(
                    t,
                    state,
                    self._walking_reference,
                    orientation_costs=orientation_costs,
                    half_planes=half_planes,
                )
                if finishing and self._first_fixed is None:
                    self._first_fixed = self._last_fixed()
                return out
            self._mode = StopMode.STEPPING
            _log.info("emergency stop triggered at t = %.3f s", t)
        if self._mode is StopMode.STEPPING:
            return self._stepping(t, state, orientation_costs, half_planes)
        return self._held_step(t, state)

    # ----------------------------------------------------------------------------------------
    def _region(self, feet: tuple[Footstep, ...]) -> FloatArray:
        prm = self.parameters
        return stance_region(feet, self.mpc.parameters, kind=prm.region, margin=prm.sole_margin)

    def _last_fixed(self) -> int:
        return max(self.mpc.fixed_footsteps)

    def _landed(self, swing: SwingTrajectory | None, t: float) -> Footstep | None:
        """The swing foot as a stance foot where it is measured (else commanded) now (m, rad;
        plan frame) if it is measured on the ground, else None."""
        if swing is None or self._down is None or swing.touch_down.side not in self._down:
            return None
        if callable(self._soles):
            self._soles = _by_side(self._soles())
        measured = self._soles.get(swing.touch_down.side)
        if measured is not None:
            return measured
        position, yaw = swing.evaluate(t)
        return Footstep(float(position[0]), float(position[1]), float(yaw), swing.touch_down.side)

    def _stepping(
        self,
        t: float,
        state: LipState,
        orientation_costs: Sequence[OrientationCost],
        half_planes: Sequence[FootstepHalfPlane],
    ) -> LocomotionOutput:
        out = self.mpc.step(
            t, state, _ZERO, orientation_costs=orientation_costs, half_planes=half_planes
        )
        p = self.mpc.parameters
        ph = out.phase
        landed = self._landed(out.swing, t) if ph.kind is PhaseKind.SINGLE_SUPPORT else None
        support = ph.support if landed is None else (*ph.support, landed)
        region = self._region(support)
        cp = state.capture_point(p.lip)
        margin = self.parameters.capture_margin
        if len(support) == 1:
            margin += self.parameters.single_support_margin
        inside = signed_distance(cp, region) >= margin
        if self._trigger is None:
            kind = ph.kind if landed is None else PhaseKind.DOUBLE_SUPPORT
            first = t if self._first_cycle is None else self._first_cycle
            fixed = self._last_fixed() if self._first_fixed is None else self._first_fixed
            self._trigger = (first, kind, inside, fixed)
        self._steps = self._last_fixed() - self._trigger[3]
        if not inside or (len(support) == 1 and not self.parameters.hold_single_support):
            return out  # keep stepping: the stop holds at a later (double-support) cycle
        started = time.perf_counter()
        plan = self._stance.solve(state, region)
        if plan is None:
            _log.info("capture point inside but the held-clock QP is infeasible: keep stepping")
            return out
        swing = None
        if landed is not None:
            assert out.swing is not None
            if _distance(landed, out.swing.touch_down) < _distance(landed, out.swing.lift_off):
                self._steps += 1  # the new footstep has touched down, early
            phase = GaitPhase(
                PhaseKind.DOUBLE_SUPPORT, ph.step_index, support, None, None, t, math.inf
            )
        else:
            if ph.kind is PhaseKind.SINGLE_SUPPORT and out.swing is not None:
                swing = HeldSwingTrajectory.hold(out.swing, t, descent_duration=self._descent)
            phase = GaitPhase(
                ph.kind,
                ph.step_index,
                ph.support,
                swing.lift_off if swing else None,
                swing.touch_down if swing else None,
                t,
                math.inf,
            )
        self._held = _Held(phase, swing, t, plan, t)
        self._mode = StopMode.HOLDING
        _log.info(
            "gait clock held at t = %.3f s (%s%s, %d steps)",
            t,
            phase.kind.value,
            ", the swing foot measured on the ground" if landed is not None else "",
            self._steps,
        )
        return self._output(plan, 0, SolveStatus.OK, started)

    def _output(
        self, plan: StancePlan, shift: int, status: SolveStatus, started: float
    ) -> LocomotionOutput:
        held = self._held
        assert held is not None
        com, zmp = plan.com_plan, plan.zmp_plan
        zdot = plan.zmp_velocities[shift] if shift < len(plan.zmp_velocities) else np.zeros(2)
        if shift:
            com = np.vstack([com[shift:], np.repeat(com[-1:], min(shift, len(com)), axis=0)])
            zmp = np.vstack([zmp[shift:], np.repeat(zmp[-1:], min(shift, len(zmp)), axis=0)])
        return LocomotionOutput(
            zmp_velocity=np.array(zdot, dtype=float),
            phase=held.phase,
            swing=held.swing if held.phase.kind is PhaseKind.SINGLE_SUPPORT else None,
            next_footsteps=(),
            com_plan=com,
            zmp_plan=zmp,
            status=status,
            solve_time=time.perf_counter() - started,
        )

    def _held_step(self, t: float, state: LipState) -> LocomotionOutput:
        started = time.perf_counter()
        held = self._held
        assert held is not None
        p = self.mpc.parameters
        swing = held.swing
        landed = self._landed(swing, t) if held.phase.kind is PhaseKind.SINGLE_SUPPORT else None
        if landed is not None:  # the held foot is measured on the ground: a stance foot
            held.phase = GaitPhase(
                PhaseKind.DOUBLE_SUPPORT,
                held.phase.step_index,
                (held.phase.support[0], landed),
                None,
                None,
                t,
                math.inf,
            )
            _log.info("t = %.3f s: the held swing foot is on the ground: double support", t)
        if (
            self._mode is StopMode.LOWERING
            and swing is not None
            and t >= swing.landing_time - 1e-9
            and held.phase.kind is PhaseKind.SINGLE_SUPPORT
        ):
            stance = held.phase.support[0]
            held.phase = GaitPhase(
                PhaseKind.DOUBLE_SUPPORT,
                held.phase.step_index,
                (stance, swing.lift_off),
                None,
                None,
                swing.landing_time,
                math.inf,
            )
        region = self._region(held.phase.support)
        at_rest = (
            not np.any(state.com_velocity)
            and np.array_equal(state.com, state.zmp)
            and signed_distance(state.zmp, region) >= 0.0
        )
        if at_rest:  # exactly static: zero ZMP velocity is the QP's optimum (cost 0)
            n = p.n_samples
            plan: StancePlan | None = StancePlan(
                np.zeros((n, 2)), np.repeat(state.com[None], n, 0), np.repeat(state.zmp[None], n, 0)
            )
        else:
            plan = self._stance.solve(state, region)
        if plan is not None:
            held.plan, held.plan_time = plan, t
            out = self._output(plan, 0, SolveStatus.OK, started)
        else:
            shift = round((t - held.plan_time) / p.delta)
            status = SolveStatus.FALLBACK if shift < p.n_samples else SolveStatus.FAILED
            if (
                self._mode is StopMode.HOLDING
                and held.phase.kind is PhaseKind.SINGLE_SUPPORT
                and swing is not None
            ):
                # the capture point has left the stance foot: no stop on one foot; the held
                # foot goes straight down where it is (a capture step in place)
                held.swing = swing = _put_down(swing, t)
                self._mode = StopMode.LOWERING
                _log.warning(
                    "t = %.3f s: held-clock QP infeasible on one foot (capture point %+.2f mm "
                    "from the stance region's edge, positive outside): the held foot goes down "
                    "where it is",
                    t,
                    -1e3 * signed_distance(state.capture_point(p.lip), region),
                )
            out = self._output(held.plan, shift, status, started)
        tol = self.parameters
        static = (
            float(np.linalg.norm(state.com_velocity)) <= tol.velocity_tolerance
            and float(np.linalg.norm(state.com - state.zmp)) <= tol.position_tolerance
            and signed_distance(state.zmp, region) >= -1e-6
        )
        if static and math.isnan(held.static_time):
            held.static_time = t
        if self._mode is StopMode.HOLDING and static:
            if held.phase.kind is PhaseKind.SINGLE_SUPPORT and swing is not None:
                held.swing = swing.released(t)
                self._mode = StopMode.LOWERING
                _log.info("static in single support at t = %.3f s: lowering the swing foot", t)
                out = LocomotionOutput(
                    out.zmp_velocity,
                    out.phase,
                    held.swing,
                    (),
                    out.com_plan,
                    out.zmp_plan,
                    out.status,
                    out.solve_time,
                )
            else:
                self._finish(t, state)
        elif (
            self._mode is StopMode.LOWERING
            and static
            and held.phase.kind is PhaseKind.DOUBLE_SUPPORT
        ):
            self._finish(t, state)
        return out

    def _finish(self, t: float, state: LipState) -> None:
        held, trig = self._held, self._trigger
        assert held is not None and trig is not None
        p = self.mpc.parameters
        polygon = support_polygon(held.phase, p.foot)
        cp = state.capture_point(p.lip)
        zmp_margin = signed_distance(state.zmp, polygon)
        self._report = StopReport(
            trigger_time=trig[0],
            trigger_phase=trig[1],
            capture_point_inside=trig[2],
            steps_taken=self._steps,
            hold_time=held.start,
            held_phase=PhaseKind.SINGLE_SUPPORT if held.swing else PhaseKind.DOUBLE_SUPPORT,
            swing_held=held.swing is not None,
            static_time=held.static_time,
            end_time=t,
            capture_point_margin=signed_distance(cp, polygon),
            zmp_margin=zmp_margin,
            reached_static_balance=zmp_margin >= 0.0,
            final_support=held.phase.support,
        )
        self._mode = StopMode.STOPPED
        _log.info("emergency stop completed at t = %.3f s", t)


def _by_side(soles: Sequence[Footstep]) -> dict[Side, Footstep]:
    if not all(isinstance(f, Footstep) for f in soles):
        raise ParameterError(f"soles must be Footsteps, got {soles!r}")
    return {f.side: f for f in soles}


def _put_down(swing: HeldSwingTrajectory, t: float) -> HeldSwingTrajectory:
    """``swing`` released at ``t`` (s) straight down onto the floor below where it is held."""
    x, y, _ = swing.held_position
    here = Footstep(float(x), float(y), swing.held_yaw, swing.lift_off.side)
    return dataclasses.replace(swing, lift_off=here, touch_down=here).released(t)


def _distance(a: Footstep, b: Footstep) -> float:
    """Horizontal distance (m) between two footsteps."""
    return float(np.linalg.norm(a.position - b.position))
