"""A planned gait (thesis sec. 3.2): footsteps -> reference ZMP -> bounded CoM in closed form.

:class:`PlannedGait` bundles a footstep plan, its piecewise-linear ZMP (:mod:`.zmp`), the
bounded CoM of eq. 3.7-3.9 (:mod:`.closed_form`) and the swing-foot trajectories, and samples
them together with the ZMP margin to the support polygon.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.gait.closed_form import BoundedComTrajectory, ComSamples, rest_start_zmp
from coexistence.gait.footsteps import Footstep, FootstepPlan, GaitPhase, PhaseKind
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import LocomotionOutput, SolveStatus, VelocityReference
from coexistence.gait.support import closest_point_on_polygon, signed_distance, support_polygon
from coexistence.gait.swing import SwingTrajectory
from coexistence.gait.timing import FootGeometry
from coexistence.gait.zmp import PiecewiseLinearZmp, zmp_from_plan

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PlannedGait:
    """A footstep plan with its ZMP and bounded CoM trajectories.

    Build with :meth:`from_plan`. ``swing_height`` is the swing apex (m).
    """

    plan: FootstepPlan
    zmp: PiecewiseLinearZmp
    com: BoundedComTrajectory
    foot: FootGeometry
    swing_height: float

    @classmethod
    def from_plan(
        cls,
        plan: FootstepPlan,
        *,
        eta: float,
        foot: FootGeometry,
        swing_height: float,
        settle_time: float = 0.0,
        initial_com: ArrayLike | None = None,
    ) -> PlannedGait:
        """Plan the ZMP of ``plan`` and its bounded CoM (eta in 1/s, settle_time in s)."""
        zmp = zmp_from_plan(plan, settle_time=settle_time)
        c0 = None if initial_com is None else np.asarray(initial_com, dtype=float)
        return cls(plan, zmp, BoundedComTrajectory(zmp, eta, c0), foot, swing_height)

    @property
    def start_time(self) -> float:
        """First time the trajectories are defined (s)."""
        return float(self.zmp.times[0])

    def sample(self, t: ArrayLike) -> ComSamples:
        """CoM and ZMP at times ``t`` (s) (see :class:`ComSamples`)."""
        return self.com.sample(t)

    def zmp_margin(self, t: ArrayLike, zmp: ArrayLike) -> FloatArray:
        """Signed distance (m) of ``zmp`` (n, 2) to the support polygon at times ``t`` (n,)."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        zz = np.asarray(zmp, dtype=float).reshape(-1, 2)
        return np.array(
            [
                signed_distance(z, support_polygon(self.plan.phase_at(float(ti)), self.foot))
                for ti, z in zip(tt, zz, strict=True)
            ]
        )

    def stopped_at(self, t: float, state: LipState, step_width: float) -> PlannedGait:
        """This gait brought to a stop as soon as possible from time ``t`` (s).

        The step in progress completes; then the trailing foot is placed beside the last one
        (``step_width`` apart, m) and the ZMP comes to rest between them. The new ZMP starts at
        ``t`` with its first knot chosen so that the bounded CoM starts from the measured
        ``state`` with continuous velocity: x_u(t) equals the current capture point (eq. 5.15),
        by :func:`~coexistence.gait.closed_form.rest_start_zmp`. That knot is projected into the
        support polygon if it falls outside (a residual velocity jump then remains).
        """
        plan = self.plan
        phase = plan.phase_at(t)
        last = min(phase.step_index, plan.n_steps)
        feet = list(plan.footsteps[: last + 1])
        if last >= 1 and last < plan.n_steps:
            anchor = feet[-1]
            side = anchor.side.other
            offset = step_width * int(side)
            feet.append(
                Footstep(
                    anchor.x - math.sin(anchor.yaw) * offset,
                    anchor.y + math.cos(anchor.yaw) * offset,
                    anchor.yaw,
                    side,
                )
            )
        truncated = FootstepPlan(
            plan.initial_swing,
            tuple(feet),
            plan.timing,
            plan.start_time,
            plan.initial_double_support,
        )
        full = zmp_from_plan(truncated)
        later = full.times > t + 1e-9
        times = np.concatenate([[t], full.times[later]])
        points = np.vstack([full.evaluate(t), full.points[later]])
        zmp, z0 = rest_start_zmp(
            PiecewiseLinearZmp(times, points), self.com.eta, state.capture_point_at(self.com.eta)
        )
        polygon = support_polygon(phase, self.foot)
        if signed_distance(z0, polygon) < 0.0:
            points = zmp.points.copy()
            points[0] = closest_point_on_polygon(z0, polygon)
            zmp = PiecewiseLinearZmp(zmp.times, points)
        com = BoundedComTrajectory(zmp, self.com.eta, state.com)
        return PlannedGait(truncated, zmp, com, self.foot, self.swing_height)

    def swing_at(self, t: float) -> SwingTrajectory | None:
        """The swing in progress at ``t`` (s), None in double support."""
        phase = self.plan.phase_at(t)
        if phase.kind is not PhaseKind.SINGLE_SUPPORT:
            return None
        assert phase.swing_from is not None and phase.swing_to is not None
        return SwingTrajectory(
            phase.swing_from, phase.swing_to, phase.start, phase.end, self.swing_height
        )


