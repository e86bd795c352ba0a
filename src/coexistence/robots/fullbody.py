"""The type of a robot's full-body constants (MJCF model, frames, posture, fall thresholds).

Each robot module (:mod:`coexistence.robots.nao`, :mod:`coexistence.robots.jvrc1`) instantiates
:class:`FullBodyConstants` once, in a section at its end; :func:`get_fullbody` looks them up by
robot name. Frames are MuJoCo names in the committed MJCF (``robots/assets/<robot>/``):

- sole sites sit at the centre of the foot rectangle, on the sole, x forward, z up
  (the foot frame of :class:`coexistence.gait.timing.FootGeometry`);
- the gaze site looks along its +x axis (the head camera's line of sight).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from coexistence.errors import ParameterError, require_non_negative, require_positive

ASSETS = Path(__file__).resolve().parent / "assets"
"""Directory of the committed robot models."""


@dataclass(frozen=True)
class WalkEnvelope:
    """The walking velocities (robot frame) the full body realises without falling. The three
    components share one budget:

        |v_x| / v_x,max + |v_y| / v_y,max + |omega| / omega_max <= 1,

    with v_x,max = ``forward`` when v_x > 0 and ``backward`` otherwise. Measured on the
    MuJoCo body, not derived from the IS-MPC set (whose step geometry alone allows more): the
    campaign ``walk_envelope_fullbody_<robot>`` walks from standing at the boundary's
    vertices, edge midpoints and face centres and at half of them, then stops
    (docs/fullbody.md, "Walking envelope").

    Attributes:
        forward: largest forward speed (m/s), > 0.
        backward: largest backward speed (m/s, a magnitude), > 0.
        lateral: largest sideways speed (m/s), > 0.
        turn: largest turning rate (rad/s), > 0.
    """

    forward: float
    backward: float
    lateral: float
    turn: float

    def __post_init__(self) -> None:
        require_positive("WalkEnvelope.forward (m/s)", self.forward)
        require_positive("WalkEnvelope.backward (m/s)", self.backward)
        require_positive("WalkEnvelope.lateral (m/s)", self.lateral)
        require_positive("WalkEnvelope.turn (rad/s)", self.turn)

    def load(self, vx: float, vy: float, omega: float) -> float:
        """The envelope's left-hand side for (v_x, v_y) (m/s) and omega (rad/s): at most 1
        inside (NaN for a NaN component)."""
        longitudinal = self.forward if vx > 0.0 else self.backward
        return abs(vx) / longitudinal + abs(vy) / self.lateral + abs(omega) / self.turn

    def factor(self, vx: float, vy: float, omega: float) -> float:
        """The factor in (0, 1] that scales (v_x, v_y, omega) onto the envelope when outside
        it (1 / :meth:`load`), 1 inside; the direction is kept."""
        load = self.load(vx, vy, omega)
        return 1.0 if load <= 1.0 else 1.0 / load

    def describe(self) -> str:
        """The inequality with its numbers, for messages."""
        return (
            f"|vx| / {self.forward:g} (forward) or {self.backward:g} (backward) m/s + "
            f"|vy| / {self.lateral:g} m/s + |omega| / {self.turn:g} rad/s <= 1"
        )


@dataclass(frozen=True)
class FallThresholds:
    """When the robot is declared fallen (any condition).

    Attributes:
        min_root_height: root (pelvis/torso) height below which the robot fell (m, world z).
        max_tilt: torso tilt from vertical beyond which the robot fell (rad).
    """

    min_root_height: float
    max_tilt: float

    def __post_init__(self) -> None:
        require_positive("min_root_height (m)", self.min_root_height)
        if not 0.0 < self.max_tilt < math.pi:
            raise ParameterError(f"max_tilt must be in (0, pi) rad, got {self.max_tilt!r}")


@dataclass(frozen=True)
class FallPosture:
    """A robot's protective postures of the safe fall (joint names of its MJCF, rad; used by
    :mod:`coexistence.control.fall_posture`).

    Attributes:
        knees, ankles, hip_pitches, hip_rolls: the (left, right) leg joints.
        crouch_forward, crouch_backward, crouch_sideways: per posture kind (knee, ankle,
            lean) (rad): knee and ankle pitch of the crouch and the trunk pitch towards the
            toes, via the hip pitch.
        lateral_lean: hip roll (rad, both legs, + = trunk to the left) at a sideways fall.
        knee_asymmetry: extra knee bend (rad) on the side of a sideways fall, as much less on
            the other side.
        head_pitch: the neck pitch joint; head_up / chin_tucked: its angle when bracing
            forward / otherwise.
        brace, folded: arm joint targets (arms forward to brace; arms folded in front of the
            chest), left and right.

    Conventions (both robots' MJCF, checked by the tests): the hip, knee and ankle pitch axes
    are parallel and a positive sum tilts the trunk backwards relative to the soles; a
    positive roll of both hips tilts it to the left.
    """

    knees: tuple[str, str]
    ankles: tuple[str, str]
    hip_pitches: tuple[str, str]
    hip_rolls: tuple[str, str]
    crouch_forward: tuple[float, float, float]
    crouch_backward: tuple[float, float, float]
    crouch_sideways: tuple[float, float, float]
    lateral_lean: float
    knee_asymmetry: float
    head_pitch: str
    head_up: float
    chin_tucked: float
    brace: Mapping[str, float]
    folded: Mapping[str, float]


@dataclass(frozen=True)
class FootFrames:
    """One foot: ``sole_site`` (frame at the sole-rectangle centre), ``geom`` (its box),
    ``ankle_body`` (the body holding both) and ``sole_offset`` (sole-site position in the ankle
    body frame, (x, y, z) in m)."""

    sole_site: str
    geom: str
    ankle_body: str
    sole_offset: tuple[float, float, float]


@dataclass(frozen=True)
class FullBodyConstants:
    """Full-body constants of one robot (SI units, MuJoCo names).

    Attributes:
        name: robot name (as :func:`coexistence.robots.get_robot`).
        model_file: the MJCF file, relative to :data:`ASSETS`.
        root_body: the free-floating body (pelvis / torso).
        torso_body: the body kept upright by the controller.
        left_foot, right_foot: foot frames.
        gaze_site: head frame whose +x axis is pointed at gaze targets.
        head_camera: MuJoCo camera fixed to the head.
        left_hand_site, right_hand_site: hand frames.
        leg_joints_left, leg_joints_right: leg joints, hip to ankle.
        arm_joints_left, arm_joints_right: arm joints, shoulder to wrist.
        head_joints: neck joints.
        waist_joints: trunk joints (may be empty).
        coupled_joints: (follower, leader) pairs tied by a joint equality in the model.
        stand_keyframe: MJCF keyframe of the nominal standing posture.
        standing_com_height: CoM height above the soles in that posture (m).
        foot_separation: lateral distance between sole centres in that posture (m).
        fall: fall thresholds.
        control_period: period of the joint commands (s).
        folded_arms_left, folded_arms_right: the arms folded against the trunk (rad, in the
            order of the arm joints): the low-impact configuration of stop action A1.
        hand_contact_offset: height of the hand site above a table the hand touches (m).
        fall_posture: the safe fall's protective postures (None: no safe fall).
        swing_height: the IS-MPC's swing apex on the full body (m), None for the gait-level
            set's.
        replan_every: the IS-MPC replans every this many control periods on the full body
            and plays its plan back in between (:class:`~coexistence.gait.multirate.
            MultiRateGenerator`; 1 = every period).
        zmp_tracking_error: the full body's sagittal ZMP tracking error (m, p95 of the measured
            CoP less the planned ZMP walking): the reference velocity's rate limit keeps the
            planned ZMP this far inside its box (:meth:`~coexistence.gait.reference_limiter.
            ReferenceRateLimits.for_mpc`; 0: the LIP's bound).
        gaze_yaw_max: the largest gaze yaw from the feet heading (rad) the head task asks for
            (:mod:`coexistence.control.gaze`); None: the neck's yaw range less 0.1 rad.
        stop_holds_single_support: the emergency stop may stop on one foot (hold the gait
            clock in single support, ``EmergencyStopParameters.hold_single_support``); False:
            it always finishes the step in progress.
        stop_finishes_step_within: a stop requested this close to a touch-down (s) lets the
            step finish as planned (``EmergencyStopParameters.finish_step_within``): the swing
            foot, near the floor, cannot be sent 10 cm back by a zero reference.
        walk_envelope: the commanded walking velocities this body realises without falling
            (:class:`WalkEnvelope`, measured); None: only the IS-MPC set's gait limit.
        evasion_path: how this body walks an evasion when ``[evasion] path`` is not given:
            ``"planning"`` (footsteps along the unicycle, the thesis's closed-form CoM, open
            loop under the capture-point feedback) or ``"mpc"`` (the unicycle velocities as
            IS-MPC references, replanned from the measured state).
    """

    name: str
    model_file: str
    root_body: str
    torso_body: str
    left_foot: FootFrames
    right_foot: FootFrames
    gaze_site: str
    head_camera: str
    left_hand_site: str
    right_hand_site: str
    leg_joints_left: tuple[str, ...]
    leg_joints_right: tuple[str, ...]
    arm_joints_left: tuple[str, ...]
    arm_joints_right: tuple[str, ...]
    head_joints: tuple[str, ...]
    waist_joints: tuple[str, ...]
    coupled_joints: tuple[tuple[str, str], ...]
    stand_keyframe: str
    standing_com_height: float
    foot_separation: float
    fall: FallThresholds
    control_period: float = 0.01
    folded_arms_left: tuple[float, ...] = ()
    folded_arms_right: tuple[float, ...] = ()
    hand_contact_offset: float = 0.0
    fall_posture: FallPosture | None = None
    replan_every: int = 1
    swing_height: float | None = None
    zmp_tracking_error: float = 0.0
    gaze_yaw_max: float | None = None
    stop_holds_single_support: bool = True
    stop_finishes_step_within: float = 0.0
    evasion_path: Literal["planning", "mpc"] = "planning"
    walk_envelope: WalkEnvelope | None = None

    def __post_init__(self) -> None:
        if self.gaze_yaw_max is not None and not 0.0 < self.gaze_yaw_max <= math.pi:
            raise ParameterError(f"gaze_yaw_max must be in (0, pi] rad, got {self.gaze_yaw_max}")
        require_non_negative("zmp_tracking_error (m)", self.zmp_tracking_error)
        require_non_negative("stop_finishes_step_within (s)", self.stop_finishes_step_within)
        if self.replan_every < 1:
            raise ParameterError(f"replan_every must be >= 1 period, got {self.replan_every}")
        for side, folded, joints in (
            ("left", self.folded_arms_left, self.arm_joints_left),
            ("right", self.folded_arms_right, self.arm_joints_right),
        ):
            if folded and len(folded) != len(joints):
                raise ParameterError(
                    f"folded_arms_{side} needs one angle per arm joint ({len(joints)}), "
                    f"got {len(folded)}"
                )
        require_positive("standing_com_height (m)", self.standing_com_height)
        require_positive("foot_separation (m)", self.foot_separation)
        require_positive("control_period (s)", self.control_period)
        if self.fall.min_root_height >= self.standing_com_height:
            raise ParameterError(
                f"fall.min_root_height {self.fall.min_root_height} m must be below the "
                f"standing CoM height {self.standing_com_height} m"
            )

    @property
    def model_path(self) -> Path:
        """Absolute path of the MJCF file."""
        return ASSETS / self.model_file

    @property
    def joints(self) -> tuple[str, ...]:
        """Every hinge joint listed in the constants."""
        return (
            self.leg_joints_left
            + self.leg_joints_right
            + self.waist_joints
            + self.head_joints
            + self.arm_joints_left
            + self.arm_joints_right
        )

    @property
    def arm_joints(self) -> tuple[str, ...]:
        """Both arms' joints, left then right."""
        return self.arm_joints_left + self.arm_joints_right
