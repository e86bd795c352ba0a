"""NAO-class robot constants (SI units).

Gait values from the thesis: ch. 7.1 (evasion: step 0.08 m, double/single support
0.122 s / 0.425 s) and ch. 7.2 (MPC walk: single 0.2 s, double 0.1 s, ZMP box 0.02 m).
NAO's CoM height while walking with bent knees is about 0.26 m; its sole is about
0.16 m x 0.09 m; the hips are 0.1 m apart.

Actuators (:data:`NAO_ACTUATORS`, at the end): peak and rated torques from Aldebaran's NAO motor
data (doc.aldebaran.com 1-14, "H25 - Motors - V3.2": stall / nominal torque of the RE-max 24
(legs) and RE-max 17 (head, arms) motors times each joint's reduction ratio), joint speed limits
from the qibullet 1.4.6 URDF (the motors' no-load speeds through the gears), armature an
estimate, servo gains this model's; the model's mass (5.31 kg, the URDF's) is the 5.3 kg of the
thesis's NAO-class robot.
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
    WalkEnvelope,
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
    # Swing apex 0.02 m, the set's (thesis ch. 7.2). With the motors' limits (NAO_ACTUATORS
    # below) 0.03 m is out of reach at the 0.2 s single support: the swing knee runs at its
    # no-load speed (6.4 rad/s), the stance knee at its stall torque, the soles slip and the
    # robot walks backwards (-0.06 m/s at a 0.1 m/s command); 0.025 m does the same. Without the
    # limits and with set points held over the period, 0.02 m scuffed (the 0.03 m of before).
    swing_height=0.02,
    # measured: walk_envelope_fullbody_nao, 54/54 up (max tilt 0.06 rad, no fallback); outside
    # it, 0.2 m/s with a 0.52 rad/s turn and 0.264 m/s straight (the IS-MPC's gait limit)
    # fell (docs/fullbody.md, "Walking envelope")
    walk_envelope=WalkEnvelope(forward=0.2, backward=0.1, lateral=0.067, turn=0.52),
)  # fmt: skip


# ---------------------------------------------------------------------------------------------
# Actuators (issue 14): written into assets/nao/nao.xml by model_build/build_nao.py and applied
# by the simulator as a torque-speed envelope (plants/mujoco/actuators.py).
#
# Torques: Aldebaran's NAO motor data (doc.aldebaran.com 1-14, "H25 - Motors - V3.2"): motor
# type 1 (RE-max 24: stall 59.5 mN m, nominal 12.3 mN m) in the legs, type 2 (RE-max 17: stall
# 15.1 mN m, nominal 3.4 mN m) in the head and arms, times the reduction ratio of each joint
# (type 1: A 201.3, B 130.85; type 2: A 150.27, B 173.22), without the gear efficiency (as the
# documentation lists them): knee, hip pitch, ankle pitch (1B) 7.79 / 1.61 N m, hip yaw-pitch,
# hip roll, ankle roll (1A) 11.98 / 2.48 N m (peak / rated). WristYaw: the qibullet URDF's
# effort (0.41 N m; the V3.2 wrist motor's speed does not match the URDF's).
# Speeds: the URDF's velocity limits (qibullet 1.4.6 nao.urdf), which are the motors' no-load
# speeds through the gears (8000 rpm / 201.3 = 4.16 rad/s, / 130.85 = 6.40 rad/s; 11 900 rpm /
# 173.22 = 7.19 rad/s).
# The URDF's own efforts (3.35 / 3.02 N m in the legs) lie between the rated and the stall
# torques; they are not used.
# Armature: an estimate (rotor inertia about 4e-7 kg m^2 times the squared ratio: 0.007-0.016
# kg m^2 in the legs), not from a datasheet checked here.
# Gains: no reference description of NAO has servo gains (qibullet drives pybullet's position
# control at the URDF effort); the gains are this model's (docs/fullbody.md, Actuators).
# ---------------------------------------------------------------------------------------------

from coexistence.robots.constants import JointActuator  # noqa: E402

_DOC = "Aldebaran NAO H25 V3.2 motors: stall/nominal torque x reduction; speed: qibullet URDF"


def _nao_actuator(
    stall_mnm: float,
    nominal_mnm: float,
    ratio: float,
    speed: float,
    kp: float,
    kv: float,
    armature: float,
    damping: float,
) -> JointActuator:
    return JointActuator(peak_torque=stall_mnm * 1e-3 * ratio,
                         rated_torque=nominal_mnm * 1e-3 * ratio, no_load_speed=speed, kp=kp,
                         kv=kv, armature=armature, damping=damping, source=_DOC)  # fmt: skip


_LEG_GAINS = (600.0, 7.5, 0.01, 0.05)  # kp N m/rad, kv N m s/rad, armature kg m^2, damping
_ARM_GAINS = (20.0, 0.4, 0.004, 0.02)
_HEAD_GAINS = (15.0, 0.3, 0.004, 0.02)
_LEG_A = _nao_actuator(59.5, 12.3, 201.3, 4.16174, *_LEG_GAINS)
_LEG_B = _nao_actuator(59.5, 12.3, 130.85, 6.40239, *_LEG_GAINS)
_ARM_A = _nao_actuator(15.1, 3.4, 150.27, 8.26797, *_ARM_GAINS)
_ARM_B = _nao_actuator(15.1, 3.4, 173.22, 7.19407, *_ARM_GAINS)
_HEAD_A = _nao_actuator(15.1, 3.4, 150.27, 8.26797, *_HEAD_GAINS)
_HEAD_B = _nao_actuator(15.1, 3.4, 173.22, 7.19407, *_HEAD_GAINS)
_WRIST = JointActuator(
    peak_torque=0.4075,
    rated_torque=0.4075,
    no_load_speed=24.6229,
    kp=_ARM_GAINS[0],
    kv=_ARM_GAINS[1],
    armature=_ARM_GAINS[2],
    damping=_ARM_GAINS[3],
    source="qibullet 1.4.6 nao.urdf effort/velocity",
)

NAO_ACTUATORS: dict[str, JointActuator] = {
    "HeadYaw": _HEAD_A, "HeadPitch": _HEAD_B,
    **{f"{s}{j}": _LEG_A for s in "LR" for j in ("HipYawPitch", "HipRoll", "AnkleRoll")},
    **{f"{s}{j}": _LEG_B for s in "LR" for j in ("HipPitch", "KneePitch", "AnklePitch")},
    **{f"{s}{j}": _ARM_A for s in "LR" for j in ("ShoulderPitch", "ElbowYaw")},
    **{f"{s}{j}": _ARM_B for s in "LR" for j in ("ShoulderRoll", "ElbowRoll")},
    "LWristYaw": _WRIST, "RWristYaw": _WRIST,
}  # fmt: skip
"""NAO's actuator of every hinge joint (MJCF names; RHipYawPitch has no actuator in the model:
it follows LHipYawPitch, one motor on the real robot)."""
