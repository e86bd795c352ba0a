"""The two sides of the humanoid pursuit-evasion game (thesis ch. 7.2) in the one loop.

The robot is the *evader*: the framework loop walks it with the IS-MPC, the supervisor
switched off, its task the evader law of eq. 5.5 (:class:`EvaderTask`: constant speed
v_bar, eq. 5.4, heading orthogonal to the line of sight, away from the pursuer) and footstep
adaptation around the known obstacles (eq. 5.13/5.14). The *pursuer* is a second reduced-model
humanoid of the world (:class:`HumanoidPursuer`), stepped by the runner after each tick: its
own IS-MPC with the pursuer law of eq. 5.12 towards the robot and the same adaptation.

Pose of an agent for the laws: position = CoM (m, world), heading = yaw of its most recently
touched-down footstep (the walking direction; the CoM itself sways laterally). The other agent
is not an obstacle: the pursuer's task is to reach the evader.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from coexistence.behaviors.footstep_adaptation import (
    FootstepAdaptation,
    FootstepAdaptationParameters,
)
from coexistence.behaviors.pursuit_evasion import (
    PursuitEvasionParameters,
    evader_command,
    pursuer_command,
)
from coexistence.framework.loop import OperatorInputs
from coexistence.gait.footsteps import Footstep
from coexistence.gait.ismpc import IsMpc, MpcParameters, SolverChoice
from coexistence.gait.lipm import LipState, propagate
from coexistence.gait.locomotion import LocomotionOutput, SolveStatus, VelocityReference
from coexistence.safety import TaskKind
from coexistence.world.shapes import Shape

FloatArray = NDArray[np.float64]


class HumanoidPursuer:
    """The pursuer: a reduced-model humanoid walked by its own IS-MPC (module docstring).
    Mutable; its history is kept for the recording.

    Args:
        pose: start pose (x (m), y (m), theta (rad)), standing at rest.
        mpc: its IS-MPC set; game: the laws' speeds and gains.
        adaptation: footstep adaptation; obstacles: static obstacles (world).
        solver: the IS-MPC solver path.
    """

    def __init__(
        self,
        pose: tuple[float, float, float],
        *,
        mpc: MpcParameters,
        game: PursuitEvasionParameters,
        adaptation: FootstepAdaptationParameters,
        obstacles: tuple[Shape, ...],
        solver: SolverChoice,
    ) -> None:
        x, y, theta = pose
        self.parameters = mpc
        self.game = game
        self.obstacles = obstacles
        self.mpc = IsMpc.standing(mpc, x=x, y=y, yaw=theta, solver=solver)
        self.state = LipState.at_rest([x, y])
        self._adaptation = FootstepAdaptation(adaptation)
        self._heading = theta
        self._last: LocomotionOutput | None = None
        self.history: list[tuple[float, float, float, float, float, float, float]] = []
        """Per step: t (s), CoM x, y (m), heading (rad), omega (rad/s), ZMP x, y (m)."""
        self.statuses: list[SolveStatus] = []
        self.min_half_plane_margin = math.inf

    @property
    def position(self) -> FloatArray:
        """CoM ground position (m, world), shape (2,)."""
        return self.state.com

    @property
    def heading(self) -> float:
        """Yaw (rad) of its most recently touched-down footstep."""
        return self._last.phase.support[-1].yaw if self._last is not None else self._heading

    def step(self, t: float, target: FloatArray) -> None:
        """One control period from ``t`` (s) pursuing ``target`` (2,) (m, world)."""
        c, h = self.state.com, self.heading
        v, w = pursuer_command((c[0], c[1], h), target, self.game)
        hooks = self._adaptation.hooks_for(self.mpc, t, c, h, self.obstacles)
        out = self.mpc.step(
            t,
            self.state,
            VelocityReference(v, 0.0, w),
            orientation_costs=hooks.orientation_costs,
            half_planes=hooks.half_planes,
        )
        solution = self.mpc.last_solution
        if hooks.terms and out.status is SolveStatus.OK and solution is not None:
            margin = min(
                term.margin(f.position) for term in hooks.terms for f in solution.footsteps
            )
            self.min_half_plane_margin = min(self.min_half_plane_margin, margin)
        self.history.append((t, c[0], c[1], h, w, self.state.zmp[0], self.state.zmp[1]))
        self.statuses.append(out.status)
        self._last = out
        self.state = propagate(
            self.state, self.parameters.lip, out.zmp_velocity, self.parameters.delta
        )

    def footsteps(self) -> FloatArray:
        """Its fixed footsteps in order, rows (x, y, yaw, side), shape (k, 4)."""
        fixed = self.mpc.fixed_footsteps
        rows = [_row(fixed[j]) for j in sorted(fixed)]
        return np.array(rows, dtype=float).reshape(-1, 4)


def _row(f: Footstep) -> tuple[float, float, float, float]:
    return (f.x, f.y, f.yaw, float(f.side))


class EvaderTask:
    """The robot's task in the game: the evader law of eq. 5.5 against the pursuer, as a
    reference-velocity task (robot frame) each period. ``bind`` gives it the robot's pose
    source (the loop's CoM and heading) once the loop exists."""

    def __init__(self, pursuer: HumanoidPursuer, game: PursuitEvasionParameters) -> None:
        self.pursuer = pursuer
        self.game = game
        self._pose: tuple[object, object] | None = None

    def bind(self, com: object, heading: object) -> None:
        """``com()`` -> (2,) m and ``heading()`` -> rad of the robot, world frame."""
        self._pose = (com, heading)

    def __call__(self, t: float) -> OperatorInputs:
        assert self._pose is not None, "EvaderTask.bind() before the first tick"
        com, heading = (f() for f in self._pose)  # type: ignore[operator]
        v, w = evader_command((com[0], com[1], heading), self.pursuer.position, self.game)
        return OperatorInputs(
            task=TaskKind.REFERENCE_VELOCITY, velocity=VelocityReference(v, 0.0, w)
        )
