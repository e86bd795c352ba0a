"""Perception inputs computed from the scene: distances to people/obstacles, unexpected
contacts.

Distances are the minimum distance between any robot geom and the object's geom
(``mj_geomDistance``, negative when penetrating), clipped at ``max_distance``; this is the
thesis's d_uo for each object. An unexpected contact is any contact between a robot geom and
something other than the floor under its feet: a person, an obstacle, or the floor touched by
a non-foot body. Its location says whether it is on the upper body (not moved by a leg joint).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.sim.mujoco.scene import FullBodyScene

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class UnexpectedContact:
    """One unexpected contact.

    Attributes:
        robot_body: name of the robot body touched.
        other: name of what it touches (``floor``, ``person_<name>``, ``obstacle_<name>``).
        position: contact point (m, world), shape (3,).
        upper_body: the robot body is not moved by any leg joint.
    """

    robot_body: str
    other: str
    position: FloatArray
    upper_body: bool


def distances(
    scene: FullBodyScene, data: mujoco.MjData, *, max_distance: float = 10.0
) -> dict[str, float]:
    """Minimum robot-to-object distance (m) for every person and obstacle, by name."""
    out: dict[str, float] = {}
    fromto = np.zeros(6)
    objects = {**scene.person_geoms, **scene.obstacle_geoms}
    for name, geom in objects.items():
        best = max_distance
        for g in scene.robot_geoms:
            d = mujoco.mj_geomDistance(scene.model, data, int(g), geom, max_distance, fromto)
            best = min(best, d)
        out[name] = float(best)
    return out


def unexpected_contacts(scene: FullBodyScene, data: mujoco.MjData) -> list[UnexpectedContact]:
    """The current unexpected contacts (see the module docstring)."""
    model = scene.model
    robot = set(int(g) for g in scene.robot_geoms)
    feet = set(scene.foot_geoms)
    out = []
    for i in range(data.ncon):
        c = data.contact[i]
        g1, g2 = int(c.geom1), int(c.geom2)
        if (g1 in robot) == (g2 in robot):
            continue
        mine, other = (g1, g2) if g1 in robot else (g2, g1)
        if other == scene.floor_geom and mine in feet:
            continue
        body = int(model.geom_bodyid[mine])
        out.append(
            UnexpectedContact(
                robot_body=model.body(body).name,
                other=model.geom(other).name,
                position=c.pos.copy(),
                upper_body=body not in scene.lower_body_bodies,
            )
        )
    return out
