"""The manipulation task generator of a framework scenario: ``[manipulation]`` (the hand task),
``[add_contact]`` and the obstacles marked ``surface = true`` (the known table tops), as
:class:`~coexistence.framework.manipulation.ManipulationTaskGenerator` settings."""

from __future__ import annotations

import numpy as np

from coexistence.framework.body import Hand
from coexistence.framework.manipulation import (
    AddContactSettings,
    ManipulationTask,
    ManipulationTaskGenerator,
)
from coexistence.manipulation.add_contact import ContactReachParameters, TableTop
from coexistence.manipulation.force_limit import ForceLimitParameters
from coexistence.manipulation.hand_motion import HandMotionParameters
from coexistence.robots import RobotConstants
from coexistence.sim.scenario import AddContactSection, Scenario
from coexistence.sim.scene import polygon_box


def manipulation_generator(
    scenario: Scenario, robot: RobotConstants
) -> ManipulationTaskGenerator | None:
    """The generator of ``scenario`` (None: no hand task and no contact surface)."""
    del robot  # the limits are the scenario's; kept for robot-specific defaults
    surfaces = tuple(_table(o) for o in scenario.obstacles if o.surface)
    section = scenario.manipulation
    task = None
    if section is not None:
        force = None
        if section.press_force > 0.0:
            force = ForceLimitParameters(
                max_force=section.max_force, desired_force=section.press_force
            )
        task = ManipulationTask(
            hand=Hand(section.hand),
            waypoints=np.array(section.waypoints, dtype=float),
            motion=HandMotionParameters(max_speed=section.max_speed),
            force=force,
            approach=np.array(section.approach, dtype=float).reshape(-1, 3),
        )
    contact = None
    if surfaces:
        c = scenario.add_contact or AddContactSection()
        thresholds = scenario.supervisor_config().thresholds
        contact = AddContactSettings(
            surfaces=surfaces,
            hand=None if c.hand == "auto" else Hand(c.hand),
            reach=ContactReachParameters(
                approach=HandMotionParameters(
                    max_speed=c.approach_speed, max_acceleration=c.approach_acceleration
                ),
                contact_force=c.contact_force,
                contact_periods=max(1, round(c.settle_time / scenario.scenario.control_period)),
            ),
            hold_time=c.hold_time,
            # hysteresis: the contact itself lowers the feet's risk (pressing down in front of
            # the feet moves their ZMP back), so it is kept until that risk is well below
            # the one that started the behavior
            release_risk=0.5 * thresholds.r_fall_low,
        )
    if task is None and contact is None:
        return None
    return ManipulationTaskGenerator(task, contact)


def _table(obstacle: object) -> TableTop:
    """The top face of a ``surface`` obstacle (a polygon box)."""
    box = polygon_box(obstacle)  # type: ignore[arg-type]
    return TableTop(box.position, (box.size[0], box.size[1]), box.size[2], box.yaw)
