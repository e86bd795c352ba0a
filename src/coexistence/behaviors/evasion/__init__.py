"""Planning-based evasion of a moving obstacle (thesis sec. 5.1.1, Fig. 5.2; docs/evasion.md).

- :mod:`.direction`: approach direction n_obs and the approach test from a track.
- :mod:`.strategy`: move back / move aside, n_eva and theta_eva.
- :mod:`.unicycle`: the controlled unicycle in closed form (eq. 5.1-5.11).
- :mod:`.footsteps`: footsteps every Delta t along it, kinematic limits (Fig. 5.4).
- :mod:`.parameters`: :class:`EvasionParameters` (``thesis(robot)``: ch. 7.1).
- :mod:`.maneuver`: :func:`plan_evasion`, detection to footsteps, ZMP and bounded CoM.
- :mod:`.feasibility`: f_evasion against the known map.
"""

from coexistence.behaviors.evasion.direction import (
    ApproachDetection,
    ApproachEstimate,
    ApproachStatus,
    estimate_approach,
)
from coexistence.behaviors.evasion.feasibility import (
    FeasibilityReport,
    Infeasibility,
    MapClearance,
    check_feasibility,
)
from coexistence.behaviors.evasion.footsteps import KinematicLimits
from coexistence.behaviors.evasion.maneuver import EvasionManeuver, plan_evasion, plan_maneuver
from coexistence.behaviors.evasion.parameters import EvasionParameters
from coexistence.behaviors.evasion.strategy import (
    EvasionDirection,
    EvasionStrategy,
    choose_evasion,
)
from coexistence.behaviors.evasion.unicycle import EvasionUnicycle

__all__ = [
    "ApproachDetection",
    "ApproachEstimate",
    "ApproachStatus",
    "EvasionDirection",
    "EvasionManeuver",
    "EvasionParameters",
    "EvasionStrategy",
    "EvasionUnicycle",
    "FeasibilityReport",
    "Infeasibility",
    "KinematicLimits",
    "MapClearance",
    "check_feasibility",
    "choose_evasion",
    "estimate_approach",
    "plan_evasion",
    "plan_maneuver",
]
