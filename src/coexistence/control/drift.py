"""The footstep drift: where the frame of the plan lies in the world, estimated from the soles
measured in contact against the footsteps the generator planned for them (see
:mod:`coexistence.plants.mujoco.fullbody_loop`, "Footstep drift", and
:class:`coexistence.world.frames.PlanFrame`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import require_positive
from coexistence.gait.footsteps import Side
from coexistence.gait.locomotion import LocomotionOutput
from coexistence.world.frames import wrap_angle

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class MeasuredSole:
    """A sole as measured: ``position`` (2,) (m, world), ``yaw`` (rad, world), and whether
    the foot is in contact with the floor."""

    position: FloatArray
    yaw: float
    in_contact: bool


class FootDrift:
    """Low-pass estimate of the drift of the real support soles from their planned footsteps
    (module docstring, "Footstep drift"): the planar rigid motion (x, y, yaw) (m, m, rad)
    taking the plan to the world, world = R(yaw) plan + (x, y).

    Each period the sample is taken over the plan's support feet that are measured in
    contact: yaw = mean(measured sole yaw - footstep yaw), (x, y) = mean(measured sole
    position - R(yaw) footstep position); both are filtered to first order with
    ``time_constant`` (s) (consistent to first order in the small yaw). Without such a foot
    the estimate is held.

    Args:
        time_constant: filter time constant (s).
    """

    def __init__(self, *, time_constant: float) -> None:
        require_positive("time_constant (s)", time_constant)
        self._tau = time_constant
        self.value = np.zeros(3)
        """(x, y, yaw) (m, m, rad), shape (3,)."""

    def update(
        self, soles: Mapping[Side, MeasuredSole], output: LocomotionOutput, dt: float
    ) -> FloatArray:
        """Fold in the support feet of ``output`` whose sole is measured in contact
        (``soles``: by side, world); returns the estimate (3,)."""
        feet = [f for f in output.phase.support if soles[f.side].in_contact]
        if not feet:
            return self.value
        yaws, positions = [], []
        for f in feet:
            sole = soles[f.side]
            yaws.append(wrap_angle(sole.yaw - f.yaw))
            positions.append((f, np.asarray(sole.position, dtype=float)))
        # the mean of the (one or two) support feet: their sum / n, as np.mean, without its cost
        yaw = math.fsum(yaws) / len(yaws)
        c, s = math.cos(yaw), math.sin(yaw)
        r = np.array([[c, -s], [s, c]])
        offsets = [p - r @ f.position for f, p in positions]
        xy = sum(offsets[1:], offsets[0]) / len(offsets)
        sample = np.array([xy[0], xy[1], yaw])
        self.value = self.value + (1.0 - math.exp(-dt / self._tau)) * (sample - self.value)
        return self.value