class PlannedGaitGenerator:
    """A :class:`PlannedGait` played back as a :class:`LocomotionGenerator`.

    The plan is open loop: the measured state and the reference are ignored (the closed form
    already is the LIP motion for the planned ZMP). ``com_plan``/``zmp_plan`` hold the planned
    CoM/ZMP at t + i * ``preview_step`` for i = 1..``preview_samples``.
    """

    def __init__(
        self, gait: PlannedGait, *, preview_step: float = 0.01, preview_samples: int = 1
    ) -> None:
        self.gait = gait
        self._offsets = preview_step * np.arange(1, preview_samples + 1, dtype=float)

    def step(self, t: float, state: LipState, reference: VelocityReference) -> LocomotionOutput:
        """The planned output at time ``t`` (s)."""
        started = time.perf_counter()
        tt = max(t, self.gait.start_time)
        phase = self.gait.plan.phase_at(tt)
        preview = self.gait.sample(tt + self._offsets)
        upcoming = tuple(
            self.gait.plan.foot(j)
            for j in range(1, self.gait.plan.n_steps + 1)
            if self.gait.plan.touchdown_time(j) > tt
        )
        return LocomotionOutput(
            zmp_velocity=self.gait.zmp.velocity(tt),
            phase=phase,
            swing=self.gait.swing_at(tt),
            next_footsteps=upcoming,
            com_plan=preview.com,
            zmp_plan=preview.zmp,
            status=SolveStatus.OK,
            solve_time=time.perf_counter() - started,
            planned_state=LipState(preview.com[0], preview.com_velocity[0], preview.zmp[0]),
        )


class StandingGenerator:
    """Standing still in double support on ``feet`` with the CoM at rest at ``com`` (m, (2,)):
    the locomotion output of an idle robot."""

    def __init__(self, feet: tuple[Footstep, Footstep], com: ArrayLike) -> None:
        self.feet = feet
        self.state = LipState.at_rest(com)
        self._phase = GaitPhase(PhaseKind.DOUBLE_SUPPORT, 0, feet, None, None, 0.0, math.inf)

    def step(self, t: float, state: LipState, reference: VelocityReference) -> LocomotionOutput:
        return LocomotionOutput(
            zmp_velocity=np.zeros(2),
            phase=self._phase,
            swing=None,
            next_footsteps=(),
            com_plan=np.zeros((0, 2)),
            zmp_plan=np.zeros((0, 2)),
            status=SolveStatus.OK,
            solve_time=0.0,
            planned_state=self.state,
        )
