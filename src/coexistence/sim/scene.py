"""The MuJoCo scene of a scenario's world: ``[[humans]]`` and ``[[obstacles]]``
(:mod:`coexistence.sim.world_spec`) as scene objects of the full-body plant.

- a person is a vertical capsule of its ``radius`` and ``height`` (at least 2 radius + 1 mm);
- a disc obstacle is a cylinder, a segment a wall (thickness 2 ``radius``, at least 1 cm), a
  polygon the box spanned by its vertices along its longest edge (exact for rectangles), all of
  their ``height``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from coexistence.plants.mujoco.scene import BoxSpec, CylinderSpec, PersonSpec, SceneSpec, wall
from coexistence.sim.world_spec import HumanSpec, ObstacleSpec


def world_scene_spec(humans: Sequence[HumanSpec], obstacles: Sequence[ObstacleSpec]) -> SceneSpec:
    """The scene of ``humans`` and ``obstacles`` (module docstring)."""
    people = [
        PersonSpec(h.name, (float(h.start[0]), float(h.start[1])), h.radius,
                   max(h.height, 2.0 * h.radius + 1e-3))
        for h in humans
    ]  # fmt: skip
    cylinders: list[CylinderSpec] = []
    boxes: list[BoxSpec] = []
    for o in obstacles:
        if o.shape == "disc":
            cylinders.append(CylinderSpec(o.name, (o.center[0], o.center[1]), o.radius, o.height))
        elif o.shape == "segment":
            boxes.append(
                wall(o.name, (o.a[0], o.a[1]), (o.b[0], o.b[1]),
                     thickness=max(2.0 * o.radius, 0.01), height=o.height)
            )  # fmt: skip
        else:
            boxes.append(polygon_box(o))
    return SceneSpec(people=people, cylinders=cylinders, boxes=boxes)


def polygon_box(o: ObstacleSpec) -> BoxSpec:
    """The box spanned by a polygon's vertices along its longest edge (exact for rectangles)."""
    v = np.array(o.vertices, dtype=float)
    edges = np.roll(v, -1, axis=0) - v
    e = edges[int(np.argmax(np.linalg.norm(edges, axis=1)))]
    yaw = math.atan2(e[1], e[0])
    c, s = math.cos(yaw), math.sin(yaw)
    local = v @ np.array([[c, -s], [s, c]])  # rows: vertices in the box frame
    lo, hi = local.min(axis=0), local.max(axis=0)
    mid = 0.5 * (lo + hi)
    centre = (c * mid[0] - s * mid[1], s * mid[0] + c * mid[1])
    size = (max(hi[0] - lo[0], 1e-3), max(hi[1] - lo[1], 1e-3), o.height)
    return BoxSpec(o.name, (float(centre[0]), float(centre[1])), size, yaw)
