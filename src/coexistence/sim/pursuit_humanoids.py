"""Pursuit-evasion with two IS-MPC humanoids among obstacles (thesis ch. 7.1-7.2, Fig. 7.5,
7.7-7.10).

Each robot is a reduced-model (LIP) humanoid driven by its own :class:`IsMpc`. Every control
cycle both decide from the same sampled poses with the unicycle laws of
:mod:`coexistence.behaviors.pursuit_evasion` (pursuer eq. 5.12, evader eq. 5.5, constant speed
eq. 5.4), turned into the robot-frame reference ``VelocityReference(vx=v, vy=0, omega)``; each
adapts its footsteps to the obstacles (eq. 5.13/5.14, :mod:`.footstep_adaptation`).

Pose of a robot for the laws: position = CoM (m, world), heading = yaw of its most recently
touched-down footstep (the walking direction; the CoM itself sways laterally).

The other robot is *not* an obstacle by default: the pursuer's task is to reach the evader, and
a forbidden half-plane towards it would contradict the game; on the limit cycle the robots stay
sqrt(2) v / k apart (0.71 m with the thesis values). ``avoid_other_robot`` adds it as a disc of
``robot_radius`` for both (a safety option).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.behaviors.footstep_adaptation import (
    FootstepAdaptation,
    FootstepAdaptationParameters,
    sole_clearance,
)
from coexistence.behaviors.pursuit_evasion import (
    LimitCycle,
    PursuitEvasionParameters,
    PursuitEvasionResult,
    evader_command,
    measure_limit_cycle,
    pursuer_command,
)
from coexistence.errors import ParameterError, require_positive
from coexistence.gait.footsteps import Footstep
from coexistence.gait.ismpc import IsMpc, MpcParameters, SolverChoice
from coexistence.gait.lipm import LipState, propagate
from coexistence.gait.locomotion import LocomotionOutput, SolveStatus, VelocityReference
from coexistence.robots.nao import NAO_MPC
from coexistence.world.shapes import Disc, Segment, Shape

FloatArray = NDArray[np.float64]

#: Thesis ch. 7.2: v_bar = 0.1 m/s, k = 0.2 rad/s, 100 Hz.
THESIS_GAME = PursuitEvasionParameters.identical(0.1, 0.2, control_period=0.01)


def _nao() -> MpcParameters:
    return NAO_MPC


@dataclass(frozen=True)
class HumanoidPursuitEvasionParameters:
    """Parameters of the humanoid game.

    Attributes:
        mpc: IS-MPC set of both robots (NAO-class of ch. 7.2 by default); its ``delta`` must
            equal the game's control period.
        game: speeds and gains of the unicycle laws (thesis: v = 0.1 m/s, k = 0.2 rad/s).
        adaptation: footstep adaptation (thesis k_obs = 0.05; lambda, range).
        obstacles: static obstacles (world).
        avoid_other_robot: also treat the other robot as a disc obstacle.
        robot_radius: that disc's radius (m).
        solver: IS-MPC solver path (REFERENCE is the faster one when the obstacle hooks change
            every cycle, FAST without obstacles).
    """

    mpc: MpcParameters = field(default_factory=_nao)
    game: PursuitEvasionParameters = THESIS_GAME
    adaptation: FootstepAdaptationParameters = field(
        default_factory=lambda: FootstepAdaptationParameters.for_mpc(NAO_MPC)
    )
    obstacles: tuple[Shape, ...] = ()
    avoid_other_robot: bool = False
    robot_radius: float = 0.15
    solver: SolverChoice | None = None

    def __post_init__(self) -> None:
        if abs(self.mpc.delta - self.game.control_period) > 1e-12:
            raise ParameterError(
                f"the game's control period {self.game.control_period} s must equal the "
                f"IS-MPC delta {self.mpc.delta} s"
            )
        require_positive("robot_radius (m)", self.robot_radius)
        object.__setattr__(self, "obstacles", tuple(self.obstacles))

    @property
    def solver_choice(self) -> SolverChoice:
        """The solver used: ``solver`` or, if None, REFERENCE with obstacles, else FAST."""
        if self.solver is not None:
            return self.solver
        if self.obstacles or self.avoid_other_robot:
            return SolverChoice.REFERENCE
        return SolverChoice.FAST


@dataclass(frozen=True)
class HumanoidPursuitEvasionResult:
    """A humanoid pursuit-evasion run; index 0 = pursuer, 1 = evader where stacked.

    Attributes:
        t: times (s), shape (n,).
        com: CoM positions (m, world), shape (2, n, 2).
        heading: headings used by the laws (rad), shape (2, n).
        omega: commanded angular velocities (rad/s), shape (2, n).
        zmp: ZMP positions (m), shape (2, n, 2).
        footsteps: touched-down footsteps per robot, rows (x, y, yaw, side), shapes (k_r, 4),
            in order (f_-1, f_0, ...).
        half_plane_margin: per tick the smallest n_obs^T (p_f - B) over the cycle's
            half-planes and planned decision footsteps (m; nan without constraint or solution),
            shape (2, n); >= 0 means no planned footstep in a forbidden half-plane.
        status: per robot and tick the solver outcome, shape (2, n) of :class:`SolveStatus`.
        parameters: the run's parameters.
    """

    t: FloatArray
    com: FloatArray
    heading: FloatArray
    omega: FloatArray
    zmp: FloatArray
    footsteps: tuple[FloatArray, FloatArray]
    half_plane_margin: FloatArray
    status: tuple[tuple[SolveStatus, ...], tuple[SolveStatus, ...]]
    parameters: HumanoidPursuitEvasionParameters

    def as_unicycle_result(self) -> PursuitEvasionResult:
        """The CoM paths and headings as a :class:`PursuitEvasionResult` (for
        :func:`measure_limit_cycle`)."""
        poses = [np.column_stack([self.com[r], self.heading[r]]) for r in (0, 1)]
        return PursuitEvasionResult(self.t, poses[0], poses[1], self.parameters.game)

    def limit_cycle(self, *, tail: float) -> LimitCycle:
        """Relative orientation and circles over the last ``tail`` seconds."""
        return measure_limit_cycle(self.as_unicycle_result(), tail=tail)

    def clearance(self) -> float:
        """Smallest distance (m) from any touched-down sole of either robot to any static
        obstacle (inf without obstacles)."""
        foot = self.parameters.mpc.foot
        obstacles = self.parameters.obstacles
        return min(sole_clearance(f[:, :3], foot, obstacles) for f in self.footsteps)

    @property
    def min_half_plane_margin(self) -> float:
        """The smallest of ``half_plane_margin`` (m; inf if never constrained)."""
        m = self.half_plane_margin[np.isfinite(self.half_plane_margin)]
        return float(m.min()) if m.size else math.inf


def _heading(out: LocomotionOutput | None, initial: float) -> float:
    if out is None:
        return initial
    return out.phase.support[-1].yaw


def simulate_humanoid_pursuit_evasion(
    pursuer_pose: ArrayLike,
    evader_pose: ArrayLike,
    parameters: HumanoidPursuitEvasionParameters,
    *,
    duration: float,
) -> HumanoidPursuitEvasionResult:
    """Run the coupled game for ``duration`` (s) from standing poses (x, y, theta) (m, rad):
    each robot starts at rest with its feet ell apart around the pose."""
    require_positive("duration (s)", duration)
    prm = parameters
    p = prm.mpc
    poses = [np.asarray(pose, dtype=float) for pose in (pursuer_pose, evader_pose)]
    for name, pose in zip(("pursuer_pose", "evader_pose"), poses, strict=True):
        if pose.shape != (3,) or not np.all(np.isfinite(pose)):
            raise ParameterError(f"{name} must be a finite (x, y, theta), got {pose}")
    mpcs = [
        IsMpc.standing(p, x=float(q[0]), y=float(q[1]), yaw=float(q[2]), solver=prm.solver_choice)
        for q in poses
    ]
    states = [LipState.at_rest(q[:2]) for q in poses]
    adaptation = FootstepAdaptation(prm.adaptation)
    n = math.ceil(duration / p.delta - 1e-9) + 1
    com = np.empty((2, n, 2))
    zmp = np.empty((2, n, 2))
    heading = np.empty((2, n))
    omega = np.empty((2, n))
    margin = np.full((2, n), np.nan)
    status: list[list[SolveStatus]] = [[], []]
    last: list[LocomotionOutput | None] = [None, None]
    for k in range(n):
        t = k * p.delta
        h = [_heading(last[r], float(poses[r][2])) for r in (0, 1)]
        c = [states[r].com for r in (0, 1)]
        commands = (
            pursuer_command((c[0][0], c[0][1], h[0]), c[1], prm.game),
            evader_command((c[1][0], c[1][1], h[1]), c[0], prm.game),
        )
        for r in (0, 1):
            obstacles: tuple[Shape, ...] = prm.obstacles
            if prm.avoid_other_robot:
                obstacles = (*obstacles, Disc(c[1 - r].copy(), prm.robot_radius))
            hooks = adaptation.hooks_for(mpcs[r], t, c[r], h[r], obstacles)
            v, w = commands[r]
            out = mpcs[r].step(
                t,
                states[r],
                VelocityReference(v, 0.0, w),
                orientation_costs=hooks.orientation_costs,
                half_planes=hooks.half_planes,
            )
            sol = mpcs[r].last_solution
            if hooks.terms and out.status is SolveStatus.OK and sol is not None:
                margin[r, k] = min(
                    term.margin(f.position) for term in hooks.terms for f in sol.footsteps
                )
            com[r, k], zmp[r, k] = states[r].com, states[r].zmp
            heading[r, k], omega[r, k] = h[r], w
            status[r].append(out.status)
            last[r] = out
        states = [propagate(states[r], p.lip, last[r].zmp_velocity, p.delta) for r in (0, 1)]  # type: ignore[union-attr]

    def feet(mpc: IsMpc) -> FloatArray:
        fixed = mpc.fixed_footsteps
        rows = [_row(fixed[j]) for j in sorted(fixed)]
        return np.array(rows, dtype=float).reshape(-1, 4)

    return HumanoidPursuitEvasionResult(
        t=np.arange(n, dtype=float) * p.delta,
        com=com,
        heading=heading,
        omega=omega,
        zmp=zmp,
        footsteps=(feet(mpcs[0]), feet(mpcs[1])),
        half_plane_margin=margin,
        status=(tuple(status[0]), tuple(status[1])),
        parameters=prm,
    )


def _row(f: Footstep) -> tuple[float, float, float, float]:
    return (f.x, f.y, f.yaw, float(f.side))


# ------------------------------------------------------------------------------------------
# Scenario-ready settings (thesis Fig. 7.7-7.10)


@dataclass(frozen=True)
class PursuitEvasionScenario:
    """Start poses, duration and parameters of one humanoid pursuit-evasion scenario.

    Attributes:
        pursuer_pose, evader_pose: start poses (x (m), y (m), theta (rad)).
        duration: simulated time (s).
        parameters: the game, the gait, the adaptation and the obstacles.
    """

    pursuer_pose: tuple[float, float, float]
    evader_pose: tuple[float, float, float]
    duration: float
    parameters: HumanoidPursuitEvasionParameters

    def run(self) -> HumanoidPursuitEvasionResult:
        """Simulate the scenario."""
        return simulate_humanoid_pursuit_evasion(
            self.pursuer_pose, self.evader_pose, self.parameters, duration=self.duration
        )

    def without_obstacles(self) -> PursuitEvasionScenario:
        """The same start without any obstacle (the comparison of Fig. 7.8)."""
        import dataclasses

        free = dataclasses.replace(self.parameters, obstacles=())
        return dataclasses.replace(self, parameters=free)


_PURSUER = (0.0, 0.0, 0.0)
_EVADER = (0.6, 0.0, 0.5 * math.pi)


def pe_cylinder(duration: float = 60.0) -> PursuitEvasionScenario:
    """Fig. 7.7: one cylinder (radius 0.15 m) near the robots' circle."""
    obstacles: tuple[Shape, ...] = (Disc(np.array([0.6, 0.6]), 0.15),)
    return PursuitEvasionScenario(
        _PURSUER, _EVADER, duration, HumanoidPursuitEvasionParameters(obstacles=obstacles)
    )


