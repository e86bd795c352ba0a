"""Torso task: the torso stays upright, heading the reference yaw (orientation only)."""

from __future__ import annotations

import mink
import numpy as np

from coexistence.control.references import WholeBodyReference


class TorsoUprightTask:
    """Orientation of ``body`` = rotation by ``reference.heading`` about world z."""

    def __init__(self, body: str, *, cost: float) -> None:
        self.task = mink.FrameTask(body, "body", position_cost=0.0, orientation_cost=cost)
        self._heading: float | None = None

    def update(self, reference: WholeBodyReference) -> None:
        """Set the target orientation (the position part has zero cost); built only when the
        heading changes."""
        heading = float(reference.heading)
        if heading == self._heading:
            return
        self.task.set_target(
            mink.SE3.from_rotation_and_translation(mink.SO3.from_z_radians(heading), np.zeros(3))
        )
        self._heading = heading
