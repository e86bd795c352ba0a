"""Typed requests from the supervisor to the task generators (thesis sec. 4.5, Fig. 4.5).

Each active behavior emits one request per tick to the generator that realises it: head
(visual tracking), manipulation (scaling, add contact, stop A1-A3), locomotion (evasion,
footstep adaptation, scaling, stop A4); safe fall goes to its own controller (sec. 4.5).
"""

from __future__ import annotations

from dataclasses import dataclass

from coexistence.safety.inputs import ContactSurface, KinematicChain, UnexpectedObject
from coexistence.safety.states import StopAction, StopEvent


@dataclass(frozen=True, slots=True)
class HeadTarget:
    """Visual tracking: point the gaze at the closest unexpected object.

    Attributes:
        distance: its distance ``d_uo``, m.
        position: its closest point, m, world frame (``None`` if no track is available).
    """

    distance: float
    position: tuple[float, float, float] | None


@dataclass(frozen=True, slots=True)
class ScaleRequest:
    """Velocity/force scaling: multiply the reference velocities/forces by ``factor``.

    ``factor`` is dimensionless in [scale_floor, 1]; the law is in
    :func:`coexistence.safety.supervisor.scale_factor`.
    """

    factor: float


@dataclass(frozen=True, slots=True)
class StopRequest:
    """Emergency stop: perform ``action`` (A1-A4).

    Attributes:
        action: the stop action of sec. 4.3.1.
        events: the latched events that triggered the stop.
        compliant_chain: for A2, the upper-body chain whose joint stiffness must be lowered;
            ``None`` means hold the current pose.
    """

    action: StopAction
    events: frozenset[StopEvent]
    compliant_chain: KinematicChain | None = None


@dataclass(frozen=True, slots=True)
class EvasionRequest:
    """Evasion: plan and execute an evasive maneuver away from ``obstacle``.

    Attributes:
        distance: ``d_uo``, m.
        obstacle: the track of the approaching object (``None`` if not tracked).
    """

    distance: float
    obstacle: UnexpectedObject | None


@dataclass(frozen=True, slots=True)
class FootstepAdaptationRequest:
    """Footstep adaptation: add ``obstacles`` (closer than ``d_footstep``) to the map, replan."""

    obstacles: tuple[UnexpectedObject, ...]


@dataclass(frozen=True, slots=True)
class AddContactRequest:
    """Add contact: establish an additional support contact on ``surface`` (if known)."""

    surface: ContactSurface | None


@dataclass(frozen=True, slots=True)
class SafeFallRequest:
    """Safe fall: hand control to the fall controller (minimise damage; sec. 4.3.1)."""


Request = (
    HeadTarget
    | ScaleRequest
    | StopRequest
    | EvasionRequest
    | FootstepAdaptationRequest
    | AddContactRequest
    | SafeFallRequest
)