def pe_free(duration: float = 60.0) -> PursuitEvasionScenario:
    """Fig. 7.8: the cylinder scenario without the cylinder."""
    return pe_cylinder(duration).without_obstacles()


def pe_wall(duration: float = 60.0) -> PursuitEvasionScenario:
    """Fig. 7.9: a long wall (thick segment, 5 cm half thickness) beside the robots."""
    obstacles: tuple[Shape, ...] = (Segment(np.array([-1.0, 0.9]), np.array([2.5, 0.9]), 0.05),)
    return PursuitEvasionScenario(
        _PURSUER, _EVADER, duration, HumanoidPursuitEvasionParameters(obstacles=obstacles)
    )


def pe_complex(duration: float = 60.0) -> PursuitEvasionScenario:
    """Fig. 7.10: several obstacles (two cylinders, a wall, a box)."""
    from coexistence.world.shapes import Polygon

    obstacles: tuple[Shape, ...] = (
        Disc(np.array([0.6, 0.6]), 0.12),
        Disc(np.array([-0.5, 0.8]), 0.1),
        Segment(np.array([-1.2, -0.7]), np.array([1.8, -0.7]), 0.05),
        Polygon(np.array([[1.4, 0.2], [1.7, 0.2], [1.7, 0.5], [1.4, 0.5]])),
    )
    return PursuitEvasionScenario(
        _PURSUER, _EVADER, duration, HumanoidPursuitEvasionParameters(obstacles=obstacles)
    )
