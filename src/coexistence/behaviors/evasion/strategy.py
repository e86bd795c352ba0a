"""Evasion strategies: the evasion direction n_eva and heading theta_eva (thesis sec. 5.1.1).

Both strategies move backwards (v = v_bar < 0) with the body heading turning to theta_eva, the
angle of n_eva in the robot frame at detection; the robot then translates along -n_eva while
facing n_eva, so the obstacle's course stays in its front half-plane (docs/evasion.md):

- move back: n_eva = n_obs, theta_eva = angle(n_obs). The robot faces the side the obstacle
  comes from and recedes along the obstacle's course, maximising the distance.
- move aside: n_eva = n_obs^perp, theta_eva = angle(n_obs) +- pi/2. The robot recedes
  perpendicularly to the obstacle's course. Of the two perpendiculars, the one chosen is the one
  that takes the robot off the obstacle's course: the larger predicted minimum distance between
  the robot, walking the planned path at the gait's speed, and the obstacle continuing on its
  estimated straight course. When the two tie (within 2 cm, e.g. an obstacle aimed exactly at
  the robot), the smaller turn |theta_eva| wins, i.e. the receding direction -n_eva lies in the
  half-plane behind the robot (the thesis' "n_obs^perp in the half-plane behind the robot");
  an exact head-on approach, where both turns are pi/2, takes theta_eva = +pi/2 (turn left,
  recede to the robot's right).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from coexistence.behaviors.evasion.direction import ApproachEstimate
from coexistence.behaviors.evasion.parameters import EvasionParameters
from coexistence.behaviors.evasion.unicycle import EvasionUnicycle
from coexistence.errors import UnknownChoiceError
from coexistence.world.frames import wrap_angle

FloatArray = NDArray[np.float64]

#: Predicted clearances closer than this (m) tie; the smaller turn then wins (both sides end
#: about equally far off the course when the obstacle arrives after the maneuver).
SIDE_TIE_TOLERANCE = 0.02


class EvasionStrategy(Enum):
    """The a-priori evasion strategy."""

    MOVE_BACK = "move_back"
    MOVE_ASIDE = "move_aside"

    @classmethod
    def parse(cls, name: str) -> EvasionStrategy:
        """The strategy called ``name`` ("move_back" or "move_aside")."""
        for strategy in cls:
            if strategy.value == name:
                return strategy
        raise UnknownChoiceError("evasion strategy", name, [s.value for s in cls])


@dataclass(frozen=True)
class EvasionDirection:
    """The chosen evasion direction, robot frame at detection.

    Attributes:
        strategy: the strategy it realises.
        n_obs: approach direction (unit), shape (2,).
        n_eva: evasion direction, the final body heading (unit), shape (2,).
        theta_eva: angle of n_eva (rad, (-pi, pi]).
        predicted_clearance: predicted minimum centre distance to the obstacle (m) (module
            docstring).
        forward: the unicycle drives forwards (v = +|v_bar|), receding along +n_eva; the
            thesis maneuvers drive backwards (False). Only the predicted choice
            (:mod:`.choice`) plans forward maneuvers.
        straight_distance: path length after the arc (m); None: the parameters' own.
        thesis: made by the thesis rule (n_obs, :func:`choose_evasion`), not by the predicted
            closest approach.
    """

    strategy: EvasionStrategy
    n_obs: FloatArray
    n_eva: FloatArray
    theta_eva: float
    predicted_clearance: float
    forward: bool = False
    straight_distance: float | None = None
    thesis: bool = True

    @property
    def retreat(self) -> FloatArray:
        """Direction the body translates along on the straight part (unit, robot frame at
        detection): -n_eva backwards, +n_eva forwards."""
        return self.n_eva if self.forward else -self.n_eva


def candidate_headings(strategy: EvasionStrategy, theta_obs: float) -> tuple[float, ...]:
    """theta_eva candidates (rad, (-pi, pi]): (theta_obs,) for move back, (theta_obs + pi/2,
    theta_obs - pi/2) for move aside."""
    if strategy is EvasionStrategy.MOVE_BACK:
        return (wrap_angle(theta_obs),)
    return (wrap_angle(theta_obs + 0.5 * math.pi), wrap_angle(theta_obs - 0.5 * math.pi))


def predicted_clearance(
    theta_eva: float, estimate: ApproachEstimate, params: EvasionParameters
) -> float:
    """Minimum distance (m) between the robot walking the maneuver to ``theta_eva`` on the
    planning-based gait's timing and the obstacle moving straight at its estimated relative
    velocity, over the maneuver (the robot then stands) or twice the obstacle's time of closest
    approach to the robot, whichever is longer."""
    unicycle = EvasionUnicycle(params.v_bar, params.k, theta_eva)
    tau_end = params.path_length(theta_eva) / params.speed
    duration = params.lead_time + tau_end / params.time_scale
    p, v = estimate.relative_position, estimate.relative_velocity
    vv = float(v @ v)
    t_cpa = max(0.0, -float(p @ v) / vv) if vv > 0.0 else 0.0
    t = np.linspace(0.0, max(duration, 2.0 * t_cpa), params.side_choice_samples)
    tau = np.clip((t - params.lead_time) * params.time_scale, 0.0, tau_end)
    robot = unicycle.poses(tau)[:, :2]
    obstacle = p + t[:, None] * v
    return float(np.min(np.hypot(*(obstacle - robot).T)))


def choose_evasion(
    strategy: EvasionStrategy, estimate: ApproachEstimate, params: EvasionParameters
) -> EvasionDirection:
    """n_eva and theta_eva for ``strategy`` against the estimated obstacle (module docstring)."""
    best: tuple[float, float] | None = None
    for theta in candidate_headings(strategy, estimate.theta_obs):
        clearance = predicted_clearance(theta, estimate, params)
        if best is None or _better(theta, clearance, *best):
            best = (theta, clearance)
    assert best is not None
    theta_eva, clearance = best
    n_eva = np.array([math.cos(theta_eva), math.sin(theta_eva)])
    n_eva.setflags(write=False)
    return EvasionDirection(strategy, estimate.n_obs, n_eva, theta_eva, clearance)


def _better(theta: float, clearance: float, best_theta: float, best_clearance: float) -> bool:
    if abs(clearance - best_clearance) > SIDE_TIE_TOLERANCE:
        return clearance > best_clearance
    if abs(abs(theta) - abs(best_theta)) > 1e-9:
        return abs(theta) < abs(best_theta)
    return theta > best_theta
