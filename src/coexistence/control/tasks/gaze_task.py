"""Head task (thesis sec. 4.5.1): point the head camera's line of sight at a 3D target.

A mink :class:`~mink.LookAtTask` on the gaze site, axis +x: rank two (azimuth, elevation), the
roll about the line of sight is left to other tasks. With no target the task is left out of
the problem and the head is held by the rest posture.
"""

from __future__ import annotations

import mink

from coexistence.control.references import WholeBodyReference


class GazeTask:
    """Look-at task on ``gaze_site`` with cost ``cost`` (dimensionless direction error)."""

    def __init__(self, gaze_site: str, *, cost: float) -> None:
        self.cost = cost
        self.task = mink.LookAtTask(gaze_site, "site", axis=(1.0, 0.0, 0.0), cost=cost)

    def update(self, reference: WholeBodyReference) -> bool:
        """Aim at ``reference.head_target``; returns False (task inactive) when it is None."""
        if reference.head_target is None:
            return False
        self.task.set_target(reference.head_target)
        return True
