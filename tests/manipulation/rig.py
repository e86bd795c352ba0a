"""NAO standing at a table, its left hand driven through the full-body executor (the MuJoCo
tests of this package).

Geometry (m, world; NAO stands at the origin facing +x, toes at x = 0.08, left shoulder joint
at (-0.011, 0.098, 0.409)): the table top is 0.30 high, x in [0.11, 0.31], y in [-0.1, 0.1]
(near edge 3 cm beyond the toes). The left hand (site ``l_gripper``, 1.5-1.6 cm above the
hand's lowest point when it touches) reaches it in front of the shoulder within about 0.2 m;
from its rest beside the hip it cannot rise straight up (closer to the shoulder than the folded
arm allows) nor go straight to the table (it would hit the table's front), so every motion
first goes to :data:`VIA`, beside the table at its height, then over it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from coexistence.control import HandTarget, HandTargets, KinematicController
from coexistence.control.loop_settings import LoopSettings, default_settings
from coexistence.gait.locomotion import VelocityReference
from coexistence.gait.planned_gait import StandingGenerator
from coexistence.manipulation.add_contact import TableTop
from coexistence.manipulation.hand_motion import HandMotion, HandMotionParameters
from coexistence.plants.mujoco import (
    BoxSpec,
    FullBodySimulation,
    RobotState,
    SceneSpec,
    build_scene,
)
from coexistence.plants.mujoco.fullbody_loop import FullBodyExecutor, settle
from coexistence.plants.mujoco.gaits import standing_feet
from coexistence.plants.mujoco.hand_contact import HandContact, hand_contact_force
from coexistence.robots import get_fullbody

DT = 0.01
TABLE = TableTop(centre=(0.21, 0.0), size=(0.2, 0.2), height=0.30)
VIA = np.array([0.14, 0.16, 0.33])
"""Beside the table's left edge, at its height: the left hand's way up from its rest."""
HAND_OFFSET = 0.015
"""The hand site's height above the table when the hand touches it (m)."""
FAST = HandMotionParameters(max_speed=0.3, max_acceleration=2.0)


def contact_settings() -> LoopSettings:
    """NAO's loop settings with the capture-point gain halved (0.25): with the default 0.5 a
    hand pressing on the table makes the loop oscillate at the control period (the contact
    force alternates 1.8 / 3.6 N, std 0.9 N; see test_nao_table.py)."""
    return dataclasses.replace(default_settings(get_fullbody("nao")), dcm_gain=0.25)


@dataclass
class HandRig:
    """NAO standing (settled) in front of :data:`TABLE`; one :meth:`step` is one period."""

    sim: FullBodySimulation
    controller: KinematicController
    executor: FullBodyExecutor
    generator: StandingGenerator
    table_geom: int
    start: RobotState
    t: float = 0.0
    states: list[RobotState] = field(default_factory=list)
    soles: list[np.ndarray] = field(default_factory=list)

    def hand_position(self) -> np.ndarray:
        """The measured left hand site (3,) (m, world)."""
        return self.sim.data.site(self.controller.robot.left_hand_site).xpos.copy()

    def shoulder(self) -> np.ndarray:
        """The left shoulder joint (3,) (m, world)."""
        return self.sim.data.joint(self.controller.robot.arm_joints_left[0]).xanchor.copy()

    def contact(self) -> HandContact:
        """The left hand's (forearm and hand) contact with the table now."""
        return hand_contact_force(self.sim, "LForeArm", {self.table_geom})

    def step(self, left: np.ndarray | None) -> RobotState:
        """One period with the left hand aimed at ``left`` (3,) (None: no hand task)."""
        lip = self.executor.observe()
        out = self.generator.step(self.t, lip, VelocityReference())
        hands = None if left is None else HandTargets(left=HandTarget(left))
        _, _, state = self.executor.execute(self.t, out, hands=hands)
        self.t += DT
        self.states.append(state)
        robot = self.controller.robot
        self.soles.append(
            np.array([self.sim.data.site(f.sole_site).xpos for f in (robot.left_foot,
                                                                      robot.right_foot)])
        )  # fmt: skip
        return state

    def move(self, waypoints, params: HandMotionParameters = FAST) -> np.ndarray:
        """Move the left hand through ``waypoints`` (non-cyclic) from where it is; returns
        the last target."""
        motion = HandMotion(waypoints, params, cyclic=False, start=self.hand_position())
        target = self.hand_position()
        while not motion.finished:
            target = motion.step(self.t, DT, 1.0).target
            self.step(target)
        return target

    def com_drift(self) -> float:
        """Largest distance of the measured CoM from where it stood (m)."""
        return max(float(np.linalg.norm(s.com - self.start.com)) for s in self.states)

    def sole_slip(self) -> float:
        """Largest displacement of a sole site from where it stood (m)."""
        return max(float(np.linalg.norm(s - self.soles[0], axis=1).max()) for s in self.soles)


def make_rig(settings: LoopSettings | None = None, table: TableTop = TABLE) -> HandRig:
    """NAO settled for 0.5 s in front of ``table``."""
    body = get_fullbody("nao")
    box = BoxSpec("table", table.centre, (*table.size, table.height), table.yaw)
    scene = build_scene(body, SceneSpec(boxes=[box]))
    sim = FullBodySimulation(scene)
    controller = KinematicController(body, scene.model)
    settle(sim, controller, duration=0.5)
    executor = FullBodyExecutor(sim, controller, settings)
    generator = StandingGenerator(standing_feet(sim), executor.observe().com)
    return HandRig(sim, controller, executor, generator, scene.obstacle_geoms["table"], sim.state())
