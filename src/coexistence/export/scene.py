"""What the exporters draw, independent of the file format (world frame, m).

Obstacles become solids (a disc a cylinder, a thick segment a box with round caps, a polygon a
wireframe prism); the safety areas of sec. 4.4 (Fig. 4.3) are circles around the robot of radii
``d_stop``, ``d_evasion``, ``d_footstep``, ``d_scale`` and ``d_track``; their colour tells the
robot state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.export.run_data import Obstacle
from coexistence.safety.thresholds import Thresholds
from coexistence.world.shapes import Disc, Segment

FloatArray = NDArray[np.float64]
Rgb = tuple[float, float, float]

#: Colour of each robot state (RGB in [0, 1]); the page uses the same.
STATE_COLORS: dict[str, Rgb] = {
    "idle": (0.20, 0.60, 0.25),
    "manipulation": (0.90, 0.60, 0.10),
    "locomotion": (0.20, 0.45, 0.90),
    "falling": (0.60, 0.15, 0.70),
    "stopping": (0.85, 0.10, 0.10),
}
UNKNOWN_STATE: Rgb = (0.5, 0.5, 0.5)
PERSON_COLOR: Rgb = (0.95, 0.45, 0.10)
OBSTACLE_COLOR: Rgb = (0.45, 0.45, 0.45)
LEFT_FOOT_COLOR: Rgb = (0.15, 0.35, 0.85)
RIGHT_FOOT_COLOR: Rgb = (0.85, 0.20, 0.20)
COM_COLOR: Rgb = (0.10, 0.10, 0.10)
ZMP_COLOR: Rgb = (0.85, 0.10, 0.60)
CAPTURE_POINT_COLOR: Rgb = (0.10, 0.65, 0.65)


@dataclass(frozen=True)
class Cylinder:
    """Vertical cylinder standing on the ground: ``center`` (2,) m, ``radius``, ``height`` m."""

    center: FloatArray
    radius: float
    height: float


@dataclass(frozen=True)
class Box:
    """Box standing on the ground: ``center`` (2,) m, sides ``length`` (along ``yaw`` rad),
    ``width`` and ``height`` m."""

    center: FloatArray
    length: float
    width: float
    height: float
    yaw: float


@dataclass(frozen=True)
class Prism:
    """Vertical prism over polygon ``vertices`` (m, 2) m, ``height`` m, drawn as a wireframe."""

    vertices: FloatArray
    height: float

    def edges(self) -> FloatArray:
        """Line segments (e, 2, 3) m: bottom and top outlines and the vertical edges."""
        v = self.vertices
        w = np.roll(v, -1, axis=0)
        zeros, tops = np.zeros((len(v), 1)), np.full((len(v), 1), self.height)
        bottom = np.stack([np.hstack([v, zeros]), np.hstack([w, zeros])], axis=1)
        top = np.stack([np.hstack([v, tops]), np.hstack([w, tops])], axis=1)
        vertical = np.stack([np.hstack([v, zeros]), np.hstack([v, tops])], axis=1)
        return np.concatenate([bottom, top, vertical])


Solid = Cylinder | Box | Prism


def obstacle_solids(obstacle: Obstacle) -> tuple[Solid, ...]:
    """The solids drawing ``obstacle`` (a segment of zero thickness gets 1 cm)."""
    shape, h = obstacle.shape, obstacle.height
    if isinstance(shape, Disc):
        return (Cylinder(shape.center, shape.radius, h),)
    if isinstance(shape, Segment):
        a, b = shape.a, shape.b
        length = float(np.linalg.norm(b - a))
        width = max(2.0 * shape.radius, 0.01)
        yaw = math.atan2(float(b[1] - a[1]), float(b[0] - a[0]))
        solids: list[Solid] = [Box((a + b) / 2.0, length, width, h, yaw)]
        if shape.radius > 0.0:
            solids += [Cylinder(a, shape.radius, h), Cylinder(b, shape.radius, h)]
        return tuple(solids)
    return (Prism(np.asarray(shape.vertices, dtype=float), h),)


@dataclass(frozen=True)
class SafetyArea:
    """One safety area of sec. 4.4: the disc of ``radius`` m around the robot."""

    name: str
    radius: float


def safety_areas(thresholds: Thresholds | None) -> tuple[SafetyArea, ...]:
    """The areas of Fig. 4.3, innermost first (none when the thresholds are unknown); an area
    with the radius of another (``d_scale = d_footstep`` by default) is listed once, named
    after both."""
    if thresholds is None:
        return ()
    radii: dict[float, list[str]] = {}
    for name in ("d_stop", "d_evasion", "d_footstep", "d_scale", "d_track"):
        value = thresholds.scale_distance if name == "d_scale" else getattr(thresholds, name)
        radii.setdefault(float(value), []).append(name)
    return tuple(SafetyArea("=".join(names), r) for r, names in sorted(radii.items()))


def circle(radius: float, segments: int = 64) -> FloatArray:
    """Points (segments, 2) m on the circle of ``radius`` about the origin (not closed)."""
    angle = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    return radius * np.stack([np.cos(angle), np.sin(angle)], axis=1)


def state_color(state: str) -> Rgb:
    """The colour of robot state ``state``."""
    return STATE_COLORS.get(state, UNKNOWN_STATE)
