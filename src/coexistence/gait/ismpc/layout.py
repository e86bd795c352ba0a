"""Named index map of the IS-MPC decision vector (no magic indices).

The decision vector is, in this order (thesis sec. 3.3)::

    [ x_z'^1 ... x_z'^N | y_z'^1 ... y_z'^N | x_f^1 ... x_f^M | y_f^1 ... y_f^M | theta^1 ... ]

ZMP velocities (m/s) over the N samples, the M decision footstep positions (m, in the planning
frame), and, in the single-stage formulation only, the M footstep yaws (rad, planning frame).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class DecisionLayout:
    """Slices of the decision vector.

    Attributes:
        n_samples: N, ZMP velocities per axis.
        n_footsteps: M, decision footsteps.
        with_yaw: whether footstep yaws are decision variables (single stage).
    """

    n_samples: int
    n_footsteps: int
    with_yaw: bool = False

    @property
    def zmp_velocity_x(self) -> slice:
        return slice(0, self.n_samples)

    @property
    def zmp_velocity_y(self) -> slice:
        return slice(self.n_samples, 2 * self.n_samples)

    @property
    def footstep_x(self) -> slice:
        start = 2 * self.n_samples
        return slice(start, start + self.n_footsteps)

    @property
    def footstep_y(self) -> slice:
        start = 2 * self.n_samples + self.n_footsteps
        return slice(start, start + self.n_footsteps)

    @property
    def footstep_yaw(self) -> slice:
        """Empty unless ``with_yaw``."""
        start = 2 * self.n_samples + 2 * self.n_footsteps
        return slice(start, start + (self.n_footsteps if self.with_yaw else 0))

    @property
    def size(self) -> int:
        return 2 * self.n_samples + (3 if self.with_yaw else 2) * self.n_footsteps

    def zmp_velocities(self, x: FloatArray) -> FloatArray:
        """ZMP velocities (m/s), shape (N, 2)."""
        return np.stack([x[self.zmp_velocity_x], x[self.zmp_velocity_y]], axis=1)

    def footsteps(self, x: FloatArray) -> FloatArray:
        """Footstep positions (m, planning frame), shape (M, 2)."""
        return np.stack([x[self.footstep_x], x[self.footstep_y]], axis=1)
