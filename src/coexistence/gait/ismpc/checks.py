"""Independent checks of IS-MPC outputs, used by the tests and the scenario metrics.

They restate the constraints geometrically (not through the QP matrices), so they can catch an
error in the QP assembly.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from coexistence.gait.footsteps import Footstep, GaitPhase
from coexistence.gait.ismpc.parameters import MpcParameters
from coexistence.gait.support import signed_distance, support_polygon
from coexistence.gait.timing import FootGeometry


def feasibility_violation(params: MpcParameters, previous: Footstep, foot: Footstep) -> float:
    """How far (m) ``foot`` lies outside its kinematic feasibility region (eq. 3.14): the
    rectangle of half sides (x_f^max, y_f^max) centred at (0, +-ell) in ``previous``'s frame."""
    c, s = math.cos(previous.yaw), math.sin(previous.yaw)
    dx, dy = foot.x - previous.x, foot.y - previous.y
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    ly -= int(foot.side) * params.lateral_distance
    return max(abs(lx) - params.feasibility_x, abs(ly) - params.feasibility_y, 0.0)


def zmp_box_violation(params: MpcParameters, zmp: ArrayLike, phase: GaitPhase) -> float:
    """How far (m) the ZMP lies outside the ZMP constraint region of eq. 3.13: the box
    (d_x^z, d_y^z) around the support foot in single support, the convex hull of the boxes
    of both feet in double support (which contains the moving constraint)."""
    box = FootGeometry(length=params.zmp_box_x, width=params.zmp_box_y)
    return max(0.0, -signed_distance(np.asarray(zmp, dtype=float), support_polygon(phase, box)))


def yaw_step_violation(params: MpcParameters, previous: Footstep, foot: Footstep) -> float:
    """How far (rad) |theta_j - theta_(j-1)| exceeds theta_max (constraint of eq. 3.11)."""
    return max(0.0, abs(math.remainder(foot.yaw - previous.yaw, 2.0 * math.pi)) - params.theta_max)
