"""Gait-phase detection from foot contact forces: touch-down and lift-off, not the clock.

A walking controller's clock says when a foot *should* land; the floor says when it *did*. On
the full body the swing foot of the NAO-class gait lands about 30 ms before its planned
touch-down (it is aimed below the floor, ``LoopSettings.touchdown_depth``, and the CoM lags),
and the lifting foot still carries 10-15 % of the weight at the planned lift-off. A behavior
that trusts the clock there (the emergency stop holding a "swing" foot in the air after it has
landed) fights the floor. :class:`GaitPhaseDetector` turns the normal force under each foot
into contact events with

- hysteresis: a foot touches down when its force rises above ``touch_down_fraction`` of the
  robot's weight, and lifts off when it falls below the lower ``lift_off_fraction``;
- debounce: the crossing must last ``touch_down_time`` (``lift_off_time``) s before it counts
  (the impact bounces: NAO's landing foot reads 0 N for one 10 ms sample in double support).

The event time is the first sample of the crossing that was confirmed. The reading
(:class:`FootForces`) is what force-sensing resistors or 6-axis ankle sensors give on a real
robot (the sum of the normal forces under a sole, N); the simulator's comes from its contacts
(:meth:`coexistence.plants.mujoco.framework_robot.FullBodyRobot.foot_forces`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from coexistence.errors import (
    LifecycleError,
    ParameterError,
    SensorInputError,
    require_non_negative,
    require_positive,
)
from coexistence.gait.footsteps import Side


@dataclass(frozen=True)
class FootForces:
    """Normal contact force under each sole (N, the floor pushing up: >= 0 in contact).

    Attributes:
        left: sum of the normal forces under the left sole (N).
        right: the same for the right sole (N).
    """

    left: float
    right: float

    def of(self, side: Side) -> float:
        """The force under the ``side`` sole (N)."""
        return self.left if side is Side.LEFT else self.right


class ContactEventKind(Enum):
    """A change of a foot's contact state."""

    TOUCH_DOWN = "touch_down"
    LIFT_OFF = "lift_off"


@dataclass(frozen=True)
class ContactEvent:
    """A confirmed touch-down or lift-off of the ``side`` foot; ``time`` (s) is the first
    sample of the crossing (``confirmed`` the sample at which the debounce confirmed it)."""

    side: Side
    kind: ContactEventKind
    time: float
    confirmed: float


@dataclass(frozen=True)
class GaitPhaseParameters:
    """Thresholds of the detector (module docstring), fractions of the robot's weight and s.

    Attributes:
        touch_down_fraction: a foot in the air touches down above this force / weight.
        lift_off_fraction: a foot on the ground lifts off below this force / weight
            (< ``touch_down_fraction``: the hysteresis band).
        touch_down_time: the force must stay above the touch-down threshold this long (s)
            (0: the first sample counts).
        lift_off_time: the force must stay below the lift-off threshold this long (s).
    """

    touch_down_fraction: float = 0.15
    lift_off_fraction: float = 0.05
    touch_down_time: float = 0.01
    lift_off_time: float = 0.02

    def __post_init__(self) -> None:
        require_positive("lift_off_fraction", self.lift_off_fraction)
        require_positive("touch_down_fraction", self.touch_down_fraction)
        if not self.lift_off_fraction < self.touch_down_fraction <= 1.0:
            raise ParameterError(
                "expected 0 < lift_off_fraction < touch_down_fraction <= 1 (the hysteresis "
                f"band), got lift_off_fraction = {self.lift_off_fraction}, "
                f"touch_down_fraction = {self.touch_down_fraction}"
            )
        require_non_negative("touch_down_time (s)", self.touch_down_time)
        require_non_negative("lift_off_time (s)", self.lift_off_time)
        if not (math.isfinite(self.touch_down_time) and math.isfinite(self.lift_off_time)):
            raise ParameterError("touch_down_time and lift_off_time must be finite")


