"""The metrics of the IS-MPC of a run (thesis sec. 3.3, 7.2).

Every run in which the IS-MPC walked (its parameters: :func:`coexistence.sim.validation.
mpc_set`, the robot's set with the ``[ismpc]`` overrides) gets :class:`MpcMetrics` (SI units):
mean tracked velocity against the mean reference, in the robot frame (the frame of the support
foot), and the turning rate; the largest violation of the ZMP constraint (eq. 3.13,
:func:`~coexistence.gait.ismpc.checks.zmp_box_violation`), of the kinematic constraint
(eq. 3.14) and of theta_max; the divergence flag (the run ends once the CoM is farther than
``divergence_distance`` from the support feet: the standard MPC at a short horizon,
Fig. 3.5); solver fallbacks and failures (the cycle times are the run's ``mpc_cycle_timing``:
median, p99, max and the first cycle, from :attr:`IsMpc.cycle_stats`); whether a push
was recovered (:func:`~coexistence.behaviors.push_recovery.assess_recovery`) and the emergency
stop's outcome (sec. 5.3); what the recovery ladder of infeasible cycles did
(:mod:`coexistence.gait.ismpc.recovery`: ``mpc_recovery``, :func:`recovery_json`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from coexistence.behaviors.emergency_stop import EmergencyStop
from coexistence.framework.loop import LoopTick
from coexistence.gait.footsteps import Footstep
from coexistence.gait.ismpc import MpcParameters
from coexistence.gait.ismpc.checks import (
    feasibility_violation,
    yaw_step_violation,
    zmp_box_violation,
)
from coexistence.gait.ismpc.recovery import RecoveryCounts
from coexistence.gait.locomotion import SolveStatus
from coexistence.sim.scenario import IsMpcSection


@dataclass(frozen=True)
class MpcMetrics:
    """IS-MPC closed-loop metrics (see the module docstring)."""

    formulation: str
    tail: str
    horizon_s: float
    mean_velocity_m_s: tuple[float, float]
    mean_reference_m_s: tuple[float, float]
    mean_turn_rate_rad_s: float
    mean_reference_turn_rate_rad_s: float
    max_zmp_constraint_violation_m: float
    max_kinematic_violation_m: float
    max_yaw_step_violation_rad: float
    diverged: bool
    diverged_at_s: float | None
    solver_fallbacks: int
    solver_failures: int
    mpc_recovery: dict[str, object] | None = None
    push_recovered: bool | None = None
    stop: dict[str, object] | None = None

    def to_json(self) -> dict[str, object]:
        return asdict(self)


def mpc_metrics(
    ticks: Sequence[LoopTick],
    walks: Sequence[EmergencyStop],
    params: MpcParameters,
    section: IsMpcSection,
    diverged_at: float | None,
) -> MpcMetrics:
    """:class:`MpcMetrics` of the ticks of a run whose walks were ``walks`` (in order)."""
    local_v = []
    for k in ticks:
        heading = k.output.phase.support[0].yaw
        c, s = math.cos(heading), math.sin(heading)
        vx, vy = k.state.com_velocity
        local_v.append((c * vx + s * vy, -s * vx + c * vy))
    kinematic: list[float] = []
    yaw_steps: list[float] = []
    feet: list[Footstep] = []
    for walk in walks:
        fixed = walk.mpc.fixed_footsteps
        steps = [fixed[j] for j in sorted(fixed)]
        kinematic += [feasibility_violation(params, a, b) for a, b in itertools.pairwise(steps[1:])]
        yaw_steps += [yaw_step_violation(params, a, b) for a, b in itertools.pairwise(steps[1:])]
        feet += steps
    duration = ticks[-1].t - ticks[0].t if len(ticks) > 1 else 0.0
    turn = (feet[-1].yaw - feet[1].yaw) / duration if len(feet) > 2 and duration > 0 else 0.0
    statuses = [k.output.status for k in ticks]
    return MpcMetrics(
        formulation=section.formulation,
        tail=section.tail,
        horizon_s=params.horizon,
        mean_velocity_m_s=tuple(np.mean(local_v, axis=0).tolist()),
        mean_reference_m_s=(
            float(np.mean([k.reference.vx for k in ticks])),
            float(np.mean([k.reference.vy for k in ticks])),
        ),
        mean_turn_rate_rad_s=float(turn),
        mean_reference_turn_rate_rad_s=float(np.mean([k.reference.omega for k in ticks])),
        max_zmp_constraint_violation_m=max(
            zmp_box_violation(params, k.state.zmp, k.output.phase) for k in ticks
        ),
        max_kinematic_violation_m=max(kinematic, default=0.0),
        max_yaw_step_violation_rad=max(yaw_steps, default=0.0),
        diverged=diverged_at is not None,
        diverged_at_s=diverged_at,
        solver_fallbacks=statuses.count(SolveStatus.FALLBACK),
        solver_failures=statuses.count(SolveStatus.FAILED),
        mpc_recovery=recovery_json(walks),
    )


def recovery_counts(walks: Sequence[EmergencyStop]) -> RecoveryCounts | None:
    """The recovery ladder's :class:`RecoveryCounts` summed over ``walks`` (the largest
    slack, the first fall-condition time); None if no walk had the ladder on."""
    counts = [w.mpc.recovery.counts for w in walks if w.mpc.recovery is not None]
    if not counts:
        return None
    falls = [c.fall_requested_at_s for c in counts if c.fall_requested_at_s is not None]
    return RecoveryCounts(
        widened_cycles=sum(c.widened_cycles for c in counts),
        softened_cycles=sum(c.softened_cycles for c in counts),
        failed_cycles=sum(c.failed_cycles for c in counts),
        capture_steps=sum(c.capture_steps for c in counts),
        episodes=sum(c.episodes for c in counts),
        max_slack_m=max(c.max_slack_m for c in counts),
        fall_requested_at_s=min(falls) if falls else None,
    )


def recovery_json(walks: Sequence[EmergencyStop]) -> dict[str, object] | None:
    """``metrics.json``'s ``mpc_recovery``: :meth:`RecoveryCounts.to_json` of
    :func:`recovery_counts` (``widened_cycles``, ``softened_cycles``, ``failed_cycles``,
    ``unrecovered_cycles``, ``capture_steps``, ``episodes``, ``max_slack_m``,
    ``fall_requested``, ``fall_requested_at_s``); None without the ladder."""
    counts = recovery_counts(walks)
    return None if counts is None else counts.to_json()
