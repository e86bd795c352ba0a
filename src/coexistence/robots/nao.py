"""NAO-class robot constants (SI units).

Gait values from the thesis: ch. 7.1 (evasion: step 0.08 m, double/single support
0.122 s / 0.425 s) and ch. 7.2 (MPC walk: single 0.2 s, double 0.1 s, ZMP box 0.02 m).
NAO's CoM height while walking with bent knees is about 0.26 m; its sole is about
0.16 m x 0.09 m; the hips are 0.1 m apart.
"""

from __future__ import annotations

from coexistence.gait.lipm import LipModel
from coexistence.gait.timing import FootGeometry, GaitTiming, StepGeometry
from coexistence.robots.constants import RobotConstants

NAO = RobotConstants(
    name="nao",
    description="NAO-class (5.3 kg, 0.57 m), thesis ch. 7.1-7.2 parameter sets",
    mass=5.3,
    lip=LipModel(com_height=0.26),
    foot=FootGeometry(length=0.16, width=0.088),
    zmp_box=0.02,
    step=StepGeometry(step_width=0.1, max_step_length=0.08, swing_height=0.02),
    walk_timing=GaitTiming(single_support=0.2, double_support=0.1),
    evasion_timing=GaitTiming(single_support=0.425, double_support=0.122),
)