@dataclass(frozen=True)
class FootContactState:
    """Which feet are on the ground at ``time`` (s) as detected, since when, and the events
    confirmed at this sample.

    Attributes:
        time: the sample's time (s).
        left, right: the foot is on the ground.
        left_since, right_since: time (s) of the event that set the state (-inf: initial).
        events: the events confirmed at this sample.
    """

    time: float
    left: bool
    right: bool
    left_since: float = -math.inf
    right_since: float = -math.inf
    events: tuple[ContactEvent, ...] = ()

    def on_ground(self, side: Side) -> bool:
        """The ``side`` foot is on the ground."""
        return self.left if side is Side.LEFT else self.right

    def since(self, side: Side) -> float:
        """When the ``side`` foot's state last changed (s; -inf: never)."""
        return self.left_since if side is Side.LEFT else self.right_since

    @property
    def down(self) -> frozenset[Side]:
        """The feet on the ground."""
        return frozenset(s for s, d in ((Side.LEFT, self.left), (Side.RIGHT, self.right)) if d)

    @property
    def double_support(self) -> bool:
        return self.left and self.right


@dataclass
class _Foot:
    """One foot's debounced state (internal)."""

    down: bool
    since: float
    crossing: float | None = None  # first sample of the pending crossing


class GaitPhaseDetector:
    """Touch-down and lift-off of both feet from :class:`FootForces` samples (module
    docstring). Mutable: one :meth:`update` per sample, times increasing.

    Args:
        parameters: thresholds and debounce times.
        weight: the robot's weight (N), > 0: the thresholds are fractions of it.
        initial: (left, right) on the ground before the first sample (default: standing).
    """

    def __init__(
        self,
        parameters: GaitPhaseParameters | None = None,
        *,
        weight: float,
        initial: tuple[bool, bool] = (True, True),
    ) -> None:
        require_positive("weight (N)", weight)
        if not math.isfinite(weight):
            raise ParameterError(f"weight must be finite, got {weight}")
        self.parameters = parameters or GaitPhaseParameters()
        self.weight = float(weight)
        self._feet = {
            Side.LEFT: _Foot(bool(initial[0]), -math.inf),
            Side.RIGHT: _Foot(bool(initial[1]), -math.inf),
        }
        self._time = -math.inf
        self._state = FootContactState(-math.inf, bool(initial[0]), bool(initial[1]))

    @property
    def state(self) -> FootContactState:
        """The state after the last :meth:`update` (the initial one before)."""
        return self._state

    def update(self, t: float, forces: FootForces) -> FootContactState:
        """Fold in the reading ``forces`` taken at time ``t`` (s, after the previous one).

        Raises:
            SensorInputError: a force is not finite (the state is left unchanged).
            LifecycleError: ``t`` is not after the previous sample's time.
        """
        if not (math.isfinite(forces.left) and math.isfinite(forces.right)):
            raise SensorInputError(
                f"foot forces must be finite (N), got left = {forces.left}, right = {forces.right}"
            )
        if not math.isfinite(t) or t <= self._time:
            raise LifecycleError(
                f"samples must come in increasing time: got t = {t} s after {self._time} s"
            )
        self._time = t
        p = self.parameters
        high = p.touch_down_fraction * self.weight
        low = p.lift_off_fraction * self.weight
        eps = 1e-9
        events = []
        for side, foot in self._feet.items():
            f = forces.of(side)
            crossing = f < low if foot.down else f > high
            if not crossing:
                foot.crossing = None
                continue
            if foot.crossing is None:
                foot.crossing = t
            hold = p.lift_off_time if foot.down else p.touch_down_time
            if t - foot.crossing >= hold - eps:
                kind = ContactEventKind.LIFT_OFF if foot.down else ContactEventKind.TOUCH_DOWN
                events.append(ContactEvent(side, kind, foot.crossing, t))
                foot.down = not foot.down
                foot.since = foot.crossing
                foot.crossing = None
        left, right = self._feet[Side.LEFT], self._feet[Side.RIGHT]
        self._state = FootContactState(
            t, left.down, right.down, left.since, right.since, tuple(events)
        )
        return self._state
