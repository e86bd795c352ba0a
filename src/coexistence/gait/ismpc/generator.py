"""IS-MPC locomotion generator (thesis sec. 3.3, Fig. 3.3): implements
:class:`coexistence.gait.locomotion.LocomotionGenerator`.

Every control period ``step(t, state, reference)``:

1. advances the gait clock to the sample of ``t``; footsteps whose touch-down time has come are
   frozen from the last plan (they are fixed from now on);
2. expresses the measured state (CoM position/velocity and ZMP: pushes and model errors are fed
   back) and the touched-down footsteps in the planning frame of the current support foot;
3. first stage: footstep yaws (eq. 3.11, :mod:`.orientation_stage`), unless single-stage;
4. second stage: ZMP velocities and footstep positions (eq. 3.12-3.15), fast path
   (:mod:`.solver`) or the dense reference (:mod:`.reference_solver`);
5. returns the first ZMP velocity, the CoM/ZMP plan, the next footsteps, the swing trajectory.

Fallback order (never raises in the loop; :mod:`.recovery` for the ladder and its logs):

1. the nominal QP solved -> OK;
2. infeasible -> the same cycle re-solved with the ZMP box widened to the sole and the footstep
   box to the robot's reach (a capture step) -> OK;
3. still infeasible -> the widened QP with ZMP slack (the ZMP asked beyond that box) ->
   FALLBACK, its plan used; ``fall_after`` such cycles in a row raise the fall condition
   (:attr:`IsMpc.fall_requested`, latched) for the framework's safe fall;
4. no solve at all (solver failure or any error) -> the previous plan shifted by the elapsed
   samples, FALLBACK (logged once on the transition); no previous plan or horizon exhausted ->
   zero ZMP velocity, FAILED.

Without the ladder (``recovery=None``) an infeasible QP goes straight to 4.

Extension points: ``orientation_costs`` (eq. 5.13) and ``half_planes`` (eq. 5.14) keyword
arguments of :meth:`IsMpc.step` (footstep adaptation), and the gait clock ``sample`` which an
emergency stop will hold (zero references, swing foot held) without touching the QP code.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError
from coexistence.gait.footsteps import Footstep, GaitPhase, PhaseKind, Side
from coexistence.gait.ismpc.assembly import assemble_qp
from coexistence.gait.ismpc.checks import feasibility_violation
from coexistence.gait.ismpc.cycle_timing import (
    ERROR_PATH,
    RECOVERY_PATH,
    REFERENCE_PATH,
    CycleRecorder,
    CycleTiming,
)
from coexistence.gait.ismpc.footstep_timing import (
    INITIAL_STANCE,
    GaitClock,
    horizon_structure,
)
from coexistence.gait.ismpc.layout import DecisionLayout
from coexistence.gait.ismpc.orientation_stage import OrientationCost, plan_orientations
from coexistence.gait.ismpc.parameters import Formulation, MpcParameters, TailKind
from coexistence.gait.ismpc.prediction import Prediction, prediction_matrices
from coexistence.gait.ismpc.problem import FootstepHalfPlane, StageInput
from coexistence.gait.ismpc.recovery import RecoveryLadder, RecoveryParameters, RecoveryRung
from coexistence.gait.ismpc.reference_solver import solve_dense
from coexistence.gait.ismpc.solver import FastSolver
from coexistence.gait.ismpc.stability import anticipative_tail, stability_rows
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import LocomotionOutput, SolveStatus, VelocityReference
from coexistence.gait.swing import SwingTrajectory

FloatArray = NDArray[np.float64]
_log = logging.getLogger(__name__)
_SIDES = {1: Side.LEFT, -1: Side.RIGHT}


def _stance_half_length(p: MpcParameters, a: Footstep, b: Footstep) -> float:
    """How much the initial stance's ZMP box is lengthened (m): half the feet's offset along
    their mean yaw, at most what keeps every corner of the box on one of the two soles (the
    foot behind reaches L/2 - offset/2 ahead of the stance's centre)."""
    dyaw = math.atan2(math.sin(b.yaw - a.yaw), math.cos(b.yaw - a.yaw))
    yaw = a.yaw + 0.5 * dyaw
    offset = abs(math.cos(yaw) * (a.x - b.x) + math.sin(yaw) * (a.y - b.y))
    reach = 0.5 * p.foot.length - 0.5 * offset - 0.5 * p.zmp_box_x
    return max(0.0, min(0.5 * offset, reach))


def _footstep(x: float, y: float, yaw: float, side: int) -> Footstep:
    """A :class:`Footstep` built without re-validation (hot path; values come from the QP as
    Python floats)."""
    f = object.__new__(Footstep)
    object.__setattr__(f, "x", x)
    object.__setattr__(f, "y", y)
    object.__setattr__(f, "yaw", yaw)
    object.__setattr__(f, "side", _SIDES[side])
    return f


class SolverChoice(Enum):
    """Which solver path the generator uses for the position stage."""

    FAST = "fast"  # cached, warm-started DAQP workspaces (:mod:`.solver`)
    REFERENCE = "reference"  # dense assembly + qpsolvers every cycle (:mod:`.reference_solver`)


@dataclass(frozen=True)
class PlanningFrame:
    """Planning frame of one cycle: origin (m, world) and yaw (rad) of the support foot."""

    origin: FloatArray
    yaw: float

    def to_local(self, p: FloatArray) -> FloatArray:
        """World points (..., 2) to the frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        d = p - self.origin
        return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)

    def rotate_to_world(self, v: FloatArray) -> FloatArray:
        """Frame vectors (..., 2) to world vectors."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)

    def to_world(self, p: FloatArray) -> FloatArray:
        """Frame points (..., 2) to the world."""
        return self.rotate_to_world(p) + self.origin


@dataclass(frozen=True)
class MpcSolution:
    """One solved cycle, planning frame (see :class:`StageInput`).

    Attributes:
        sample: gait sample of the cycle.
        x: decision vector (see ``layout``).
        layout: index map of ``x``.
        stage_input: the data the QP was built from.
        frame: the planning frame.
        zmp_velocities: planned ZMP velocities (m/s, world), shape (N, 2).
        com_plan, zmp_plan: predicted CoM and ZMP (m, world), shape (N, 2).
        footsteps: the decision footsteps, in order (world).
        first_footstep: global index j of ``footsteps[0]``.
    """

    sample: int
    x: FloatArray
    layout: DecisionLayout
    stage_input: StageInput
    frame: PlanningFrame
    zmp_velocities: FloatArray
    com_plan: FloatArray
    zmp_plan: FloatArray
    footsteps: tuple[Footstep, ...]
    first_footstep: int


class IsMpc:
    """The Intrinsically Stable MPC gait generator (thesis sec. 3.3).

    Args:
        parameters: the parameter set (formulation and tail are chosen there).
        initial_swing: f_-1, the standing foot that swings first (world).
        initial_support: f_0, the other standing foot, support of the first step (world).
        start_time: time of gait sample 0 (s); the gait opens with a double support.
        solver: fast path or the dense reference.
        recovery: the ladder of infeasible cycles (:mod:`.recovery`); None: an infeasible
            cycle falls back on the previous plan at once.
    """

    def __init__(
        self,
        parameters: MpcParameters,
        *,
        initial_swing: Footstep,
        initial_support: Footstep,
        start_time: float = 0.0,
        solver: SolverChoice = SolverChoice.FAST,
        recovery: RecoveryParameters | None = RecoveryParameters(),  # noqa: B008 (frozen)
    ) -> None:
        built = time.perf_counter()
        if initial_swing.side == initial_support.side:
            raise ParameterError("initial_swing and initial_support must be different feet")
        p = parameters
        self.parameters = p
        self.clock = GaitClock(p.n_single, p.n_double, p.n_samples, p.n_initial)
        self.prediction: Prediction = prediction_matrices(p.eta, p.delta, p.n_samples)
        self._row = stability_rows(p.eta, p.delta, p.n_samples, p.tail, n_step=p.n_step)
        self._solver_choice = solver
        self._fast = FastSolver(p, self.prediction, self._row, self.clock)
        self._ladder = (
            RecoveryLadder(p, self.prediction, self._row, recovery)
            if recovery is not None
            else None
        )
        #: the last cycle's data, kept by :meth:`plan` for the ladder's re-solve
        self._pending: tuple[int, StageInput, PlanningFrame] | None = None
        self._start = float(start_time)
        self._feet: dict[int, Footstep] = {-1: initial_swing, 0: initial_support}
        gap = np.array([initial_swing.x - initial_support.x, initial_swing.y - initial_support.y])
        self._stance_half_width = 0.5 * float(np.linalg.norm(gap))
        self._stance_half_length = _stance_half_length(p, initial_swing, initial_support)
        self._last_fixed = 0
        self._plan: dict[int, Footstep] = {}
        self._last: MpcSolution | None = None
        self._status = SolveStatus.OK
        self.last_error: BaseException | None = None
        self.last_iteration_time = 0.0
        n_max = p.n_samples // p.n_step + 3  # more than any horizon's decision footsteps
        i = np.arange(1, p.n_samples + 1, dtype=float)
        self._sample_index = i
        self._times = i * p.delta
        pr = self.prediction
        #: [[Pc_s, Pc_u], [Pz_s, Pz_u]] (2N, 3 + N): the CoM and ZMP plans in one product
        self._plans = np.ascontiguousarray(np.block([[pr.com_s, pr.com_u], [pr.zmp_s, pr.zmp_u]]))
        self._plan_rhs = np.empty((3 + p.n_samples, 2))
        self._local_rows = np.empty((2 * p.n_samples + n_max, 2))
        self._reference_cache: tuple[VelocityReference, FloatArray] | None = None
        #: per (M, side of the first decision footstep), for the cached reference: the sides,
        #: the nominal steps and (v_x, v_y) of the stage input (read-only, shared by cycles)
        self._nominal_cache: dict[tuple[int, float], tuple[FloatArray, ...]] = {}
        self._step_duration = p.step_duration
        self._footstep_count = np.arange(1, n_max + 1, dtype=float)  # 1..M of eq. 3.11
        self._alternating = np.array([(-1.0) ** k for k in range(n_max)])
        if solver is SolverChoice.FAST:
            self._prepare_first_cycle()
        self._cycles = CycleRecorder(time.perf_counter() - built)

    def _prepare_first_cycle(self) -> None:
        """Seed the first cycle's solve with the optimal active set of the first cycle from
        rest (zero reference, CoM and ZMP at the midpoint of the feet; the same in the
        planning frame for any standing pose), solved once per parameter set and process:
        the first cycle then repairs that active set instead of starting DAQP from an empty
        one. The solution stays the exact optimum whatever the seed."""
        fast = self._fast
        if fast.initial_active is None:
            a, b = self._feet[-1], self._feet[0]
            rest = LipState.at_rest([0.5 * (a.x + b.x), 0.5 * (a.y + b.y)])
            solution = self.plan(0, rest, VelocityReference())
            self._reference_cache = None
            if solution is None:
                _log.warning("IS-MPC: the first cycle from rest has no solution")
                fast.reset()
                return
            fast.keep_initial_active()
            fast.reset()
        initial = fast.initial_active
        if initial is not None:
            fast.seed(initial)
        fast.cached_solves = fast.daqp_solves = 0

    @classmethod
    def standing(
        cls,
        parameters: MpcParameters,
        *,
        x: float = 0.0,
        y: float = 0.0,
        yaw: float = 0.0,
        first_swing: Side = Side.LEFT,
        start_time: float = 0.0,
        solver: SolverChoice = SolverChoice.FAST,
        recovery: RecoveryParameters | None = RecoveryParameters(),  # noqa: B008 (frozen)
    ) -> IsMpc:
        """A generator for a robot standing at (x, y, yaw) (m, rad) with its feet ell apart."""
        half = 0.5 * parameters.lateral_distance

        def foot(side: Side) -> Footstep:
            off = half * int(side)
            return Footstep(x - math.sin(yaw) * off, y + math.cos(yaw) * off, yaw, side)

        return cls(
            parameters,
            initial_swing=foot(first_swing),
            initial_support=foot(Side(first_swing).other),
            start_time=start_time,
            solver=solver,
            recovery=recovery,
        )

    # ----------------------------------------------------------------------------------------
    @property
    def cycle_stats(self) -> CycleTiming:
        """Timing of every :meth:`step` so far (median, p99, max, first cycle, the share of
        each solve path) and the build time; ``cycle_stats.to_json()`` for metrics."""
        return self._cycles.summary()

    @property
    def cycle_times(self) -> FloatArray:
        """Wall time (s) of every :meth:`step` so far, shape (n,)."""
        return self._cycles.times

    @property
    def cycle_cpu_times(self) -> FloatArray:
        """Thread CPU time (s) of every :meth:`step` so far, shape (n,)."""
        return self._cycles.cpu_times

    @property
    def recovery(self) -> RecoveryLadder | None:
        """The ladder of infeasible cycles, its counts and fall condition (None: off)."""
        return self._ladder

    @property
    def fall_requested(self) -> bool:
        """The ladder's fall condition (:mod:`.recovery`): ``fall_after`` consecutive cycles
        softened beyond ``fall_slack`` or failed; the framework turns it into the safe
        fall."""
        return self._ladder is not None and self._ladder.fall_requested

    @property
    def last_solution(self) -> MpcSolution | None:
        """The last successful cycle (None before the first)."""
        return self._last

    @property
    def fixed_footsteps(self) -> dict[int, Footstep]:
        """Touched-down footsteps by global index (f_-1, f_0, ...)."""
        return dict(self._feet)

    def sample_at(self, t: float) -> int:
        """Gait sample of time ``t`` (s)."""
        return max(0, round((t - self._start) / self.parameters.delta))

    def time_to_touchdown(self, t: float) -> float | None:
        """Time from ``t`` to the planned touch-down of the swing foot (s); None in a double
        support (no foot in the air by the gait clock)."""
        clock = self.clock
        n = self.sample_at(t)
        if clock.phase_kind(n) is not PhaseKind.SINGLE_SUPPORT:
            return None
        touch = self._start + clock.touchdown_sample(clock.step_at(n)) * self.parameters.delta
        return touch - t

    def side(self, j: int) -> Side:
        """Side of footstep f_j."""
        s0 = int(self._feet[0].side)
        return Side(s0 if j % 2 == 0 else -s0)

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
        """Plan from the measured ``state`` at ``t`` (s) towards ``reference`` (robot frame).

        ``orientation_costs`` (eq. 5.13, targets in world yaw) and ``half_planes`` (eq. 5.14,
        world frame) are the footstep-adaptation hooks; footstep indices count the decision
        footsteps of this cycle (0 = the next one to touch down).
        """
        started, cpu_started = time.perf_counter(), time.thread_time()
        n = self.sample_at(t)
        self._freeze(n)
        self._pending = None
        try:
            solution = self.plan(n, state, reference, orientation_costs, half_planes)
            if self._solver_choice is SolverChoice.FAST:
                path = self._fast.last_path.value
            else:
                path = REFERENCE_PATH
        except Exception as error:  # the loop never raises: fall back and keep the error
            self.last_error = error
            solution = None
            path = ERROR_PATH
        status = SolveStatus.OK
        ladder = self._ladder
        if ladder is not None:
            if solution is None:
                solution, status = self._recover(n, t)
                path = RECOVERY_PATH
            elif ladder.in_episode:
                ladder.record(t, RecoveryRung.NOMINAL)
        self.last_iteration_time = time.perf_counter() - started
        if solution is not None:
            if self._status is not SolveStatus.OK and status is SolveStatus.OK:
                _log.info("IS-MPC recovered at t = %.3f s", t)
            self._status = status
            self._last = solution
            self._plan.update(
                {solution.first_footstep + k: f for k, f in enumerate(solution.footsteps)}
            )
            out = self._output(n, solution.zmp_velocities[0], solution, 0, status)
        else:
            out = self._fallback(n, t)
        elapsed = time.perf_counter() - started
        object.__setattr__(out, "solve_time", elapsed)
        self._cycles.record(elapsed, path, time.thread_time() - cpu_started)
        return out

    def _recover(self, n: int, t: float) -> tuple[MpcSolution | None, SolveStatus]:
        """Rungs 2-3 of the fallback order for the infeasible cycle ``n`` at ``t`` (s): the
        solution (None: rung 4) and its status (OK widened, FALLBACK softened)."""
        ladder = self._ladder
        assert ladder is not None
        pending = self._pending
        if pending is None or pending[0] != n:  # the cycle raised before its data was built
            ladder.record(t, RecoveryRung.FAILED, cause=f"no cycle data: {self.last_error}")
            return None, SolveStatus.FALLBACK
        _, inp, frame = pending
        try:
            result = ladder.solve(t, inp)
        except Exception as error:  # the loop never raises
            self.last_error = error
            ladder.record(t, RecoveryRung.FAILED, inp=inp, cause=f"re-solve raised: {error}")
            return None, SolveStatus.FALLBACK
        if result.x is None:
            return None, SolveStatus.FALLBACK
        status = SolveStatus.OK if result.rung is RecoveryRung.WIDENED else SolveStatus.FALLBACK
        return self._solution(n, result.x, result.layout, inp, frame), status

    def _freeze(self, n: int) -> None:
        """Fix the footsteps whose touch-down sample has been reached (from the last plan);
        one outside the nominal feasibility box (placed by the ladder) is a capture step."""
        j = self._last_fixed + 1
        while self.clock.touchdown_sample(j) <= n:
            planned = self._plan.get(j)
            if planned is None:  # never planned (e.g. a jump in time): step in place
                prev = self._feet[j - 2]
                planned = Footstep(prev.x, prev.y, prev.yaw, prev.side)
            elif self._ladder is not None and j >= 2:
                excess = feasibility_violation(self.parameters, self._feet[j - 1], planned)
                if excess > 1e-6:
                    t = self._start + self.clock.touchdown_sample(j) * self.parameters.delta
                    self._ladder.touchdown(t, excess)
            self._feet[j] = planned
            self._plan.pop(j, None)  # kept only for footsteps not yet on the ground
            self._last_fixed = j
            j += 1

    def _resolve(self, j: int) -> tuple[float, float, float]:
        """(x, y, yaw) world of a fixed footstep or of the initial stance."""
        if j == INITIAL_STANCE:
            a, b = self._feet[-1], self._feet[0]
            dyaw = math.atan2(math.sin(b.yaw - a.yaw), math.cos(b.yaw - a.yaw))
            return 0.5 * (a.x + b.x), 0.5 * (a.y + b.y), a.yaw + 0.5 * dyaw
        f = self._feet[j]
        return f.x, f.y, f.yaw

    def stage_input(
        self,
        n: int,
        state: LipState,
        reference: VelocityReference,
        orientation_costs: Sequence[OrientationCost] = (),
        half_planes: Sequence[FootstepHalfPlane] = (),
    ) -> tuple[StageInput, PlanningFrame, int]:
        """Build the cycle's :class:`StageInput` (runs the first stage); returns it with the
        planning frame and the phase-offset key. Footsteps must be frozen up to ``n``."""
        p = self.parameters
        structure = horizon_structure(self.clock, n)
        j_now = structure.step
        fx, fy, fyaw = self._resolve(max(j_now - 1, 0))
        frame = PlanningFrame(np.array([fx, fy]), fyaw)
        c, s = math.cos(fyaw), math.sin(fyaw)
        cx, cy = state.com.tolist()
        vx, vy = state.com_velocity.tolist()
        zx, zy = state.zmp.tolist()
        cx, cy, zx, zy = cx - fx, cy - fy, zx - fx, zy - fy
        st = np.array(  # (x_c, x_c', x_z) per axis, planning frame
            [
                [c * cx + s * cy, c * vx + s * vy, c * zx + s * zy],
                [c * cy - s * cx, c * vy - s * vx, c * zy - s * zx],
            ]
        )
        n_fixed = len(structure.fixed)
        fixed_pos = np.empty((n_fixed, 2))
        yaws = np.empty(n_fixed + structure.n_free)
        for k, r in enumerate(structure.fixed):
            x, y, yaw = self._resolve(r if r == INITIAL_STANCE else j_now + r)
            dx, dy = x - fx, y - fy
            fixed_pos[k, 0] = c * dx + s * dy
            fixed_pos[k, 1] = -s * dx + c * dy
            yaws[k] = math.remainder(yaw - fyaw, 2.0 * math.pi)
        m = structure.n_free
        first_free = j_now + int(structure.free[0])
        s0 = int(self._feet[0].side)
        first_side = float(s0 if first_free % 2 == 0 else -s0)
        theta0 = float(yaws[int(structure.previous[0])])
        ts = self._step_duration
        if orientation_costs and p.formulation is not Formulation.SINGLE_STAGE:
            costs = tuple(
                OrientationCost(cst.footstep, cst.weight, cst.target - fyaw)
                for cst in orientation_costs
            )
            yaws[n_fixed:] = plan_orientations(
                theta0,
                m,
                omega=reference.omega,
                step_duration=ts,
                theta_max=p.theta_max,
                extra_costs=costs,
            )
        else:  # eq. 3.11 without extra terms: the closed form of plan_orientations
            step_yaw = min(max(reference.omega * ts, -p.theta_max), p.theta_max)
            yaws[n_fixed:] = theta0 + step_yaw * self._footstep_count[:m]
        cached = self._reference_cache
        if cached is not None and cached[0] == reference:
            vref = cached[1]
        else:
            ang = reference.omega * self._times
            ca, sa = np.cos(ang), np.sin(ang)
            vref = np.empty((ang.size, 2))
            np.subtract(reference.vx * ca, reference.vy * sa, out=vref[:, 0])
            np.add(reference.vx * sa, reference.vy * ca, out=vref[:, 1])
            vref.setflags(write=False)
            self._reference_cache = (reference, vref)
            self._nominal_cache.clear()
        nominal_key = (m, first_side)
        nominal_entry = self._nominal_cache.get(nominal_key)
        if nominal_entry is None:
            sides = first_side * self._alternating[:m]
            nominal = np.empty((m, 2))
            nominal[:, 0] = reference.vx * ts
            nominal[:, 1] = sides * p.lateral_distance + reference.vy * ts
            planar = np.array([reference.vx, reference.vy], dtype=float)
            for array in (sides, nominal, planar):
                array.setflags(write=False)
            nominal_entry = (sides, nominal, planar)
            self._nominal_cache[nominal_key] = nominal_entry
        sides, nominal, planar = nominal_entry
        tail = np.zeros(2)
        if p.tail is TailKind.ANTICIPATIVE and p.formulation is not Formulation.STANDARD:
            j0 = max(j_now, 1)
            step_yaw = 0.0 if j0 - 1 == max(j_now - 1, 0) else float(yaws[0])
            tail = anticipative_tail(
                eta=p.eta,
                delta=p.delta,
                clock=self.clock,
                sample=n,
                step_yaw=step_yaw,
                step_side=int(self.side(j0)),
                vx=reference.vx,
                vy=reference.vy,
                yaw_per_step=min(max(reference.omega * ts, -p.theta_max), p.theta_max),
                lateral_distance=p.lateral_distance,
                step_duration=ts,
                feasibility_x=p.feasibility_x,
                feasibility_y=p.feasibility_y,
            )
        rot = np.array([[c, s], [-s, c]])  # world -> frame
        planes = tuple(hp.in_frame(rot, frame.origin) for hp in half_planes)
        inp = StageInput(
            structure=structure,
            state=st,
            fixed_positions=fixed_pos,
            yaws=yaws,
            free_sides=sides,
            velocity_reference=vref,
            nominal_steps=nominal,
            omega=reference.omega,
            tail=tail,
            half_planes=planes,
            stance_half_width=self._stance_half_width,
            stance_half_length=self._stance_half_length,
            planar_velocity=planar,
        )
        return inp, frame, self.clock.offset_key(n)

    def plan(
        self,
        n: int,
        state: LipState,
        reference: VelocityReference,
        orientation_costs: Sequence[OrientationCost] = (),
        half_planes: Sequence[FootstepHalfPlane] = (),
    ) -> MpcSolution | None:
        """One MPC iteration at gait sample ``n`` (both stages and the solve); None if the QP
        is infeasible or the solver fails. Footsteps must be frozen up to ``n``."""
        inp, frame, offset = self.stage_input(n, state, reference, orientation_costs, half_planes)
        self._pending = (n, inp, frame)
        if self._solver_choice is SolverChoice.FAST:
            result, layout = self._fast.solve(offset, inp)
            x = result.x
        else:
            qp = assemble_qp(self.parameters, self.prediction, inp, self._row)
            layout = qp.layout
            x = solve_dense(qp)
        if x is None:
            return None
        return self._solution(n, x, layout, inp, frame)

    def _solution(
        self, n: int, x: FloatArray, layout: DecisionLayout, inp: StageInput, frame: PlanningFrame
    ) -> MpcSolution:
        n_samples = layout.n_samples
        m = layout.n_footsteps
        zdot = x[: 2 * n_samples].reshape(2, -1).T  # (N, 2), planning frame
        rhs = self._plan_rhs
        rhs[:3] = inp.state.T
        rhs[3:] = zdot
        c, s = math.cos(frame.yaw), math.sin(frame.yaw)
        rot_t = np.array([[c, s], [-s, c]])  # row vectors times rot^T = world
        # CoM (N rows), ZMP (N rows), footsteps (M rows) in the frame, rotated in one product
        local = self._local_rows[: 2 * n_samples + m]
        np.matmul(self._plans, rhs, out=local[: 2 * n_samples])
        local[2 * n_samples :] = x[2 * n_samples : 2 * n_samples + 2 * m].reshape(2, m).T
        world = local @ rot_t
        world += frame.origin
        n_fixed = len(inp.structure.fixed)
        yaws = (x[layout.footstep_yaw] if layout.with_yaw else inp.yaws[n_fixed:]).tolist()
        j_first = inp.structure.step + int(inp.structure.free[0])
        s0 = int(self._feet[0].side)
        side = s0 if j_first % 2 == 0 else -s0
        steps = []
        for k, (fx, fy) in enumerate(world[2 * n_samples :].tolist()):
            steps.append(_footstep(fx, fy, frame.yaw + yaws[k], side))
            side = -side
        return MpcSolution(
            sample=n,
            x=x,
            layout=layout,
            stage_input=inp,
            frame=frame,
            zmp_velocities=zdot @ rot_t,
            com_plan=world[:n_samples],
            zmp_plan=world[n_samples : 2 * n_samples],
            footsteps=tuple(steps),
            first_footstep=j_first,
        )

    # ----------------------------------------------------------------------------------------
    def _phase(self, n: int) -> tuple[GaitPhase, SwingTrajectory | None]:
        clock, p = self.clock, self.parameters
        j = clock.step_at(n)
        dt, t0 = p.delta, self._start
        if j == 0:
            phase = GaitPhase(
                PhaseKind.DOUBLE_SUPPORT,
                0,
                (self._feet[-1], self._feet[0]),
                None,
                None,
                t0,
                t0 + clock.n_double * dt,
            )
            return phase, None
        start = t0 + clock.step_start(j) * dt
        touch = t0 + clock.touchdown_sample(j) * dt
        if clock.phase_kind(n) is PhaseKind.SINGLE_SUPPORT:
            target = self._plan.get(j, self._feet[j - 2])
            lift = self._feet[j - 2]
            phase = GaitPhase(
                PhaseKind.SINGLE_SUPPORT, j, (self._feet[j - 1],), lift, target, start, touch
            )
            swing = SwingTrajectory(lift, target, start, touch, p.swing_height)
            return phase, swing
        phase = GaitPhase(
            PhaseKind.DOUBLE_SUPPORT,
            j,
            (self._feet[j - 1], self._feet[j]),
            None,
            None,
            touch,
            start + clock.n_step * dt,
        )
        return phase, None

    def _output(
        self, n: int, zdot: FloatArray, sol: MpcSolution, shift: int, status: SolveStatus
    ) -> LocomotionOutput:
        phase, swing = self._phase(n)
        j_next = self._last_fixed + 1
        upcoming = tuple(self._plan[j] for j in sorted(self._plan) if j >= j_next)  # a few
        com, zmp = sol.com_plan, sol.zmp_plan
        if shift:
            com = np.vstack([com[shift:], np.repeat(com[-1:], shift, axis=0)])
            zmp = np.vstack([zmp[shift:], np.repeat(zmp[-1:], shift, axis=0)])
        return LocomotionOutput(
            zmp_velocity=np.array(zdot, dtype=float),
            phase=phase,
            swing=swing,
            next_footsteps=upcoming,
            com_plan=com,
            zmp_plan=zmp,
            status=status,
            solve_time=0.0,
        )

    def _fallback(self, n: int, t: float) -> LocomotionOutput:
        last = self._last
        if self._status is SolveStatus.OK:
            _log.warning("IS-MPC falls back at t = %.3f s: %s", t, self.last_error or "QP failed")
        shift = -1 if last is None else n - last.sample
        if last is None or not 0 <= shift < self.parameters.n_samples:
            self._status = SolveStatus.FAILED
            phase, swing = self._phase(n)
            return LocomotionOutput(
                np.zeros(2),
                phase,
                swing,
                (),
                np.zeros((0, 2)),
                np.zeros((0, 2)),
                SolveStatus.FAILED,
                0.0,
            )
        self._status = SolveStatus.FALLBACK
        return self._output(n, last.zmp_velocities[shift], last, shift, SolveStatus.FALLBACK)
