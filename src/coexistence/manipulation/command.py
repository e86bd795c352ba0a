"""The output of a hand-motion generator for one control period (thesis sec. 4.5.2)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import finite_vector

FloatArray = NDArray[np.float64]


def vector3(owner: str, name: str, value: object) -> FloatArray:
    """``value`` as a read-only finite (3,) float array; :class:`ParameterError` otherwise."""
    return finite_vector(f"{owner}.{name}", value, 3)


@dataclass(frozen=True)
class HandCommand:
    """Where one hand site should be at the end of the period.

    Attributes:
        target: hand-site position target (m), shape (3,), in the generator's frame (world,
            or the frame of the plan: the IK's :class:`~coexistence.control.HandTarget`).
        velocity: target velocity (m/s), shape (3,): the target's displacement over the period
            divided by the period.
        waypoint: index of the waypoint the target is heading to (or holds at).
        established: a contact generator (:class:`~coexistence.manipulation.add_contact.
            ContactReach`) has established its contact; always False for a free motion.
    """

    target: FloatArray
    velocity: FloatArray
    waypoint: int = 0
    established: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "target", vector3("HandCommand", "target", self.target))
        object.__setattr__(self, "velocity", vector3("HandCommand", "velocity", self.velocity))

    @property
    def speed(self) -> float:
        """Target speed (m/s)."""
        return float(np.linalg.norm(self.velocity))
