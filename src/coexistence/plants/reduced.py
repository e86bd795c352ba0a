"""The reduced model (LIPM) as the robot of the framework loop.

At every control period the loop's generator plans from the *measured* LIP state (so pushes and
model errors are fed back); :meth:`ReducedModelRobot.apply` holds its ZMP velocity over the
period and advances the state by the exact LIP motion (eq. 3.10,
:func:`coexistence.gait.lipm.propagate`), with pushes as exact ZMP shifts / velocity jumps
(:mod:`coexistence.plants.disturbances`); a planned output is followed exactly.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from coexistence.gait.lipm import LipModel, LipState, propagate
from coexistence.gait.locomotion import LocomotionOutput
from coexistence.plants.disturbances import Push
from coexistence.world.frames import PlanFrame

IDENTITY = PlanFrame()

FloatArray = NDArray[np.float64]


def step_lip(
    state: LipState,
    model: LipModel,
    zmp_velocity: FloatArray,
    t: float,
    dt: float,
    pushes: Sequence[Push],
    mass: float,
) -> LipState:
    """Advance the LIP over [t, t + dt) with the pushes acting in that interval."""
    force = sum((p.force_at(t) for p in pushes), np.zeros(2))
    shift = force / (mass * model.eta**2)
    shifted = LipState(state.com, state.com_velocity, state.zmp - shift)
    nxt = propagate(shifted, model, zmp_velocity, dt)
    jump = sum((p.velocity_jump(t, t + dt, mass) for p in pushes), np.zeros(2))
    return LipState(nxt.com, nxt.com_velocity + jump, nxt.zmp + shift)


class ReducedModelRobot:
    """The reduced model as the robot of the framework loop (mutable state).

    :meth:`apply` advances one control period: a planned output (``planned_state`` set) is
    followed exactly, the closed form being the LIP solution; otherwise the ZMP velocity is
    integrated with the exact LIP motion under the pushes (:func:`step_lip`).
    """

    def __init__(
        self, model: LipModel, mass: float, state: LipState, pushes: Sequence[Push] = ()
    ) -> None:
        self.model = model
        self.mass = mass
        self.state = state
        self.pushes = tuple(pushes)

    def measure(self) -> LipState:
        """The measured LIP state (exact on the reduced model)."""
        return self.state

    @property
    def world_com(self) -> FloatArray:
        """CoM ground position (m, world), shape (2,)."""
        return self.state.com

    def contact(self) -> None:
        """The reduced model has no contact sensing (contacts are scripted events)."""
        return None

    def set_head_target(self, point: FloatArray | None) -> None:
        """The reduced model has no head."""

    def balance(self) -> None:
        """No r_fall estimate on the reduced model (it cannot fall: its ZMP is commanded)."""
        return None

    def camera_view(self, t: float) -> None:
        """The reduced model has no camera."""
        return None

    def arms(self) -> None:
        """The reduced model has no arms."""
        return None

    def command_body(self, command: object) -> None:
        """The reduced model has no upper body: head, hand and stop/fall postures are ignored."""

    @property
    def plan_frame(self) -> PlanFrame:
        """The identity: the LIP's feet are where they are planned."""
        return IDENTITY

    def apply(self, output: LocomotionOutput, t: float, dt: float) -> None:
        """Advance from ``t`` by ``dt`` (s) with the locomotion output."""
        if output.planned_state is not None:
            self.state = output.planned_state
        else:
            self.state = step_lip(
                self.state, self.model, output.zmp_velocity, t, dt, self.pushes, self.mass
            )
