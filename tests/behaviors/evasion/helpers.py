"""Shared builders for the evasion tests."""

import math

import numpy as np

from coexistence.behaviors.evasion.direction import ApproachEstimate, estimate_approach
from coexistence.world.motion import StraightLineMotion, observe

PERCEPTION = np.arange(0.0, 0.3, 1.0 / 30.0)


def aimed_estimate(
    theta_obs: float, *, distance: float = 2.0, speed: float = 0.5
) -> ApproachEstimate:
    """Noise-free estimate of an obstacle coming from ``theta_obs`` (robot at the origin facing
    +x), aimed at the robot."""
    start = distance * np.array([math.cos(theta_obs), math.sin(theta_obs)])
    motion = StraightLineMotion.towards(start, (0.0, 0.0), speed)
    return estimate_approach(observe(motion, PERCEPTION), (0.0, 0.0, 0.0))
