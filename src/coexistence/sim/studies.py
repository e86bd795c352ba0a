"""Studies over many runs of the one loop: walking scenarios written in code, push sweeps.

:func:`walk_scenario` builds the :class:`~coexistence.sim.scenario.Scenario` a user would
write as a file (``[scenario]``, ``[ismpc]``, ``[[commands]]``, ``[[pushes]]``,
``[emergency_stop]``), validated by the same loader, so a study runs exactly what
``coexistence run`` would. :func:`push_recovery_sweep` finds, by bisection, the largest impulse
recovered per push direction and gait phase (thesis sec. 7.2), each trial one run of
:func:`~coexistence.sim.runner.run_scenario` judged by
:func:`~coexistence.behaviors.push_recovery.assess_recovery`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from coexistence.behaviors.push_recovery import RecoveryCriteria, RecoveryVerdict, assess_recovery
from coexistence.errors import ParameterError, require_positive
from coexistence.gait.footsteps import PhaseKind
from coexistence.gait.ismpc import MpcParameters
from coexistence.gait.locomotion import SolveStatus, VelocityReference
from coexistence.plants.disturbances import Push
from coexistence.sim.runner import RunResult, run_scenario
from coexistence.sim.scenario import Scenario, parse_scenario
from coexistence.sim.validation import mpc_set


def walk_scenario(
    robot: str,
    *,
    duration: float,
    reference: VelocityReference = VelocityReference(),  # noqa: B008 (frozen)
    start_time: float = 0.0,
    pushes: Sequence[Push] = (),
    stop_time: float | None = None,
    name: str = "study",
    model: str = "lipm",
) -> Scenario:
    """An IS-MPC walk of ``robot`` at ``reference`` (robot frame) from rest at the origin,
    the gait clock starting at ``start_time`` (s), for ``duration`` (s), with ``pushes``
    (world frame) and an emergency stop at ``stop_time`` (s, None: none)."""
    table: dict[str, object] = {
        "scenario": {"name": name, "robot": robot, "duration": duration, "model": model},
        "gait": {"generator": "ismpc"},
        "ismpc": {"start_time": start_time} if model == "lipm" else {},
        "commands": [
            {"time": start_time, "vx": reference.vx, "vy": reference.vy, "omega": reference.omega}
        ],
    }
    if pushes:
        table["pushes"] = [_push_table(p) for p in pushes]
    if stop_time is not None:
        table["emergency_stop"] = {"time": stop_time}
    return parse_scenario(table, source=f"<study {name}>")


def _push_table(push: Push) -> dict[str, object]:
    out: dict[str, object] = {"time": push.time}
    if push.impulse:
        out["impulse"] = list(push.impulse)
    else:
        out.update(force=list(push.force), duration=push.duration, rise_time=push.rise_time)
    return out


def push_time_at(parameters: MpcParameters, kind: PhaseKind, *, after: float) -> float:
    """The middle of the first single (or double) support that starts at or after ``after``
    (s), for a gait started at t = 0."""
    p = parameters
    n_first = p.n_initial
    j = max(1, math.ceil((after / p.delta - n_first) / p.n_step) + 1)
    start = n_first + (j - 1) * p.n_step
    offset = p.n_single // 2 if kind is PhaseKind.SINGLE_SUPPORT else p.n_single + p.n_double // 2
    return (start + offset) * p.delta


def push_run(
    robot: str,
    push: Push,
    *,
    reference: VelocityReference = VelocityReference(),  # noqa: B008 (frozen)
    criteria: RecoveryCriteria | None = None,
) -> tuple[RunResult, RecoveryVerdict]:
    """One push on a walk (stepping in place by default), run until ``criteria.settle_time``
    after it, and its verdict; a run that diverged (ended early by the runner) is not
    recovered."""
    crit = criteria or RecoveryCriteria()
    scenario = walk_scenario(
        robot, duration=push.time + crit.settle_time, reference=reference, pushes=(push,)
    )
    result = run_scenario(scenario)
    params = _parameters(result)
    if result.metrics_json().get("diverged"):
        after = [k for k in result.ticks if k.t >= push.time - 1e-9]
        failed = any(k.output.status is SolveStatus.FAILED for k in after)
        fallbacks = sum(k.output.status is SolveStatus.FALLBACK for k in after)
        last = result.ticks[-1].state
        divergence = float(np.linalg.norm(last.com - last.zmp))
        verdict = RecoveryVerdict(False, failed, fallbacks, math.nan, divergence, math.nan)
        return result, verdict
    verdict = assess_recovery(result.ticks, push_time=push.time, parameters=params, criteria=crit)
    return result, verdict


def _parameters(result: RunResult) -> MpcParameters:
    scenario = result.scenario
    assert scenario.ismpc is not None
    return mpc_set(scenario.ismpc, result.robot)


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
    robot: str,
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
) -> PushSweep:
    """Largest impulse (N s) recovered per direction and phase, by bisection on [0,
    ``max_impulse``] (``iterations`` halvings; assumes recovery is monotone in the magnitude).

    Args:
        robot: the robot (its IS-MPC set is ``parameters``, for the push times).
        mass: robot mass (kg), for the velocity jumps.
        reference: the gait (robot frame); default stepping in place.
        n_directions: directions evenly spread over the circle, the first from behind.
        phases: where in the gait the push lands (mid phase).
        warm_up: the push is in the first such phase after this time (s).
        max_impulse: upper end of the search (N s).
        iterations: bisection steps; resolution max_impulse / 2^iterations.
        criteria: recovery criteria (default :class:`RecoveryCriteria`).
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
        return push_run(robot, push, reference=ref, criteria=crit)[1].recovered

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
