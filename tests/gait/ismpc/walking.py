"""Closed-loop reduced-model walks for the IS-MPC tests (the product simulation lives in sim/).

The LIP is propagated exactly with the first planned ZMP velocity each cycle, and every sample
is checked: ZMP in the support polygon, footsteps in their feasibility regions, orientations
within theta_max, the stability constraint at the solution, the CoM bounded.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from coexistence.gait.footsteps import Footstep
from coexistence.gait.ismpc import Formulation, IsMpc, MpcParameters, SolverChoice
from coexistence.gait.ismpc.checks import feasibility_violation
from coexistence.gait.ismpc.stability import stability_rows
from coexistence.gait.lipm import LipState, propagate
from coexistence.gait.locomotion import SolveStatus, VelocityReference
from coexistence.gait.support import signed_distance, support_polygon

TOL = 1e-6


@dataclass
class WalkRecord:
    generator: IsMpc
    com: list[np.ndarray] = field(default_factory=list)
    zmp_margin: list[float] = field(default_factory=list)
    statuses: list[SolveStatus] = field(default_factory=list)
    stability_residual: list[float] = field(default_factory=list)
    com_to_support: list[float] = field(default_factory=list)
    times: list[float] = field(default_factory=list)
    final_state: LipState | None = None

    @property
    def footsteps(self) -> list[Footstep]:
        feet = self.generator.fixed_footsteps
        return [feet[j] for j in sorted(feet)]


def walk(
    params: MpcParameters,
    reference: Callable[[float], VelocityReference],
    duration: float,
    *,
    push: tuple[float, tuple[float, float]] | None = None,
    solver: SolverChoice = SolverChoice.FAST,
    check: bool = True,
) -> WalkRecord:
    """Walk ``duration`` (s); ``push`` = (time, CoM velocity jump (m/s))."""
    gen = IsMpc.standing(params, solver=solver)
    record = WalkRecord(gen)
    state = LipState.at_rest([0.0, 0.0])
    rows = stability_rows(
        params.eta, params.delta, params.n_samples, params.tail, n_step=params.n_step
    )
    for k in range(round(duration / params.delta)):
        t = k * params.delta
        if push is not None and abs(t - push[0]) < 0.5 * params.delta:
            state = LipState(state.com, state.com_velocity + np.asarray(push[1]), state.zmp)
        out = gen.step(t, state, reference(t))
        record.statuses.append(out.status)
        record.times.append(t)
        margin = signed_distance(state.zmp, support_polygon(out.phase, params.foot))
        record.zmp_margin.append(margin)
        sup = np.mean([f.position for f in out.phase.support], axis=0)
        record.com_to_support.append(float(np.linalg.norm(state.com - sup)))
        record.com.append(state.com.copy())
        sol = gen.last_solution
        if (
            sol is not None
            and sol.sample == gen.sample_at(t)
            and (params.formulation is not Formulation.STANDARD)
        ):
            inp = sol.stage_input
            z = sol.layout.zmp_velocities(sol.x)
            rhs = inp.state[:, 0] + inp.state[:, 1] / params.eta - inp.state[:, 2] - inp.tail
            record.stability_residual.append(
                float(np.max(np.abs(np.einsum("an,na->a", rows, z) - rhs)))
            )
        state = propagate(state, params.lip, out.zmp_velocity, params.delta)
        if check:
            assert out.status is SolveStatus.OK, (t, gen.last_error)
            assert margin >= -TOL, (t, margin)
            assert record.com_to_support[-1] < 0.25, t
    record.final_state = state
    if check:
        feet = record.footsteps
        for prev, foot in itertools.pairwise(feet[1:]):
            assert abs(math.remainder(foot.yaw - prev.yaw, 2 * math.pi)) <= params.theta_max + 1e-9
            if params.formulation is not Formulation.SINGLE_STAGE:
                assert feasibility_violation(params, prev, foot) <= TOL, (prev, foot)
        if record.stability_residual:
            assert max(record.stability_residual) < 1e-6
    return record


def constant(vx: float = 0.0, vy: float = 0.0, omega: float = 0.0):
    ref = VelocityReference(vx, vy, omega)
    return lambda t: ref
