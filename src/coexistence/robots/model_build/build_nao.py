"""Rebuild ``assets/nao/nao.xml`` from the ``nao.urdf`` of the qibullet wheel.

Source: ``pip download --no-deps qibullet==1.4.6 -d /tmp/qib && cd /tmp/qib && unzip *.whl``,
then ``python -m coexistence.robots.model_build.build_nao /tmp/qib/qibullet/robot_data/nao.urdf``.
qibullet is Apache-2.0; its NAO meshes are under a separate licence and are never read: the
model keeps the URDF's kinematics and inertias and gets capsule/box geoms only.

Changes from the URDF: the hand joints (``LHand``, ``RHand``, fingers) are welded open at 0
and their inertia is merged into the wrist; sensor frames are dropped except the sole, gaze
and camera frames (sites); ``RHipYawPitch`` follows ``LHipYawPitch`` through a joint equality
(one motor on the real robot) and has no actuator; the feet are boxes matching the sole
rectangle of :data:`coexistence.robots.nao.NAO` (``foot``), centred ``SOLE_OFFSET_X`` ahead of
the ankle.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from coexistence.robots.model_build.mjcf_writer import (
    CameraSpec,
    GeomSpec,
    RobotMjcf,
    SiteSpec,
    actuator_gains,
    to_xml,
    write,
)
from coexistence.robots.model_build.standing import solve_standing
from coexistence.robots.model_build.urdf_tree import Body, matrix_to_quat, reduce_urdf
from coexistence.robots.nao import NAO, NAO_ACTUATORS

ASSET = Path(__file__).resolve().parents[1] / "assets" / "nao" / "nao.xml"

SOLE_DEPTH = 0.04511  # ankle roll axis above the sole (m), URDF ``LLeg_effector_fixedjoint``
SOLE_OFFSET_X = 0.02  # sole-rectangle centre ahead of the ankle (m): NAO's toe is 0.10 ahead
FOOT_THICKNESS = 0.02  # box foot height (m)

FINGERS = tuple(
    f"{side}{finger}"
    for side in "LR"
    for finger in ("Finger11", "Finger12", "Finger13", "Finger21", "Finger22", "Finger23",
                   "Thumb1", "Thumb2")
)  # fmt: skip
WELDED = ("LHand", "RHand", *FINGERS)

# Servo gains, torque and speed limits, armature: NAO_ACTUATORS (robots/nao.py, with sources).
# Legs 600 N m/rad: at 200 the loaded stance leg sags and lags enough that the measured ZMP
# leaves the plan by several cm at the thesis timing (0.2/0.1 s); 2000 rings (the contact and
# the 10 ms IK updates excite it). kv/kp = 12.5 ms.

BODY_GREY = (0.85, 0.85, 0.88, 1.0)
ACCENT = (0.25, 0.45, 0.85, 1.0)
DARK = (0.3, 0.3, 0.33, 1.0)


def geoms(foot_length: float, foot_width: float) -> list[GeomSpec]:
    """Capsule/box geoms of NAO (sizes from NAO's published dimensions), body frames."""
    half_foot = (foot_length / 2.0, foot_width / 2.0, FOOT_THICKNESS / 2.0)
    foot_z = -SOLE_DEPTH + FOOT_THICKNESS / 2.0
    out = [
        GeomSpec("torso", "box", (0.04, 0.06, 0.075), pos=(-0.01, 0.0, 0.035), rgba=BODY_GREY),
        GeomSpec("torso", "box", (0.035, 0.05, 0.02), pos=(-0.01, 0.0, -0.06), rgba=DARK),
        GeomSpec("Head", "sphere", (0.06,), pos=(0.0, 0.0, 0.055), rgba=BODY_GREY),
        GeomSpec("Head", "box", (0.012, 0.045, 0.012), pos=(0.055, 0.0, 0.06), rgba=ACCENT),
    ]
    for side, sign, y in (("L", 1.0, "l"), ("R", -1.0, "r")):
        out += [
            GeomSpec(f"{side}Thigh", "capsule", (0.03,), fromto=(0, 0, -0.015, 0, 0, -0.085),
                     rgba=BODY_GREY),
            GeomSpec(f"{side}Tibia", "capsule", (0.026,), fromto=(0, 0, -0.015, 0, 0, -0.09),
                     rgba=BODY_GREY),
            GeomSpec(f"{y}_ankle", "box", half_foot, pos=(SOLE_OFFSET_X, 0.0, foot_z),
                     name=f"{'left' if side == 'L' else 'right'}_foot", rgba=ACCENT),
            GeomSpec(f"{side}Bicep", "capsule", (0.024,),
                     fromto=(0.01, 0, 0, 0.095, sign * 0.015, 0), rgba=BODY_GREY),
            GeomSpec(f"{side}ForeArm", "capsule", (0.02,), fromto=(0, 0, 0, 0.05, 0, 0),
                     rgba=BODY_GREY),
            GeomSpec(f"{y}_wrist", "box", (0.03, 0.013, 0.02), pos=(0.04, 0.0, -0.005),
                     rgba=DARK),
        ]  # fmt: skip
    return out


def build(urdf: Path) -> str:
    """The MJCF text of NAO built from ``urdf``."""
    root = reduce_urdf(
        urdf,
        weld=WELDED,
        sites={"gaze": "gaze", "head_camera": "CameraTop_frame", "l_gripper": "l_gripper",
               "r_gripper": "r_gripper", "imu": "ImuTorsoAccelerometer_frame"},
        root_name="torso",
    )  # fmt: skip
    bodies = {b.name: b for b in _walk(root)}
    cam_pose = bodies["Head"].sites["head_camera"]
    # MuJoCo cameras look along -z with +y up; NAO's camera frame looks along +x, +z up.
    to_mj = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    cam_quat = tuple(matrix_to_quat(cam_pose[:3, :3] @ to_mj))
    gains = {
        b.joint.name: actuator_gains(NAO_ACTUATORS[b.joint.name])
        for b in _walk(root)
        if b.joint is not None
    }
    robot = RobotMjcf(
        model_name="nao",
        root=root,
        root_height=0.35,
        gains=gains,
        geoms=geoms(NAO.foot.length, NAO.foot.width),
        extra_sites=[
            SiteSpec("l_ankle", "left_sole", (SOLE_OFFSET_X, 0.0, -SOLE_DEPTH)),
            SiteSpec("r_ankle", "right_sole", (SOLE_OFFSET_X, 0.0, -SOLE_DEPTH)),
        ],
        cameras=[CameraSpec("Head", "head_camera", tuple(cam_pose[:3, 3]), cam_quat, 47.6)],
        joint_equalities=[("RHipYawPitch", "LHipYawPitch")],
        unactuated=frozenset({"RHipYawPitch"}),
        header="<!-- Generated by coexistence/robots/model_build/build_nao.py from qibullet "
        "1.4.6 nao.urdf (Apache-2.0); see ../NOTICE. Do not edit by hand. -->",
    )
    xml = to_xml(robot)
    qpos = solve_standing(
        xml,
        left_sole_site="left_sole",
        right_sole_site="right_sole",
        root_body="torso",
        torso_body="torso",
        com_height=NAO.lip.com_height,
        foot_separation=NAO.step.step_width,
        posture=STAND_POSTURE,
    )
    robot.keyframes = {"stand": qpos}
    return to_xml(robot)


STAND_POSTURE = {
    "LHipPitch": -0.45, "LKneePitch": 0.9, "LAnklePitch": -0.45,
    "RHipPitch": -0.45, "RKneePitch": 0.9, "RAnklePitch": -0.45,
    "LShoulderPitch": 1.4, "LShoulderRoll": 0.2, "LElbowYaw": -1.2, "LElbowRoll": -0.5,
    "RShoulderPitch": 1.4, "RShoulderRoll": -0.2, "RElbowYaw": 1.2, "RElbowRoll": 0.5,
}  # fmt: skip
"""Initial guess and rest posture of the standing solve (rad): bent knees, arms down."""


def _walk(body: Body) -> Iterator[Body]:
    yield body
    for c in body.children:
        yield from _walk(c)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("urdf", type=Path, help="qibullet/robot_data/nao.urdf")
    parser.add_argument("--out", type=Path, default=ASSET)
    args = parser.parse_args()
    write_text = build(args.urdf)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(write_text)
    print(f"wrote {args.out}")


__all__ = ["build", "main", "write"]

if __name__ == "__main__":
    main()
