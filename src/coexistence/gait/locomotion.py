"""The interface between the locomotion task generator and whatever runs it.

A :class:`LocomotionGenerator` (the IS-MPC, or a planned closed-form gait played back) is asked
once per control period for a :class:`LocomotionOutput`; the reduced-model simulation applies the
ZMP velocity over the period with the exact LIP motion (:func:`coexistence.gait.lipm.propagate`),
the full-body loop gives the CoM and feet to the kinematic controller.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import require_finite
from coexistence.gait.footsteps import Footstep, GaitPhase
from coexistence.gait.lipm import LipState
from coexistence.gait.swing import SwingTrajectory

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class VelocityReference:
    """High-level velocity command in the robot frame (thesis Fig. 3.3).

    Attributes:
        vx: sagittal velocity (m/s).
        vy: coronal velocity (m/s).
        omega: angular velocity about z (rad/s).
    """

    vx: float = 0.0
    vy: float = 0.0
    omega: float = 0.0

    def __post_init__(self) -> None:
        require_finite("velocity reference (vx, vy, omega)", (self.vx, self.vy, self.omega))

    def scaled(self, factor: float) -> VelocityReference:
        """The reference multiplied by ``factor`` (velocity scaling, thesis sec. 6.3)."""
        return VelocityReference(self.vx * factor, self.vy * factor, self.omega * factor)

    @property
    def is_zero(self) -> bool:
        return self.vx == 0.0 and self.vy == 0.0 and self.omega == 0.0


class SolveStatus(Enum):
    """Outcome of one locomotion-generator cycle; anything but OK is for the safety layer."""

    OK = "ok"
    FALLBACK = "fallback"  # the QP failed or was infeasible; the shifted previous plan is used
    FAILED = "failed"  # no plan at all (no previous plan to fall back on)


@dataclass(frozen=True)
class LocomotionOutput:
    """What the locomotion task generator gives for the next control period.

    Attributes:
        zmp_velocity: ZMP velocity to hold over the next control period (m/s), shape (2,).
        phase: the current gait phase (support feet, swing from/to).
        swing: the current swing-foot trajectory, None in double support.
        next_footsteps: the planned footsteps still to be touched down, in order.
        com_plan: predicted CoM positions over the horizon (m), shape (N, 2), may be empty.
        zmp_plan: predicted ZMP positions over the horizon (m), shape (N, 2), may be empty.
        status: solver outcome.
        solve_time: wall time of this cycle (s).
        planned_state: for generators that plan the CoM motion ahead (the closed-form gait),
            the LIP state the plan reaches one control period later; the reduced model follows
            it exactly (it is the LIP solution), the full body tracks it. None for the MPC,
            whose ZMP velocity the reduced model integrates.
    """

    zmp_velocity: FloatArray
    phase: GaitPhase
    swing: SwingTrajectory | None
    next_footsteps: tuple[Footstep, ...]
    com_plan: FloatArray
    zmp_plan: FloatArray
    status: SolveStatus
    solve_time: float
    planned_state: LipState | None = None


class LocomotionGenerator(Protocol):
    """A locomotion task generator stepped once per control period."""

    def step(self, t: float, state: LipState, reference: VelocityReference) -> LocomotionOutput:
        """Plan from the measured ``state`` at time ``t`` (s) towards ``reference``."""
        ...


class GaitTick(Protocol):
    """One recorded control period of a walk: the measured state at ``t`` (s), the velocity
    reference and the generator's output (e.g. the framework loop's tick)."""

    @property
    def t(self) -> float: ...

    @property
    def state(self) -> LipState: ...

    @property
    def reference(self) -> VelocityReference: ...

    @property
    def output(self) -> LocomotionOutput: ...
