"""The safe-fall controller on the full body (thesis sec. 6.1; it overrides the control scheme
of Fig. 4.5, sec. 4.5): direct joint set points, no IK (the feet are no longer a constraint).

:meth:`FallController.start` takes the :class:`~coexistence.behaviors.safe_fall.FallPlan` and
the set points in force; each :meth:`FallController.step` returns the actuator set points (nu,)
for the next control period. Phases (fallback order of :meth:`~FallController.step`):

1. ``POSTURE``: from the set points at the start to the protective posture in
   ``posture_time`` (a C1 cubic in time), the servos at ``posture_stiffness`` of their nominal
   stiffness (moderate: fast enough to reach the posture, soft against the first contacts);
2. ``IMPACT``: once a non-foot body touches the floor (:func:`~coexistence.plants.mujoco.state.
   robot_floor_contacts`), every servo drops to ``impact_stiffness`` (post-impact compliance,
   the motors as soft spring-dampers [44]) and the posture set points are held.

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
from coexistence.plants.mujoco.simulation import FullBodySimulation
from coexistence.plants.mujoco.state import robot_floor_contacts
from coexistence.robots.fullbody import FallPosture, FullBodyConstants

FloatArray = NDArray[np.float64]


"""The protective postures per full-body robot."""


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


def _smooth(s: float) -> float:
    s = min(1.0, max(0.0, s))
    return s * s * (3.0 - 2.0 * s)


class FallController:
    """Drives the robot of ``simulation`` to the protective posture of a fall plan (module
    docstring). Mutable; :meth:`start` once, then :meth:`step` every control period.

    Args:
        simulation: the simulation whose servos are commanded (and softened).
        robot: its full-body constants (the posture is ``robot.fall_posture``).
        settings: timing and compliance.
        posture: overrides the robot's posture table.
    """

    def __init__(
        self,
        simulation: FullBodySimulation,
        robot: FullBodyConstants,
        settings: FallControllerSettings | None = None,
        *,
        posture: FallPosture | None = None,
    ) -> None:
        if posture is None:
            if robot.fall_posture is None:
                raise ParameterError(f"robot {robot.name!r} has no fall posture")
            posture = robot.fall_posture
        self.simulation = simulation
        self.robot = robot
        self.settings = settings or FallControllerSettings()
        self.posture = posture
        model = simulation.model
        self._actuator = {
            model.joint(int(j)).name: a for a, j in enumerate(model.actuator_trnid[:, 0])
        }
        self._lower, self._upper = model.jnt_range[model.actuator_trnid[:, 0]].T.copy()
        self._feet = set(simulation.scene.foot_geoms)
        self.phase = FallPhase.IDLE
        self.plan: FallPlan | None = None
        self.start_time: float | None = None
        """Simulated time (s) at :meth:`start`."""
        self.impact_time: float | None = None
        """Simulated time (s) of the first non-foot floor contact seen by :meth:`step`."""
        self._from = np.zeros(model.nu)
        self.goal = np.zeros(model.nu)
        """The posture's actuator set points (nu,) (rad), after :meth:`start`."""

    def posture_targets(self, plan: FallPlan, targets_now: ArrayLike) -> FloatArray:
        """Actuator set points (nu,) (rad) of the protective posture of ``plan``: the joints of
        the posture table set, the others at ``targets_now``; clipped to the joint ranges."""
        p = self.posture
        goal = np.array(targets_now, dtype=float)
        if goal.shape != (self.simulation.model.nu,):
            raise ParameterError(
                f"targets must have shape ({self.simulation.model.nu},), got {goal.shape}"
            )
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
            bend = float(np.clip(bend, *self._range(knee)))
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
        for joint, value in values.items():
            a = self._actuator.get(joint)
            if a is not None:  # a coupled follower (NAO's RHipYawPitch) has no actuator
                goal[a] = value
        return np.clip(goal, self._lower, self._upper)

    def _range(self, joint: str) -> tuple[float, float]:
        low, high = self.simulation.model.joint(joint).range
        return float(low), float(high)

    def start(self, plan: FallPlan, targets_now: ArrayLike) -> None:
        """Take over now with ``plan`` from the set points in force ``targets_now`` (nu,)."""
        if self.phase is not FallPhase.IDLE:
            raise LifecycleError("FallController.start: already started (a fall is final)")
        self.goal = self.posture_targets(plan, targets_now)
        self._from = np.array(targets_now, dtype=float)
        self.plan = plan
        self.start_time = self.simulation.time
        self.phase = FallPhase.POSTURE
        self.simulation.set_stiffness(None, self.settings.posture_stiffness)

    def step(self) -> FloatArray:
        """The actuator set points (nu,) for the next control period (module docstring)."""
        if self.phase is FallPhase.IDLE or self.start_time is None:
            raise LifecycleError("FallController.step before start()")
        sim = self.simulation
        if self.phase is FallPhase.POSTURE and self._body_on_floor():
            self.phase = FallPhase.IMPACT
            self.impact_time = sim.time
            sim.set_stiffness(None, self.settings.impact_stiffness)
        t_end = sim.time + self.robot.control_period - self.start_time
        s = _smooth(t_end / self.settings.posture_time)
        return self._from + s * (self.goal - self._from)

    def _body_on_floor(self) -> bool:
        contacts = robot_floor_contacts(self.simulation.scene, self.simulation.data)
        return any(g not in self._feet for g, _, _ in contacts)
