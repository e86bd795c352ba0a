"""NAO-class robot constants (SI units).

Gait values from the thesis: ch. 7.1 (evasion: step 0.08 m, double/single support
0.122 s / 0.425 s) and ch. 7.2 (MPC walk: single 0.2 s, double 0.1 s, ZMP box 0.02 m).
NAO's CoM height while walking with bent knees is about 0.26 m; its sole is about
0.16 m x 0.09 m; the hips are 0.1 m apart.
"""

from __future__ import annotations

import math

from coexistence.gait.ismpc.parameters import MpcParameters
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

NAO_MPC = MpcParameters(
    lip=NAO.lip,
    timing=NAO.walk_timing,
    foot=NAO.foot,
    delta=0.01,
    horizon=0.6,
    zmp_box_x=0.02,
    zmp_box_y=0.02,
    lateral_distance=0.125,
    feasibility_x=0.05,
    feasibility_y=0.025,
    k_x=10.0,
    k_y=10.0,
    theta_max=math.pi / 16,
    swing_height=NAO.step.swing_height,
)
"""The NAO-class IS-MPC set of thesis ch. 7.2: delta = 10 ms, T_h = 0.6 s, single/double
support 0.2/0.1 s, ZMP box 0.02 m, ell = 0.125 m, x_f^max = 0.05 m, y_f^max = 0.025 m,
k_x = k_y = 10, theta_max = pi/16, CoM height 0.26 m, sole 0.16 x 0.088 m
(``NAO_MPC.replace(horizon=0.9, ...)`` for a variant)."""


# ---------------------------------------------------------------------------------------------
# Full-body constants (owned by the full-body/MuJoCo work, issue 7; everything above is the
# gait-level part). The model is assets/nao/nao.xml, rebuilt by model_build/build_nao.py.
# ---------------------------------------------------------------------------------------------

from coexistence.robots.fullbody import (  # noqa: E402
    FallPosture,
    FallThresholds,
    FootFrames,
    FullBodyConstants,
)

NAO_FALL_POSTURE = FallPosture(
    knees=("LKneePitch", "RKneePitch"),
    ankles=("LAnklePitch", "RAnklePitch"),
    hip_pitches=("LHipPitch", "RHipPitch"),
    hip_rolls=("LHipRoll", "RHipRoll"),
    crouch_forward=(1.5, -1.0, 0.3),  # CoM 6 cm ahead of the sole centres, z 0.24 m
    crouch_backward=(1.9, -0.4, 0.3),  # 4 cm behind, z 0.22 m (hip at its limit)
    crouch_sideways=(1.6, -0.8, 0.2),  # 3 cm ahead, z 0.23 m
    lateral_lean=0.35,
    knee_asymmetry=0.4,
    head_pitch="HeadPitch",
    head_up=-0.3,
    chin_tucked=0.5,
    brace={
        "LShoulderPitch": 0.3, "LShoulderRoll": 0.15, "LElbowRoll": -0.3,
        "RShoulderPitch": 0.3, "RShoulderRoll": -0.15, "RElbowRoll": 0.3,
    },
    folded={
        "LShoulderPitch": 1.0, "LShoulderRoll": 0.0, "LElbowYaw": -0.5, "LElbowRoll": -1.5,
        "RShoulderPitch": 1.0, "RShoulderRoll": 0.0, "RElbowYaw": 0.5, "RElbowRoll": 1.5,
    },
)  # fmt: skip
"""NAO (knee up to 2.11 rad, ankle down to -1.19 rad, hip pitch negative = flexion); the CoM
positions are of the posture standing on flat soles (standing: z 0.26 m)."""


NAO_FULLBODY = FullBodyConstants(
    name="nao",
    model_file="nao/nao.xml",
    root_body="torso",
    torso_body="torso",
    left_foot=FootFrames("left_sole", "left_foot", "l_ankle", (0.02, 0.0, -0.04511)),
    right_foot=FootFrames("right_sole", "right_foot", "r_ankle", (0.02, 0.0, -0.04511)),
    gaze_site="gaze",
    head_camera="head_camera",
    left_hand_site="l_gripper",
    right_hand_site="r_gripper",
    leg_joints_left=(
        "LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll",
    ),
    leg_joints_right=(
        "RHipYawPitch", "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll",
    ),
    arm_joints_left=("LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw"),
    arm_joints_right=("RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw"),
    head_joints=("HeadYaw", "HeadPitch"),
    waist_joints=(),
    coupled_joints=(("RHipYawPitch", "LHipYawPitch"),),  # one motor on the real NAO
    stand_keyframe="stand",
    standing_com_height=0.26,  # = NAO.lip.com_height; the keyframe is solved for it
    foot_separation=0.1,
    # Torso origin is 0.31 m high standing, about 0.05 m lying; 0.5 rad = 29 deg of tilt.
    fall_posture=NAO_FALL_POSTURE,
    fall=FallThresholds(min_root_height=0.18, max_tilt=0.5),
    # upper arms down along the trunk, elbows fully bent, forearms across the belly
    folded_arms_left=(1.45, 0.05, -1.5, -1.5, 0.0),
    folded_arms_right=(1.45, -0.05, 1.5, 1.5, 0.0),
    hand_contact_offset=0.015,  # the gripper site is 1.5 cm above the hand's lowest point
    # Swing apex 0.03 m, not the set's 0.02 m: at 0.02 m the toe of the full-body NAO scuffs
    # the floor at mid-swing (servo lag and the swing leg's sag).
    swing_height=0.03,
)  # fmt: skip
