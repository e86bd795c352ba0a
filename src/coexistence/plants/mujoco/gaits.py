"""Where the simulated robot stands: the feet read from the simulation."""

from __future__ import annotations

import numpy as np

from coexistence.gait.footsteps import Footstep, Side
from coexistence.plants.mujoco.scene import sole_site_ids
from coexistence.plants.mujoco.simulation import FullBodySimulation


def standing_feet(simulation: FullBodySimulation) -> tuple[Footstep, Footstep]:
    """(left, right) footsteps (m, rad, world) of the sole sites where the robot stands now."""
    data = simulation.data
    out = []
    for site, side in zip(sole_site_ids(simulation.scene), (Side.LEFT, Side.RIGHT), strict=True):
        xpos, rot = data.site_xpos[site], data.site_xmat[site]  # rot row-major 3 x 3
        out.append(Footstep(float(xpos[0]), float(xpos[1]), float(np.arctan2(rot[3], rot[0])),
                            side))  # fmt: skip
    return out[0], out[1]
