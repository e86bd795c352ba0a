"""The safe-fall controller (thesis sec. 6.1; it overrides the control scheme of Fig. 4.5,
sec. 4.5): direct joint set points, no IK (the feet are no longer a constraint). Robot-agnostic:
it knows the actuated joints by name and range, and is told whether a non-foot body touches the
floor; the robot adapter (:mod:`coexistence.plants.mujoco.fall_controller` for the simulation)
applies its set points and servo stiffness.

:meth:`FallPostureController.start` takes the :class:`~coexistence.behaviors.safe_fall.FallPlan`
and the set points in force; each :meth:`FallPostureController.step` returns a
:class:`FallCommand` (actuator set points (nu,), servo stiffness scale) for the next control
period. Phases:

1. ``POSTURE``: from the set points at the start to the protective posture in
   ``posture_time`` (a C1 cubic in time), the servos at ``posture_stiffness`` of their nominal
   stiffness (moderate: fast enough to reach the posture, soft against the first contacts);
2. ``IMPACT``: once a non-foot body touches the floor, every servo drops to
   ``impact_stiffness`` (post-impact compliance, the motors as soft spring-dampers [44]) and
   the posture set points are held.

The posture (:class:`~coexistence.robots.fullbody.FallPosture`, ``FullBodyConstants.
fall_posture`` of each robot) is a crouch that lowers
the CoM and shifts it towards the chosen direction [52, 53, 54]: per kind a knee bend, an ankle
flexion and a trunk ``lean`` towards the toes, the hip pitch q_hp = -lean - q_knee - q_ankle (the
hip, knee and ankle pitch axes are parallel: the trunk's pitch relative to the soles is minus
their sum); the ankle sets where the crouched CoM sits over the feet (forward: ahead of them,
arms forward to brace, head up; backward: behind them, sitting down with the trunk rounded,
arms folded in front of the chest, chin tucked; sideways: over them, arms folded, chin tucked).
Steering (phi the chosen fall direction relative to the heading, lateral = sin(phi)): both hip
rolls add ``lateral_lean`` sin(phi) (the trunk leans to the side of the fall) and the knee on
that side bends ``knee_asymmetry`` sin(phi) deeper, the other one as much less (the body drops
towards the bent leg): the hip/knee strategy that bends the fall direction within the plan's
cone.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.behaviors.safe_fall import FallPlan, PostureKind
from coexistence.errors import LifecycleError, ParameterError, require_positive
from coexistence.robots.fullbody import FallPosture

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FallControllerSettings:
    """Timing and compliance of the fall controller (module docstring); validated.

    Attributes:
        posture_time: time to reach the posture (s).
        posture_stiffness: servo stiffness scale while moving to the posture, in (0, 1].
        impact_stiffness: servo stiffness scale from the first non-foot floor contact, (0, 1].
    """

    posture_time: float = 0.25
    posture_stiffness: float = 0.6
    impact_stiffness: float = 0.1

    def __post_init__(self) -> None:
        require_positive("posture_time (s)", self.posture_time)
        for name in ("posture_stiffness", "impact_stiffness"):
            value = getattr(self, name)
            if not 0.0 < value <= 1.0:
                raise ParameterError(f"{name} must be in (0, 1], got {value!r}")


class FallPhase(enum.Enum):
    """Where the fall controller is (module docstring)."""

    IDLE = "idle"
    POSTURE = "posture"
    IMPACT = "impact"


@dataclass(frozen=True)
class FallCommand:
    """One period's command of the fall controller.

    Attributes:
        targets: actuator set points (nu,) (rad).
        stiffness: scale of every servo's nominal stiffness, in (0, 1].
    """

    targets: FloatArray
    stiffness: float


@dataclass(frozen=True)
class ActuatedJoints:
    """The actuated joints, in actuator order: names (nu,) and ranges (rad), shape (nu,) each."""

    names: tuple[str, ...]
    lower: FloatArray
    upper: FloatArray

    def __post_init__(self) -> None:
        n = len(self.names)
        if self.lower.shape != (n,) or self.upper.shape != (n,):
            raise ParameterError(
                f"joint ranges must have shape ({n},), got {self.lower.shape}, {self.upper.shape}"
            )
        if np.any(self.lower > self.upper):
            raise ParameterError("joint ranges must have lower <= upper")

    def range(self, joint: str) -> tuple[float, float]:
        """The range (rad) of ``joint`` (an actuated one)."""
        i = self.names.index(joint)
        return float(self.lower[i]), float(self.upper[i])


def _smooth(s: float) -> float:
    s = min(1.0, max(0.0, s))
    return s * s * (3.0 - 2.0 * s)


def posture_targets(
    plan: FallPlan, posture: FallPosture, joints: ActuatedJoints, targets_now: ArrayLike
) -> FloatArray:
    """Actuator set points (nu,) (rad) of the protective posture of ``plan`` (module docstring):
    the joints of ``posture`` set, the others at ``targets_now``; clipped to the joint ranges.
    A joint of the posture without an actuator (a coupled follower, NAO's RHipYawPitch) is
    skipped."""
    p = posture
    goal = np.array(targets_now, dtype=float)
    nu = len(joints.names)
    if goal.shape != (nu,):
        raise ParameterError(f"targets must have shape ({nu},), got {goal.shape}")
    values: dict[str, float] = {}
    q_knee, q_ankle, lean = {
        PostureKind.FORWARD: p.crouch_forward,
        PostureKind.BACKWARD: p.crouch_backward,
        PostureKind.SIDEWAYS: p.crouch_sideways,
    }[plan.kind]
    roll = p.lateral_lean * plan.lateral
    legs = zip(p.knees, p.ankles, p.hip_pitches, p.hip_rolls, (1.0, -1.0), strict=True)
    for knee, ankle, hip, hip_roll, side in legs:
        bend = q_knee + side * p.knee_asymmetry * plan.lateral  # deeper on the fall side
        bend = float(np.clip(bend, *joints.range(knee)))
        values[knee] = bend
        values[ankle] = q_ankle
        values[hip] = -lean - bend - q_ankle  # trunk pitch forwards = -(sum of pitches)
        values[hip_roll] = roll
    if plan.kind is PostureKind.FORWARD:
        values[p.head_pitch] = p.head_up
        values.update(p.brace)
    else:
        values[p.head_pitch] = p.chin_tucked
        values.update(p.folded)
    index = {name: a for a, name in enumerate(joints.names)}
    for joint, value in values.items():
        a = index.get(joint)
        if a is not None:
            goal[a] = value
    return np.clip(goal, joints.lower, joints.upper)


class FallPostureController:
    """Drives the actuated joints to the protective posture of a fall plan (module docstring).
    Mutable; :meth:`start` once, then :meth:`step` every control period.

    Args:
        posture: the robot's posture table (``FullBodyConstants.fall_posture``).
        joints: the actuated joints and their ranges.
        control_period: s, > 0.
        settings: timing and compliance.
    """

    def __init__(
        self,
        posture: FallPosture,
        joints: ActuatedJoints,
        control_period: float,
        settings: FallControllerSettings | None = None,
    ) -> None:
        require_positive("control_period (s)", control_period)
        self.posture = posture
        self.joints = joints
        self.control_period = control_period
        self.settings = settings or FallControllerSettings()
        self.phase = FallPhase.IDLE
        self.plan: FallPlan | None = None
        self.start_time: float | None = None
        """Time (s) at :meth:`start`."""
        self.impact_time: float | None = None
        """Time (s) of the first non-foot floor contact seen by :meth:`step`."""
        nu = len(joints.names)
        self._from = np.zeros(nu)
        self.goal = np.zeros(nu)
        """The posture's actuator set points (nu,) (rad), after :meth:`start`."""

    def start(self, t: float, plan: FallPlan, targets_now: ArrayLike) -> FallCommand:
        """Take over at ``t`` (s) with ``plan`` from the set points in force ``targets_now``
        (nu,); the returned stiffness applies from now."""
        if self.phase is not FallPhase.IDLE:
            raise LifecycleError("FallPostureController.start: already started (a fall is final)")
        self.goal = posture_targets(plan, self.posture, self.joints, targets_now)
        self._from = np.array(targets_now, dtype=float)
        self.plan = plan
        self.start_time = t
        self.phase = FallPhase.POSTURE
        return FallCommand(self._from.copy(), self.settings.posture_stiffness)

    def step(self, t: float, body_on_floor: bool) -> FallCommand:
        """The command for the period starting at ``t`` (s); ``body_on_floor``: a body other
        than the feet touches the floor now."""
        if self.phase is FallPhase.IDLE or self.start_time is None:
            raise LifecycleError("FallPostureController.step before start()")
        if self.phase is FallPhase.POSTURE and body_on_floor:
            self.phase = FallPhase.IMPACT
            self.impact_time = t
        stiffness = (
            self.settings.impact_stiffness
            if self.phase is FallPhase.IMPACT
            else self.settings.posture_stiffness
        )
        s = _smooth((t + self.control_period - self.start_time) / self.settings.posture_time)
        return FallCommand(self._from + s * (self.goal - self._from), stiffness)
