"""Foot task: a sole frame follows a flat pose (position + yaw) from the gait generator."""

from __future__ import annotations

import mink
import numpy as np

from coexistence.gait.swing import FootPose


def flat_pose(pose: FootPose) -> mink.SE3:
    """The SE(3) pose of a sole at ``pose``: yaw about world z, zero roll and pitch."""
    return mink.SE3.from_rotation_and_translation(
        mink.SO3.from_z_radians(float(pose.yaw)), np.asarray(pose.position, dtype=float)
    )


class FootTask:
    """Full-pose task on one sole site; costs for position (1/m) and orientation (1/rad)."""

    def __init__(self, sole_site: str, *, position_cost: float, orientation_cost: float) -> None:
        self.task = mink.FrameTask(
            sole_site, "site", position_cost=position_cost, orientation_cost=orientation_cost
        )
        self._last: tuple[float, ...] | None = None

    def update(self, pose: FootPose) -> None:
        """Set the target sole pose (a support foot's is the same for a whole stance: it is
        built only when it changes)."""
        key = (float(pose.yaw), *np.asarray(pose.position, dtype=float).tolist())
        if key != self._last:
            self.task.set_target(flat_pose(pose))
            self._last = key
