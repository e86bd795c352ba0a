"""Pursuit-evasion with two IS-MPC humanoids among obstacles (thesis ch. 7.1-7.2, Fig. 7.5,
7.7-7.10), played through the one loop: the robot is the evader, walked by the framework loop
with the evader law as its task; the pursuer is a second humanoid of the world
(:mod:`coexistence.sim.pursuit_agents`). :func:`simulate_humanoid_pursuit_evasion` writes the
game as the scenario a user would (``[pursuit_evasion] model = "humanoid"``, the obstacles)
and runs it with :func:`coexistence.sim.runner.run_scenario`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.behaviors.footstep_adaptation import (
    FootstepAdaptationParameters,
    sole_clearance,
)
from coexistence.behaviors.pursuit_evasion import (
    LimitCycle,
    PursuitEvasionParameters,
    PursuitEvasionResult,
    measure_limit_cycle,
)
from coexistence.errors import ParameterError, require_positive
from coexistence.gait.ismpc import MpcParameters
from coexistence.gait.locomotion import SolveStatus
from coexistence.robots.nao import NAO_MPC
from coexistence.sim.runner import RunResult, run_scenario
from coexistence.sim.scenario import parse_scenario
from coexistence.world.shapes import Disc, Polygon, Segment, Shape

FloatArray = NDArray[np.float64]

#: Thesis ch. 7.2: v_bar = 0.1 m/s, k = 0.2 rad/s, 100 Hz.
THESIS_GAME = PursuitEvasionParameters.identical(0.1, 0.2, control_period=0.01)


def _nao() -> MpcParameters:
    return NAO_MPC


@dataclass(frozen=True)
class HumanoidPursuitEvasionParameters:
    """Parameters of the humanoid game.

    Attributes:
        mpc: IS-MPC set of both robots (NAO-class of ch. 7.2, the NAO's set); its ``delta``
            must equal the game's control period.
        game: speeds and gains of the unicycle laws (thesis: v = 0.1 m/s, k = 0.2 rad/s).
        adaptation: footstep adaptation (thesis k_obs = 0.05; lambda, range).
        obstacles: static obstacles (world), known to both robots.
    """

    mpc: MpcParameters = field(default_factory=_nao)
    game: PursuitEvasionParameters = THESIS_GAME
    adaptation: FootstepAdaptationParameters = field(
        default_factory=lambda: FootstepAdaptationParameters.for_mpc(NAO_MPC)
    )
    obstacles: tuple[Shape, ...] = ()

    def __post_init__(self) -> None:
        if abs(self.mpc.delta - self.game.control_period) > 1e-12:
            raise ParameterError(
                f"the game's control period {self.game.control_period} s must equal the "
                f"IS-MPC delta {self.mpc.delta} s"
            )
        object.__setattr__(self, "obstacles", tuple(self.obstacles))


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


def simulate_humanoid_pursuit_evasion(
    pursuer_pose: ArrayLike,
    evader_pose: ArrayLike,
    parameters: HumanoidPursuitEvasionParameters,
    *,
    duration: float,
) -> HumanoidPursuitEvasionResult:
    """Run the game for ``duration`` (s) from standing poses (x, y, theta) (m, rad) through
    the one loop (module docstring); each robot starts at rest with its feet ell apart."""
    require_positive("duration (s)", duration)
    poses = [np.asarray(pose, dtype=float) for pose in (pursuer_pose, evader_pose)]
    for name, pose in zip(("pursuer_pose", "evader_pose"), poses, strict=True):
        if pose.shape != (3,) or not np.isfinite(pose).all():
            raise ParameterError(f"{name} must be a finite (x, y, theta), got {pose}")
    prm = parameters
    adaptation = prm.adaptation
    table: dict[str, object] = {
        "scenario": {"name": "pursuit_evasion_humanoids", "robot": "nao", "duration": duration,
                     "control_period": prm.game.control_period},
        "pursuit_evasion": {"model": "humanoid", "pursuer": poses[0].tolist(),
                            "evader": poses[1].tolist(), "speed": prm.game.evader.speed,
                            "k": prm.game.evader.k, "tail": 0.5 * duration},
        "footstep_adaptation": {"k_obs": adaptation.k_obs,
                                "safety_distance": adaptation.safety_distance,
                                "activation_distance": adaptation.activation_distance},
        "obstacles": [_obstacle_table(f"obstacle_{i}", o) for i, o in enumerate(prm.obstacles)],
    }  # fmt: skip
    return game_result(run_scenario(parse_scenario(table, source="<pursuit-evasion game>")), prm)


def game_result(
    result: RunResult, parameters: HumanoidPursuitEvasionParameters
) -> HumanoidPursuitEvasionResult:
    """The two agents of a pursuit-evasion run of the loop, stacked (0 = pursuer, 1 = evader)."""
    (pursuer,) = result.agents
    history = np.array(pursuer.history, dtype=float).reshape(-1, 7)
    ticks = result.ticks
    n = min(len(ticks), history.shape[0])
    evader_com = np.array([k.state.com for k in ticks[:n]])
    evader_zmp = np.array([k.state.zmp for k in ticks[:n]])
    evader_heading = np.array([k.support[-1].yaw for k in ticks[:n]])
    evader_omega = np.array([k.reference.omega for k in ticks[:n]])
    steps = result.recording.footsteps
    evader_steps = steps[:, 1:5].copy()
    margin = np.full((2, n), np.nan)
    margin[0, :] = pursuer.min_half_plane_margin
    margin[1, :] = result_margin(result)
    return HumanoidPursuitEvasionResult(
        t=history[:n, 0],
        com=np.stack([history[:n, 1:3], evader_com]),
        heading=np.stack([history[:n, 3], evader_heading]),
        omega=np.stack([history[:n, 4], evader_omega]),
        zmp=np.stack([history[:n, 5:7], evader_zmp]),
        footsteps=(pursuer.footsteps(), evader_steps),
        half_plane_margin=margin,
        status=(tuple(pursuer.statuses[:n]), tuple(k.output.status for k in ticks[:n])),
        parameters=parameters,
    )


def result_margin(result: RunResult) -> float:
    """The evader's smallest half-plane margin (m) of eq. 5.14 over the run (inf: never)."""
    value = result.metrics_json().get("min_half_plane_margin_m")
    return float(value) if isinstance(value, float) else math.inf


def _obstacle_table(name: str, shape: Shape) -> dict[str, object]:
    """An ``[[obstacles]]`` table of a planar shape (mapped: known to both robots)."""
    if isinstance(shape, Disc):
        return {"name": name, "shape": "disc", "center": list(map(float, shape.center)),
                "radius": shape.radius}  # fmt: skip
    if isinstance(shape, Segment):
        return {"name": name, "shape": "segment", "a": list(map(float, shape.a)),
                "b": list(map(float, shape.b)), "radius": shape.radius}  # fmt: skip
    if isinstance(shape, Polygon):
        return {"name": name, "shape": "polygon",
                "vertices": [list(map(float, v)) for v in shape.vertices]}  # fmt: skip
    raise ParameterError(f"an obstacle must be a Disc, Segment or Polygon, got {shape!r}")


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
    obstacles: tuple[Shape, ...] = (
        Disc(np.array([0.6, 0.6]), 0.12),
        Disc(np.array([-0.5, 0.8]), 0.1),
        Segment(np.array([-1.2, -0.7]), np.array([1.8, -0.7]), 0.05),
        Polygon(np.array([[1.4, 0.2], [1.7, 0.2], [1.7, 0.5], [1.4, 0.5]])),
    )
    return PursuitEvasionScenario(
        _PURSUER, _EVADER, duration, HumanoidPursuitEvasionParameters(obstacles=obstacles)
    )
