"""Replanning at a lower rate than the control period: the plan played back in between.

:class:`MultiRateGenerator` runs a walking generator (the IS-MPC, or the emergency stop around
it) every ``every``-th control period and, in between, returns its last plan shifted by the
elapsed samples: CoM and ZMP plans from the current sample on, the ZMP velocity of that
sample (the IS-MPC's own model: piecewise-constant ZMP velocity over delta, eq. 3.10). Each
replan starts from the state measured at that period, so the feedback is kept; only its rate
is divided. ``every`` should divide the gait's single, double and initial double support
samples so that every phase change falls on a replanning period (a played-back tick reports
the last replan's phase and swing).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Protocol

from coexistence.errors import ParameterError
from coexistence.gait.ismpc.orientation_stage import OrientationCost
from coexistence.gait.ismpc.problem import FootstepHalfPlane
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import LocomotionOutput, VelocityReference


class WalkingGenerator(Protocol):
    """A generator stepped with the footstep-adaptation hooks (eq. 5.13/5.14)."""

    def step(
        self,
        t: float,
        state: LipState,
        reference: VelocityReference,
        *,
        orientation_costs: Sequence[OrientationCost] = (),
        half_planes: Sequence[FootstepHalfPlane] = (),
    ) -> LocomotionOutput: ...


class MultiRateGenerator:
    """Runs ``generator`` every ``every``-th call and plays its plan back in between (module
    docstring); ``delta`` (s) is the generator's sampling time, the control period."""

    def __init__(self, generator: WalkingGenerator, *, every: int, delta: float) -> None:
        if every < 1:
            raise ParameterError(f"every must be a positive number of periods, got {every}")
        if not delta > 0.0:
            raise ParameterError(f"delta must be > 0 s, got {delta!r}")
        self.generator = generator
        self.every = every
        self.delta = delta
        self._last: LocomotionOutput | None = None
        self._age = 0

    def step(
        self,
        t: float,
        state: LipState,
        reference: VelocityReference,
        *,
        orientation_costs: Sequence[OrientationCost] = (),
        half_planes: Sequence[FootstepHalfPlane] = (),
    ) -> LocomotionOutput:
        """Replan (every ``every``-th call, or without a usable plan) or play back."""
        last = self._last
        if last is None or self._age + 1 >= self.every or len(last.zmp_plan) <= self._age + 2:
            self._last = self.generator.step(
                t, state, reference, orientation_costs=orientation_costs, half_planes=half_planes
            )
            self._age = 0
            return self._last
        self._age += 1
        s = self._age
        zmp = last.zmp_plan
        return dataclasses.replace(
            last,
            zmp_velocity=(zmp[s] - zmp[s - 1]) / self.delta,
            com_plan=last.com_plan[s:],
            zmp_plan=zmp[s:],
            solve_time=0.0,
        )
