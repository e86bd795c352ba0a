"""The reduced-model (LIPM) closed loop.

At every control period: the locomotion generator plans from the *measured* LIP state (so pushes
and model errors are fed back), its ZMP velocity is held over the period and the state advances by
the exact LIP motion (eq. 3.10, :func:`coexistence.gait.lipm.propagate`), with pushes as exact
ZMP shifts / velocity jumps (:mod:`coexistence.sim.disturbances`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.gait.footsteps import Footstep
from coexistence.gait.lipm import LipModel, LipState, propagate
from coexistence.gait.locomotion import LocomotionGenerator, LocomotionOutput, VelocityReference
from coexistence.sim.disturbances import Push

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ClosedLoopTick:
    """One control period: the measured state at ``t`` and the generator's output."""

    t: float
    state: LipState
    reference: VelocityReference
    output: LocomotionOutput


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


def run_closed_loop(
    generator: LocomotionGenerator,
    *,
    model: LipModel,
    mass: float,
    initial_state: LipState,
    reference: Callable[[float, LipState], VelocityReference],
    duration: float,
    control_period: float,
    pushes: Sequence[Push] = (),
    on_tick: Callable[[ClosedLoopTick], bool | None] | None = None,
    start_time: float = 0.0,
) -> list[ClosedLoopTick]:
    """Run ``generator`` on the reduced model for ``duration`` (s); returns every tick.

    ``reference(t, state)`` gives the velocity command (scripted, or from a behavior);
    ``on_tick`` sees every tick and ends the run early by returning True. The clock runs
    from ``start_time`` (s) to ``start_time + duration``.
    """
    n = round(duration / control_period) + 1
    state = initial_state
    ticks: list[ClosedLoopTick] = []
    for k in range(n):
        t = start_time + k * control_period
        ref = reference(t, state)
        out = generator.step(t, state, ref)
        tick = ClosedLoopTick(t, state, ref, out)
        ticks.append(tick)
        if on_tick is not None and on_tick(tick):
            break
        state = step_lip(state, model, out.zmp_velocity, t, control_period, pushes, mass)
    return ticks


def touched_down_footsteps(ticks: Sequence[ClosedLoopTick]) -> FloatArray:
    """Footsteps in the order they first supported the robot: rows (time (s), x, y, yaw,
    side), shape (k, 5)."""
    seen: dict[Footstep, float] = {}
    for tick in ticks:
        for foot in tick.output.phase.support:
            seen.setdefault(foot, tick.t)
    return np.array(
        [(t, f.x, f.y, f.yaw, float(f.side)) for f, t in seen.items()], dtype=float
    ).reshape(-1, 5)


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

    def apply(self, output: LocomotionOutput, t: float, dt: float) -> None:
        """Advance from ``t`` by ``dt`` (s) with the locomotion output."""
        if output.planned_state is not None:
            self.state = output.planned_state
        else:
            self.state = step_lip(
                self.state, self.model, output.zmp_velocity, t, dt, self.pushes, self.mass
            )
