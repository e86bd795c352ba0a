"""The manipulation task generator (thesis Fig. 4.5, sec. 4.5.2): hand motions with
velocity/force scaling (sec. 6.3) and the additional support contact (add contact, sec. 6.4).

Each generator gives a :class:`HandCommand` per control period, whose target becomes the IK's
:class:`~coexistence.control.HandTarget` (the hand site's position, moved by its own arm).
"""

from coexistence.manipulation.add_contact import (
    ContactPhase,
    ContactReach,
    ContactReachParameters,
    KnownSurface,
    TableTop,
    Wall,
    contact_surface,
    reachable_contact_point,
)
from coexistence.manipulation.command import HandCommand
from coexistence.manipulation.force_limit import ForceLimiter, ForceLimitParameters
from coexistence.manipulation.hand_motion import HandMotion, HandMotionParameters

__all__ = [
    "ContactPhase",
    "ContactReach",
    "ContactReachParameters",
    "ForceLimitParameters",
    "ForceLimiter",
    "HandCommand",
    "HandMotion",
    "HandMotionParameters",
    "KnownSurface",
    "TableTop",
    "Wall",
    "contact_surface",
    "reachable_contact_point",
]
