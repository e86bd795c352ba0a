"""Inputs and outputs of the kinematic controller (frozen values, SI units, world frame).

The world frame is MuJoCo's: z up, ground at z = 0. Foot poses are those of the sole frames
(centre of the sole rectangle, see :class:`coexistence.robots.fullbody.FootFrames`), as
:class:`coexistence.gait.swing.FootPose` (position (3,), yaw); roll and pitch are always flat.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, finite_vector
from coexistence.gait.swing import FootPose
from coexistence.world.frames import mean_angle

FloatArray = NDArray[np.float64]


def _vector(owner: str, name: str, value: object, size: int) -> FloatArray:
    return finite_vector(f"{owner}.{name}", value, size)


@dataclass(frozen=True)
class ArmPosture:
    """Joint angles of both arms (rad), in the order of
    :attr:`FullBodyConstants.arm_joints_left` / ``arm_joints_right``; shapes (n_arm,)."""

    left: FloatArray
    right: FloatArray

    def __post_init__(self) -> None:
        for name in ("left", "right"):
            value = np.array(getattr(self, name), dtype=float)
            if value.ndim != 1 or not np.isfinite(value).all():
                raise ParameterError(f"ArmPosture.{name} must be a finite 1-D array, got {value}")
            value.setflags(write=False)
            object.__setattr__(self, name, value)


@dataclass(frozen=True)
class HandTarget:
    """Where one hand site should be (manipulation task generator, thesis sec. 4.5.2).

    Attributes:
        position: hand-site position (m), shape (3,), in the frame of the rest of the
            :class:`WholeBodyReference` (the world, or the frame of the plan under a footstep
            drift). Position only: the hand's orientation is left to the arm posture.
        cost: task cost (1/m); ``None`` uses :attr:`ControllerWeights.hand
            <coexistence.control.kinematic_controller.ControllerWeights.hand>`. Keep it well
            below the feet and CoM costs (1000) so that balance keeps priority.
    """

    position: FloatArray
    cost: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _vector("HandTarget", "position", self.position, 3))
        if self.cost is not None and not (np.isfinite(self.cost) and self.cost > 0.0):
            raise ParameterError(f"HandTarget.cost must be a finite number > 0, got {self.cost!r}")


@dataclass(frozen=True)
class HandTargets:
    """Targets of both hands; ``None`` leaves that hand to the arm posture."""

    left: HandTarget | None = None
    right: HandTarget | None = None

    def __post_init__(self) -> None:
        for name in ("left", "right"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, HandTarget):
                raise ParameterError(
                    f"HandTargets.{name} must be a HandTarget or None, got {type(value).__name__}"
                )


@dataclass(frozen=True)
class WholeBodyReference:
    """What the task generators ask of the whole body for the end of the next control period.

    Attributes:
        com: CoM position (x, y, z) (m), shape (3,).
        com_velocity: CoM velocity (m/s), shape (3,); feed-forward: the CoM target of a step of
            ``dt`` is ``com + dt * com_velocity``.
        left_foot, right_foot: sole poses (position (3,) m, yaw rad), flat.
        head_target: point the gaze site's +x axis at this point (m), shape (3,); ``None``
            keeps the head at its nominal posture.
        arm_posture: arm joint targets; ``None`` keeps the nominal arm posture. With a hand
            target the posture of that arm is only a regularisation (low cost): the arm
            returns to it when the target is removed.
        torso_yaw: torso heading (rad); ``None`` uses the mean of the feet yaws.
        hands: hand-site position targets (:class:`HandTargets`); ``None``: no hand task.
    """

    com: FloatArray
    com_velocity: FloatArray
    left_foot: FootPose
    right_foot: FootPose
    head_target: FloatArray | None = None
    arm_posture: ArmPosture | None = None
    torso_yaw: float | None = None
    hands: HandTargets | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "com", _vector("WholeBodyReference", "com", self.com, 3))
        object.__setattr__(
            self,
            "com_velocity",
            _vector("WholeBodyReference", "com_velocity", self.com_velocity, 3),
        )
        for name in ("left_foot", "right_foot"):
            foot = getattr(self, name)
            _vector("WholeBodyReference", f"{name}.position", foot.position, 3)
            if not np.isfinite(foot.yaw):
                raise ParameterError(f"WholeBodyReference.{name}.yaw must be finite")
        if self.head_target is not None:
            object.__setattr__(
                self,
                "head_target",
                _vector("WholeBodyReference", "head_target", self.head_target, 3),
            )
        if self.hands is not None and not isinstance(self.hands, HandTargets):
            raise ParameterError(
                f"WholeBodyReference.hands must be HandTargets or None, got "
                f"{type(self.hands).__name__}"
            )

    @property
    def heading(self) -> float:
        """Torso yaw target (rad): ``torso_yaw`` or the circular mean of the feet yaws."""
        if self.torso_yaw is not None:
            return float(self.torso_yaw)
        return mean_angle([self.left_foot.yaw, self.right_foot.yaw])


@dataclass(frozen=True)
class JointCommand:
    """Output of one controller step.

    Attributes:
        q: configuration reached by integrating the IK velocity over ``dt``, shape (nq,):
            free-joint position (m) and quaternion (w, x, y, z), then joint angles (rad).
        qvel: the IK velocity, shape (nv,) (m/s, rad/s; free-joint angular part in the body
            frame, MuJoCo convention).
        actuator_targets: position-actuator set points (rad), shape (nu,), actuator order.
        solve_time: wall time of the step (s).
    """

    q: FloatArray
    qvel: FloatArray
    actuator_targets: FloatArray
    solve_time: float
