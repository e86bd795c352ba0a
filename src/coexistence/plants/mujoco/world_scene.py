"""The people of the MuJoCo scene moved to where the world's motion models put them: a person
is a vertical capsule moved kinematically (mocap); one not present (NaN position) waits at
:data:`PARKED`. The scene itself is built from the scenario's specs by
:func:`coexistence.sim.scene.world_scene_spec`."""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from coexistence.plants.mujoco.simulation import FullBodySimulation

FloatArray = NDArray[np.float64]

PARKED = (1.0e3, 1.0e3)
"""Where a person who is not present waits (m, world): out of every distance and view."""


class People(Protocol):
    """The people of the world: their names and positions (h, 2) (m, world; NaN rows while
    absent) at a time (s), e.g. :class:`coexistence.sim.world_spec.Crowd`."""

    @property
    def names(self) -> tuple[str, ...]: ...

    def positions(self, t: float) -> FloatArray: ...


def place_people(simulation: FullBodySimulation, people: People, t: float) -> FloatArray:
    """Move every person's capsule to ``people.positions(t)`` (absent ones to :data:`PARKED`);
    returns the positions (h, 2) (m, world; NaN rows for absent people)."""
    if not people.names:  # nobody to move (an empty crowd)
        return np.zeros((0, 2))
    positions = people.positions(t)
    for name, p in zip(people.names, positions, strict=True):
        simulation.set_person_position(name, np.array(PARKED if np.isnan(p[0]) else p))
    return positions
