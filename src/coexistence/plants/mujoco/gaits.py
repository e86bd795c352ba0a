"""Where the simulated robot stands: the feet read from the simulation."""

from __future__ import annotations

import numpy as np

from coexistence.gait.footsteps import Footstep, Side
from coexistence.plants.mujoco.simulation import FullBodySimulation


def standing_feet(simulation: FullBodySimulation) -> tuple[Footstep, Footstep]:
    """(left, right) footsteps (m, rad, world) of the sole sites where the robot stands now."""
    robot = simulation.scene.robot
    out = []
    for frames, side in ((robot.left_foot, Side.LEFT), (robot.right_foot, Side.RIGHT)):
        site = simulation.data.site(frames.sole_site)
        rot = site.xmat.reshape(3, 3)
        out.append(
            Footstep(
                float(site.xpos[0]),
                float(site.xpos[1]),
                float(np.arctan2(rot[1, 0], rot[0, 0])),
                side,
            )
        )
    return out[0], out[1]
