"""The manipulation task generator of the framework (thesis Fig. 4.5, sec. 4.5.2): hand targets
from the task, the velocity/force scaling (sec. 6.3), add contact (sec. 6.4) and stop action A3.

The reach to a contact point goes through a via point beside the surface, on the hand's side
(:func:`via_point`): from its rest beside the hip the hand can neither rise straight up nor go
straight at a table's front edge.

Sensing, before the supervisor's tick (:meth:`ManipulationTaskGenerator.sense`): a reachable
contact surface (f_cs) is present when some hand reaches a point of a known surface
(:func:`~coexistence.manipulation.add_contact.reachable_contact_point`, preferring the
direction the CoM moves in, else the robot's heading); the contact is established when the
:class:`~coexistence.manipulation.add_contact.ContactReach` holds it.

Command, after the tick (:meth:`ManipulationTaskGenerator.step`), in this order:

1. add contact requested, or a contact being held: the reach to the chosen point, then holding
   it; a held contact is kept until the risk of fall *without* it (the r_fall of the balance
   sample less the hand contacts, which :meth:`sense` receives) has stayed below
   ``release_risk`` for ``hold_time`` s (the behavior itself is released as soon as the
   contact is established, sec. 4.3.1; the balance keeps using the contact: the hand contact
   counts as support in the balance sample, which lowers r_fall itself) and the contact holds
   no load: its horizontal force (what the robot leans on) below ``release_load`` N (with
   the hand carrying part of a lean, the feet's ZMP margin recovers and the risk without the
   contact reads low although the contact is still needed); the hand then withdraws the way
   it came (up along the normal, to the via point, back to where it started) before the arm
   is left to its posture (dropping the target away from the rest whips a light arm);
2. stopping (A3, from manipulation): the hand holds its last target;
3. the manipulation task in the manipulation state: the hand goes once through the task's
   ``approach`` points (the way from its rest to the work, e.g. around a table's edge), then
   cyclically through its waypoints (pressing from the first waypoint on), at most
   ``scale * max_speed`` (:class:`~coexistence.manipulation.hand_motion.HandMotion`); pressing
   tasks add the force limiter's offset along the surface normal,
   pressing with at most ``scale * max_force`` (:class:`~coexistence.manipulation.
   force_limit.ForceLimiter`); ``scale`` is the supervisor's factor (1 outside d_scale, down to
   0 at d_stop: the hand stands still and presses no more);
4. otherwise no hand target (the arms return to their posture).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, require_non_negative
from coexistence.framework.body import ArmSensing, Hand, HandSetPoint
from coexistence.gait.lipm import LipState
from coexistence.manipulation.add_contact import (
    ContactReach,
    ContactReachParameters,
    KnownSurface,
    contact_surface,
    reachable_contact_point,
)
from coexistence.manipulation.force_limit import ForceLimiter, ForceLimitParameters
from coexistence.manipulation.hand_motion import HandMotion, HandMotionParameters
from coexistence.safety import (
    AddContactRequest,
    ContactSurface,
    RobotState,
    SupervisorOutput,
    TaskKind,
)

FloatArray = NDArray[np.float64]

UP = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class ManipulationTask:
    """A hand task: ``hand`` goes through ``approach`` (k, 3) once, then through
    ``waypoints`` (n, 3) (m, world) cyclically within ``motion``'s limits; with ``force`` it
    presses down (on a table top) under that limit."""

    hand: Hand
    waypoints: FloatArray
    motion: HandMotionParameters
    force: ForceLimitParameters | None = None
    approach: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))

    def __post_init__(self) -> None:
        w = np.array(self.waypoints, dtype=float)
        if w.ndim != 2 or w.shape[1] != 3 or len(w) < 2 or not np.isfinite(w).all():
            raise ParameterError(f"task waypoints must be finite, shape (n >= 2, 3), got {w!r}")
        w.setflags(write=False)
        object.__setattr__(self, "waypoints", w)
        a = np.array(self.approach, dtype=float).reshape(-1, 3)
        if not np.isfinite(a).all():
            raise ParameterError(f"task approach points must be finite, got {a!r}")
        a.setflags(write=False)
        object.__setattr__(self, "approach", a)


@dataclass(frozen=True)
class AddContactSettings:
    """Add contact: the known ``surfaces``, the ``hand`` to use (None: the one nearer the
    chosen point), the reach generator's parameters, and how long (s) a contact is held once
    r_fall is below ``release_risk``."""

    surfaces: tuple[KnownSurface, ...]
    hand: Hand | None = None
    reach: ContactReachParameters = field(default_factory=ContactReachParameters)
    hold_time: float = 2.0
    release_risk: float = 0.3
    release_load: float = 1.0

    def __post_init__(self) -> None:
        require_non_negative("hold_time (s)", self.hold_time)
        if not self.surfaces:
            raise ParameterError("add contact needs at least one known surface")


@dataclass(frozen=True)
class ContactInputs:
    """The add-contact inputs of the supervisor: ``f_cs``, the surface point and whether the
    contact is established."""

    f_cs: bool
    surface: ContactSurface | None
    established: bool


@dataclass
class _Contact:
    hand: Hand
    point: FloatArray
    normal: FloatArray
    reach: ContactReach | None = None
    calm_since: float | None = None
    via: FloatArray | None = None
    rest: FloatArray | None = None
    retreat: HandMotion | None = None


class ManipulationTaskGenerator:
    """The manipulation task generator (module docstring). Mutable."""

    def __init__(
        self, task: ManipulationTask | None = None, contact: AddContactSettings | None = None
    ) -> None:
        self.task = task
        self.contact_settings = contact
        self._motion: HandMotion | None = None
        self._approaching = False
        self._limiter: ForceLimiter | None = None
        self._last: HandSetPoint | None = None
        self._contact: _Contact | None = None
        self._r_fall = 0.0

    # ------------------------------------------------------------------ sensing
    def sense(self, t: float, arms: ArmSensing, r_fall: float, state: LipState) -> ContactInputs:
        """f_cs, the contact point and its state now (module docstring); ``r_fall`` is the risk
        without the hand contacts in place."""
        self._r_fall = r_fall
        held = self._contact
        if held is not None:
            established = held.reach is not None and held.reach.established
            surface = ContactSurface(
                (float(held.point[0]), float(held.point[1]), float(held.point[2])),
                (float(held.normal[0]), float(held.normal[1]), float(held.normal[2])),
            )
            return ContactInputs(True, surface, established)
        choice = self._choose(arms, state)
        if choice is None:
            return ContactInputs(False, None, False)
        _, point, _, surface_of = choice
        return ContactInputs(True, contact_surface(surface_of, point), False)

    def _choose(
        self, arms: ArmSensing, state: LipState
    ) -> tuple[Hand, FloatArray, FloatArray, KnownSurface] | None:
        """The reachable point closest to a shoulder (the preferred direction: the CoM
        velocity, else ahead of the CoM)."""
        settings = self.contact_settings
        if settings is None:
            return None
        v = np.asarray(state.com_velocity, dtype=float)
        direction = v / np.linalg.norm(v) if np.linalg.norm(v) > 0.01 else None
        best: tuple[float, Hand, FloatArray, FloatArray, KnownSurface] | None = None
        hands = (settings.hand,) if settings.hand is not None else tuple(Hand)
        for hand in hands:
            shoulder = arms.shoulder[hand]
            prefer = direction if direction is not None else _outward(arms, hand)
            for surface in settings.surfaces:
                point = reachable_contact_point(surface, shoulder, arms.reach, prefer)
                if point is None:
                    continue
                d = float(np.linalg.norm(point - shoulder))
                if best is None or d < best[0]:
                    normal = np.asarray(surface.rectangle.normal, dtype=float)
                    best = (d, hand, np.asarray(point, dtype=float), normal, surface)
        return None if best is None else best[1:]

    # ------------------------------------------------------------------ command
    def step(
        self, t: float, dt: float, out: SupervisorOutput, task: TaskKind, arms: ArmSensing
    ) -> tuple[HandSetPoint, ...]:
        """The hand targets of the period (module docstring)."""
        request = out.request(AddContactRequest)
        if request is not None or self._contact is not None:
            return self._add_contact(t, dt, request is not None, arms, out)
        if out.state is RobotState.STOPPING:
            return (self._last,) if self._last is not None else ()
        spec = self.task
        if (
            spec is None
            or out.state is not RobotState.MANIPULATION
            or task is not TaskKind.MANIPULATION
        ):
            self._motion, self._limiter, self._last = None, None, None
            return ()
        hand = spec.hand
        if self._motion is None:
            self._approaching = len(spec.approach) > 0
            path = spec.approach if self._approaching else spec.waypoints
            self._motion = HandMotion(path, spec.motion, cyclic=not self._approaching,
                                      start=arms.hand[hand])  # fmt: skip
            self._limiter = None
        scale = out.scale_factor
        target = np.array(self._motion.step(t, dt, scale).target)
        if self._approaching and self._motion.finished:
            self._approaching = False
            self._motion = HandMotion(spec.waypoints, spec.motion, cyclic=True, start=target)
        pressing = not self._approaching and self._motion.waypoint != 0
        if self._limiter is None and spec.force is not None and pressing:
            self._limiter = ForceLimiter(spec.force)  # over the surface: press from now on
        if self._limiter is not None:
            target += self._limiter.step(arms.force[hand], scale, dt) * UP
        self._last = HandSetPoint(hand, target)
        return (self._last,)

    def _add_contact(
        self, t: float, dt: float, requested: bool, arms: ArmSensing, out: SupervisorOutput
    ) -> tuple[HandSetPoint, ...]:
        settings = self.contact_settings
        if settings is None:
            return ()
        held = self._contact
        if held is None:
            choice = self._choose(arms, _at_rest_like(arms))
            if choice is None:
                return ()
            hand, point, normal, _ = choice
            held = self._contact = _Contact(hand, point, normal)
        if held.retreat is not None:
            target = np.array(held.retreat.step(t, dt).target)
            if held.retreat.finished:
                self._contact = None  # withdrawn: the arm returns to its posture
                return ()
            self._last = HandSetPoint(held.hand, target)
            return (self._last,)
        if held.reach is None:
            params = dataclasses.replace(settings.reach, hand_offset=arms.contact_offset)
            held.via = via_point(held.point, held.normal, arms, held.hand, params.approach_height)
            held.rest = arms.hand[held.hand].copy()
            held.reach = ContactReach(held.point, held.normal, arms.hand[held.hand], params,
                                      via=held.via[None, :])  # fmt: skip
        command = held.reach.step(t, dt, arms.force[held.hand])
        if not requested and held.reach.established:
            load = arms.load.get(held.hand, np.zeros(3))
            if self._r_fall < settings.release_risk and float(np.hypot(load[0], load[1])) < (
                settings.release_load
            ):
                held.calm_since = t if held.calm_since is None else held.calm_since
                if t - held.calm_since >= settings.hold_time and held.via is not None:
                    lift = command.target + settings.reach.approach_height * held.normal
                    held.retreat = HandMotion(
                        np.array([lift, held.via, held.rest if held.rest is not None else lift]),
                        settings.reach.approach, cyclic=False, start=command.target,
                    )  # fmt: skip
            else:
                held.calm_since = None
        self._last = HandSetPoint(held.hand, command.target)
        return (self._last,)


VIA_CLEARANCE = 0.06
"""The via point is this far outside the shoulder, on the hand's side (m)."""


