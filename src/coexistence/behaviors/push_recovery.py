"""Push reaction of the IS-MPC on the reduced model (thesis sec. 7.2, Fig. 7.11).

The MPC re-plans every cycle from the measured state, so a push (a CoM velocity jump, or a force
over a duration: :class:`~coexistence.sim.disturbances.Push`) is seen at the next cycle and the
footsteps adapt: pushed from behind while stepping in place, the ZMP constraint (eq. 3.13)
forces the robot to step forward.

*Recovered* (:func:`assess_recovery`), for a push at ``t_push`` and a run ending
``settle_time`` after it:

1. no cycle from ``t_push`` on has status FAILED (FALLBACK cycles are tolerated);
2. at every cycle from ``t_push`` on the ZMP of the measured state is inside the support
   polygon of the current phase (soles; tolerance 1e-6 m);
3. over the last ``window`` seconds (default two gait periods, 4 T_s): every status is OK,
   |x_c - x_z| <= ``divergence_bound`` (the CoM has not run away from the ZMP) and the mean
   CoM velocity (net displacement over the window divided by its length, which removes the
   lateral sway of a periodic gait) is at most |v_ref| + ``speed_tolerance`` (back to bounded
   walking or stepping at the commanded speed).

:func:`push_recovery_sweep` finds by bisection the largest impulse recovered in each of
``n_directions`` directions (robot frame, 0 = from behind, counter-clockwise) with the push at
mid single support and at mid double support.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, require_positive
from coexistence.gait.footsteps import PhaseKind
from coexistence.gait.ismpc import IsMpc, MpcParameters, SolverChoice
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import SolveStatus, VelocityReference
from coexistence.gait.support import signed_distance, support_polygon
from coexistence.robots.nao import NAO_MPC
from coexistence.sim.disturbances import Push
from coexistence.sim.reduced_model import ClosedLoopTick, run_closed_loop, touched_down_footsteps

FloatArray = NDArray[np.float64]

#: NAO mass (kg), :data:`coexistence.robots.nao.NAO`.
NAO_MASS = 5.3


@dataclass(frozen=True)
class RecoveryCriteria:
    """When a push counts as recovered (module docstring), SI units.

    Attributes:
        settle_time: N, time after the push at which recovery is judged (s).
        window: the final interval over which the gait must be bounded (s); None: two gait
            periods (4 T_s).
        divergence_bound: largest |x_c - x_z| in the window (m).
        speed_tolerance: largest mean CoM speed above the commanded one in the window (m/s).
    """

    settle_time: float = 3.0
    window: float | None = None
    divergence_bound: float = 0.05
    speed_tolerance: float = 0.05

    def __post_init__(self) -> None:
        for name in ("settle_time", "divergence_bound", "speed_tolerance"):
            require_positive(f"RecoveryCriteria.{name}", getattr(self, name))
        if self.window is not None:
            require_positive("RecoveryCriteria.window", self.window)
        if self.window is not None and self.window > self.settle_time:
            raise ParameterError(
                f"window {self.window} s must not exceed settle_time {self.settle_time} s"
            )


@dataclass(frozen=True)
class RecoveryVerdict:
    """The outcome of :func:`assess_recovery`.

    Attributes:
        recovered: all three criteria hold.
        solver_failed: some cycle after the push had status FAILED.
        fallback_cycles: cycles after the push with status FALLBACK.
        min_zmp_margin: smallest signed distance of the ZMP to the support polygon after the
            push (m, positive inside).
        final_divergence: largest |x_c - x_z| in the final window (m).
        final_speed: mean CoM speed over the final window (m/s).
    """

    recovered: bool
    solver_failed: bool
    fallback_cycles: int
    min_zmp_margin: float
    final_divergence: float
    final_speed: float


def assess_recovery(
    ticks: Sequence[ClosedLoopTick],
    *,
    push_time: float,
    parameters: MpcParameters,
    criteria: RecoveryCriteria,
) -> RecoveryVerdict:
    """Judge a run (module docstring); ``ticks`` must extend ``settle_time`` past the push."""
    after = [k for k in ticks if k.t >= push_time - 1e-9]
    if not after or after[-1].t < push_time + criteria.settle_time - parameters.delta - 1e-9:
        raise ParameterError(
            f"the run must last settle_time = {criteria.settle_time} s after the push "
            f"at {push_time} s"
        )
    end = push_time + criteria.settle_time
    judged = [k for k in after if k.t <= end + 1e-9]
    failed = any(k.output.status is SolveStatus.FAILED for k in judged)
    fallback = sum(k.output.status is SolveStatus.FALLBACK for k in judged)
    margin = min(
        signed_distance(k.state.zmp, support_polygon(k.output.phase, parameters.foot))
        for k in judged
    )
    length = criteria.window or min(4.0 * parameters.step_duration, criteria.settle_time)
    window = [k for k in judged if k.t >= end - length - 1e-9]
    divergence = max(float(np.linalg.norm(k.state.com - k.state.zmp)) for k in window)
    elapsed = max(window[-1].t - window[0].t, parameters.delta)
    speed = float(np.linalg.norm(window[-1].state.com - window[0].state.com)) / elapsed
    commanded = max(math.hypot(k.reference.vx, k.reference.vy) for k in window)
    all_ok = all(k.output.status is SolveStatus.OK for k in window)
    recovered = (
        not failed
        and margin >= -1e-6
        and all_ok
        and divergence <= criteria.divergence_bound
        and speed <= commanded + criteria.speed_tolerance
    )
    return RecoveryVerdict(recovered, failed, fallback, margin, divergence, speed)


@dataclass(frozen=True)
class PushScenario:
    """A push on a walking (or stepping-in-place) IS-MPC robot on the reduced model.

    Attributes:
        parameters: the IS-MPC set (NAO-class by default).
        reference: the velocity command (robot frame); zero = stepping in place.
        push: the push (world frame; the robot starts at the origin facing +x).
        mass: robot mass (kg).
        criteria: when the push counts as recovered; the run lasts until
            ``push.time + criteria.settle_time``.
        solver: the IS-MPC solver path.
    """

    parameters: MpcParameters = field(default_factory=NAO_MPC.replace)
    reference: VelocityReference = field(default_factory=VelocityReference)
    push: Push = field(default_factory=lambda: Push(2.2, impulse=(0.4, 0.0)))
    mass: float = NAO_MASS
    criteria: RecoveryCriteria = field(default_factory=RecoveryCriteria)
    solver: SolverChoice = SolverChoice.FAST

    def __post_init__(self) -> None:
        require_positive("mass (kg)", self.mass)

    @property
    def duration(self) -> float:
        """Simulated time (s)."""
        return self.push.time + self.criteria.settle_time


@dataclass(frozen=True)
class PushRun:
    """A simulated push.

    Attributes:
        scenario: what was run.
        ticks: every control period.
        footsteps: touched-down footsteps, rows (time (s), x, y, yaw, side), shape (k, 5).
        verdict: recovery assessment.
    """

    scenario: PushScenario
    ticks: tuple[ClosedLoopTick, ...]
    footsteps: FloatArray
    verdict: RecoveryVerdict

    def footsteps_after_push(self) -> FloatArray:
        """Rows of ``footsteps`` touched down after the push, shape (k, 5)."""
        return self.footsteps[self.footsteps[:, 0] > self.scenario.push.time]


def simulate_push(scenario: PushScenario) -> PushRun:
    """Run ``scenario`` on the reduced model and assess the recovery."""
    p = scenario.parameters
    mpc = IsMpc.standing(p, solver=scenario.solver)
    ref = scenario.reference
    ticks = run_closed_loop(
        mpc,
        model=p.lip,
        mass=scenario.mass,
        initial_state=LipState.at_rest([0.0, 0.0]),
        reference=lambda t, s: ref,
        duration=scenario.duration,
        control_period=p.delta,
        pushes=(scenario.push,),
    )
    verdict = assess_recovery(
        ticks, push_time=scenario.push.time, parameters=p, criteria=scenario.criteria
    )
    return PushRun(scenario, tuple(ticks), touched_down_footsteps(ticks), verdict)


def stepping_in_place_push() -> PushScenario:
    """Fig. 7.11 on the NAO-class set: stepping in place, pushed from behind at t = 2.2 s (mid
    single support) with 0.4 N s (a CoM velocity jump of 0.075 m/s): the robot steps forward
    and recovers."""
    return PushScenario()


# ------------------------------------------------------------------------------------------
# Sweep


def push_time_at(parameters: MpcParameters, kind: PhaseKind, *, after: float) -> float:
    """The middle of the first single (or double) support that starts at or after ``after``
    (s), for a gait started at t = 0."""
    p = parameters
    n_first = p.n_initial
    j = max(1, math.ceil((after / p.delta - n_first) / p.n_step) + 1)
    start = n_first + (j - 1) * p.n_step
    offset = p.n_single // 2 if kind is PhaseKind.SINGLE_SUPPORT else p.n_single + p.n_double // 2
    return (start + offset) * p.delta


@dataclass(frozen=True)
class SweepEntry:
    """Largest recovered impulse for one direction and phase.

    Attributes:
        direction: push direction in the robot frame (rad; 0 = from behind, i.e. pushing +x).
        phase: single or double support at the push.
        push_time: when the push was applied (s).
        impulse: largest recovered impulse magnitude (N s), within ``resolution``.
        velocity_jump: impulse / mass (m/s).
        saturated: the largest impulse tried was recovered (the limit is at least this).
    """

    direction: float
    phase: PhaseKind
    push_time: float
    impulse: float
    velocity_jump: float
    saturated: bool


@dataclass(frozen=True)
class PushSweep:
    """Result of :func:`push_recovery_sweep`; ``entries`` ordered by phase then direction."""

    entries: tuple[SweepEntry, ...]
    mass: float
    max_impulse: float
    resolution: float
    trials: int


def push_recovery_sweep(
    parameters: MpcParameters,
    *,
    mass: float,
    reference: VelocityReference | None = None,
    n_directions: int = 8,
    phases: Sequence[PhaseKind] = (PhaseKind.SINGLE_SUPPORT, PhaseKind.DOUBLE_SUPPORT),
    warm_up: float = 2.0,
    max_impulse: float = 2.0,
    iterations: int = 7,
    criteria: RecoveryCriteria | None = None,
    solver: SolverChoice = SolverChoice.FAST,
) -> PushSweep:
    """Largest impulse (N s) recovered per direction and phase, by bisection on [0,
    ``max_impulse``] (``iterations`` halvings; assumes recovery is monotone in the magnitude).

    Args:
        parameters: the IS-MPC set.
        mass: robot mass (kg).
        reference: the gait (robot frame); default stepping in place.
        n_directions: directions evenly spread over the circle, the first from behind.
        phases: where in the gait the push lands (mid phase).
        warm_up: the push is in the first such phase after this time (s).
        max_impulse: upper end of the search (N s).
        iterations: bisection steps; resolution max_impulse / 2^iterations.
        criteria: recovery criteria (default :class:`RecoveryCriteria`).
        solver: IS-MPC solver path.
    """
    if n_directions < 1:
        raise ParameterError(f"n_directions must be >= 1, got {n_directions}")
    require_positive("max_impulse (N s)", max_impulse)
    ref = reference or VelocityReference()
    crit = criteria or RecoveryCriteria()
    trials = 0

    def recovered(direction: float, t_push: float, magnitude: float) -> bool:
        nonlocal trials
        trials += 1
        push = Push(
            t_push, impulse=(magnitude * math.cos(direction), magnitude * math.sin(direction))
        )
        scenario = PushScenario(parameters, ref, push, mass, crit, solver)
        return simulate_push(scenario).verdict.recovered

    entries = []
    for kind in phases:
        t_push = push_time_at(parameters, kind, after=warm_up)
        for d in range(n_directions):
            direction = 2.0 * math.pi * d / n_directions
            lo, hi = 0.0, max_impulse
            saturated = recovered(direction, t_push, hi)
            if saturated:
                lo = hi
            else:
                for _ in range(iterations):
                    mid = 0.5 * (lo + hi)
                    if recovered(direction, t_push, mid):
                        lo = mid
                    else:
                        hi = mid
            entries.append(SweepEntry(direction, kind, t_push, lo, lo / mass, saturated))
    return PushSweep(tuple(entries), mass, max_impulse, max_impulse / 2**iterations, trials)
