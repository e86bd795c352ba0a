"""HRP-4-class robot constants (JVRC-1 body), SI units.

The thesis's HRP-4 (1.51 m, 39 kg) is represented by JVRC-1 (about 1.7 m, 62 kg), whose
proportions are HRP-4's. Gait values: CoM height 0.72 m, single/double support 0.7 s / 0.3 s
(the IS-MPC HRP-4 set), sole about 0.22 m x 0.12 m, feet 0.19 m apart.
"""

from __future__ import annotations

from coexistence.gait.lipm import LipModel
from coexistence.gait.timing import FootGeometry, GaitTiming, StepGeometry
from coexistence.robots.constants import RobotConstants

JVRC1 = RobotConstants(
    name="jvrc1",
    description="HRP-4-class JVRC-1 (62 kg, 1.7 m), IS-MPC HRP-4 parameter set",
    mass=62.0,
    lip=LipModel(com_height=0.72),
    foot=FootGeometry(length=0.22, width=0.12),
    zmp_box=0.1,
    step=StepGeometry(step_width=0.19, max_step_length=0.3, swing_height=0.05),
    walk_timing=GaitTiming(single_support=0.7, double_support=0.3),
    evasion_timing=GaitTiming(single_support=0.7, double_support=0.3),
)