def via_point(
    point: FloatArray, normal: FloatArray, arms: ArmSensing, hand: Hand, height: float
) -> FloatArray:
    """The via point (3,) (m, world) of a reach to ``point``: ``height`` above it along the
    surface ``normal`` plus the hand's offset, moved sideways (horizontally, away from the
    other shoulder) to :data:`VIA_CLEARANCE` outside the shoulder."""
    out = np.array([*_outward(arms, hand), 0.0])
    lateral = float((arms.shoulder[hand] - point) @ out) + VIA_CLEARANCE
    return point + (height + arms.contact_offset) * normal + max(0.0, lateral) * out


def _outward(arms: ArmSensing, hand: Hand) -> FloatArray:
    """Horizontal direction (2,) from the other shoulder to this one (m, world)."""
    other = Hand.RIGHT if hand is Hand.LEFT else Hand.LEFT
    d = (arms.shoulder[hand] - arms.shoulder[other])[:2]
    n = float(np.linalg.norm(d))
    return d / n if n > 1e-9 else np.array([1.0, 0.0])


def _at_rest_like(arms: ArmSensing) -> LipState:
    """A LIP state at rest at the shoulders' midpoint (for a choice without a CoM velocity)."""
    mid = 0.5 * (arms.shoulder[Hand.LEFT] + arms.shoulder[Hand.RIGHT])
    return LipState.at_rest(mid[:2])


__all__ = [
    "AddContactSettings",
    "ContactInputs",
    "ManipulationTask",
    "ManipulationTaskGenerator",
    "math",
]
