"""CoM task: the whole-body CoM follows the gait generator's CoM (3D, world frame)."""

from __future__ import annotations

import mink
import numpy as np

from coexistence.control.references import WholeBodyReference


class CenterOfMassTask:
    """Tracks ``reference.com + dt * reference.com_velocity`` (m), cost per axis (1/m)."""

    def __init__(self, cost: float) -> None:
        self.task = mink.ComTask(cost=np.full(3, cost))

    def update(self, reference: WholeBodyReference, dt: float) -> None:
        """Set the target for the end of a step of ``dt`` (s)."""
        self.task.set_target(reference.com + dt * reference.com_velocity)
