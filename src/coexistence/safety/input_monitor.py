"""Input fault detection: a faulty input is a stop trigger, never a crash.

Checked every tick, before any behavior is evaluated:

- the timestamp is finite and strictly increases, and no more than ``timeout`` s passed since
  the previous accepted sample (otherwise the supervisor was not run for that long);
- ``d_uo``, ``r_fall`` and ``l_battery`` are finite and in their physical range; a missing one
  (``None``) holds its last valid value for at most ``timeout`` s, then it is stale; one that
  was never received is missing;
- the optional quantities (``d_uo_rate``, speeds, stopping time and distance, the protective
  separation margin), when given, are finite and in range;
- the operator release names an operational state (idle, manipulation or locomotion), the task
  is a ``TaskKind`` and the contact chain a ``KinematicChain`` (or ``None``);
- every value has its type: a number (``int``, ``float`` or a NumPy scalar, never a ``bool``)
  for the numeric quantities, a ``bool`` for the flags ``f_cs``, ``f_uc``, ``f_evasion``,
  ``approach_predicted``, ``contact_established``, ``footsteps_adapted``, a tuple of
  ``UnexpectedObject`` with a finite distance, position and velocity for ``objects``, a
  ``ContactSurface`` or ``None`` for ``contact_surface``. A string, list, dict or other object
  is ``WRONG_TYPE``; a flag that is ``None`` is ``MISSING`` (a flag is never read as "false"
  when it is absent).

Each violation is reported as an :class:`InputFault`; the supervisor latches a stop with
:attr:`~coexistence.safety.states.StopEvent.INPUT_FAULT` and logs the faults. A faulty value is
replaced by the last valid one (or, if none was ever received, ``d_uo = 0`` -- an object is
assumed inside the proximal area --, ``r_fall = 0``, ``l_battery = 1``; the latched fault stop
keeps the robot stopped regardless). A sample with a bad timestamp is discarded entirely.
:func:`sanitized` gives the sample the supervisor reads on a faulty tick: every faulty field
replaced by its neutral value (flags false, ``f_evasion`` true, no task, no release, no objects).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, replace
from enum import Enum
from typing import Any

import numpy as np

from coexistence.errors import require_positive
from coexistence.safety.distance_rate import DistanceRateEstimator
from coexistence.safety.inputs import (
    ContactSurface,
    KinematicChain,
    SafetyInputs,
    TaskKind,
    UnexpectedObject,
)
from coexistence.safety.states import OPERATIONAL_STATES, RobotState


class InputChannel(Enum):
    """The monitored quantities of :class:`~coexistence.safety.inputs.SafetyInputs`."""

    TIMESTAMP = "timestamp"
    D_UO = "d_uo"
    D_UO_RATE = "d_uo_rate"
    R_FALL = "r_fall"
    L_BATTERY = "l_battery"
    ROBOT_SPEED = "robot_speed"
    HUMAN_SPEED = "human_speed"
    STOPPING_TIME = "stopping_time"
    STOPPING_DISTANCE = "stopping_distance"
    SEPARATION_MARGIN = "separation_margin"
    OPERATOR_RELEASE = "operator_release"
    TASK = "task"
    CONTACT_CHAIN = "contact_chain"
    F_CS = "f_cs"
    F_UC = "f_uc"
    F_EVASION = "f_evasion"
    APPROACH_PREDICTED = "approach_predicted"
    CONTACT_ESTABLISHED = "contact_established"
    FOOTSTEPS_ADAPTED = "footsteps_adapted"
    OBJECTS = "objects"
    CONTACT_SURFACE = "contact_surface"


class FaultKind(Enum):
    """What is wrong with an input."""

    NOT_FINITE = "not finite"
    OUT_OF_RANGE = "out of range"
    MISSING = "missing"
    STALE = "stale"
    TIME_NOT_INCREASING = "timestamp not increasing"
    INVALID_COMMAND = "invalid command"
    WRONG_TYPE = "wrong type"


@dataclass(frozen=True, slots=True)
class InputFault:
    """One detected input fault.

    Attributes:
        channel: the faulty quantity.
        kind: what is wrong with it.
        value: the offending value as received (``None`` if missing), for the log.
        expected: what was expected, e.g. ``"in [0, 1]"``.
    """

    channel: InputChannel
    kind: FaultKind
    value: object
    expected: str

    def describe(self) -> str:
        """One-line description for the event log."""
        return (
            f"{self.channel.value} {self.kind.value}: got {self.value!r}, expected {self.expected}"
        )


@dataclass(frozen=True, slots=True)
class InputLimits:
    """Physical ranges of the inputs; a value outside is a fault.

    Attributes:
        d_uo_max: sensing range, m (report it when no object is detected).
        d_uo_rate_max: bound on ``|d_uo_rate|``, m/s.
        speed_max: bound on the robot and human speeds, m/s.
        stopping_time_max: bound on the stopping time, s.
        stopping_distance_max: bound on the stopping distance, m.
        timeout: a held input older than this, or a gap between samples longer than this, is
            stale, s.
    """

    d_uo_max: float = 100.0
    d_uo_rate_max: float = 20.0
    speed_max: float = 10.0
    stopping_time_max: float = 10.0
    stopping_distance_max: float = 10.0
    timeout: float = 0.1

    def __post_init__(self) -> None:
        for name in (
            "d_uo_max",
            "d_uo_rate_max",
            "speed_max",
            "stopping_time_max",
            "stopping_distance_max",
            "timeout",
        ):
            require_positive(f"input limit {name}", getattr(self, name))


_UNIT = "in [0, 1]"


class InputMonitor:
    """Checks each :class:`SafetyInputs` and holds the last valid values.

    After :meth:`check`, the attributes ``d_uo`` (m), ``d_uo_rate`` (m/s or ``None`` if
    unknown), ``r_fall``, ``l_battery`` hold the values the supervisor must use this tick.

    Args:
        limits: physical ranges and the staleness timeout.
        rate_window: interval of the ``d_uo_rate`` estimate, s.
    """

    __slots__ = (
        "_bounds",
        "_d_max",
        "_last_d_uo_t",
        "_last_l_battery_t",
        "_last_r_fall_t",
        "_last_t",
        "_limits",
        "_rate",
        "_rate_max",
        "_timeout",
        "d_uo",
        "d_uo_rate",
        "l_battery",
        "r_fall",
        "time",
    )

    def __init__(self, limits: InputLimits | None = None, *, rate_window: float = 0.1) -> None:
        self._limits = limits if limits is not None else InputLimits()
        self._timeout = self._limits.timeout
        self._d_max = self._limits.d_uo_max
        self._rate_max = self._limits.d_uo_rate_max
        self._rate = DistanceRateEstimator(rate_window)
        lim = self._limits
        self._bounds = {  # (lowest, highest) accepted value of each optional quantity
            InputChannel.ROBOT_SPEED: (0.0, lim.speed_max),
            InputChannel.HUMAN_SPEED: (0.0, lim.speed_max),
            InputChannel.STOPPING_TIME: (0.0, lim.stopping_time_max),
            InputChannel.STOPPING_DISTANCE: (0.0, lim.stopping_distance_max),
            InputChannel.SEPARATION_MARGIN: (-lim.d_uo_max, lim.d_uo_max),  # signed, m
        }
        self._last_t: float | None = None
        self._last_d_uo_t: float | None = None
        self._last_r_fall_t: float | None = None
        self._last_l_battery_t: float | None = None
        self.d_uo = 0.0
        self.d_uo_rate: float | None = None
        self.r_fall = 0.0
        self.l_battery = 1.0
        self.time = 0.0
        self.reset()

    @property
    def last_timestamp(self) -> float | None:
        """Timestamp of the last accepted sample, s (``None`` before the first)."""
        return self._last_t

    def reset(self, last_timestamp: float | None = None) -> None:
        """Forget every held value and the history; optionally set the last sample time, s.

        After a reset every required input is missing until received again.
        """
        self._rate.reset()
        self._last_t = last_timestamp
        self._last_d_uo_t = self._last_r_fall_t = self._last_l_battery_t = None
        self.d_uo = 0.0
        self.d_uo_rate = None
        self.r_fall = 0.0
        self.l_battery = 1.0
        self.time = 0.0 if last_timestamp is None else last_timestamp

    def check(self, x: SafetyInputs) -> tuple[InputFault, ...]:
        """Check one sample, update the held values, return the faults found (often ``()``)."""
        faults: list[InputFault] | None = None
        stamp: float | None = x.timestamp
        last_t = self._last_t
        timeout = self._timeout
        if stamp.__class__ is not float:
            stamp = _real(stamp)
            if stamp is None:
                return (
                    InputFault(
                        InputChannel.TIMESTAMP, FaultKind.WRONG_TYPE, x.timestamp, "a number, s"
                    ),
                )
        t: float = stamp
        if not math.isfinite(t):
            return (InputFault(InputChannel.TIMESTAMP, FaultKind.NOT_FINITE, t, "a finite time"),)
        if last_t is not None:
            if t <= last_t:
                return (
                    InputFault(
                        InputChannel.TIMESTAMP,
                        FaultKind.TIME_NOT_INCREASING,
                        t,
                        f"> {last_t!r} (previous sample)",
                    ),
                )
            if t - last_t > timeout:
                faults = [
                    InputFault(
                        InputChannel.TIMESTAMP,
                        FaultKind.STALE,
                        t,
                        f"a sample within {timeout} s of the previous one at {last_t!r}",
                    )
                ]
                self._rate.reset()
        self._last_t = t
        self.time = t

        # d_uo and its rate.
        d = x.d_uo
        estimated: float | None = None
        if d is not None and d.__class__ is not float:
            d = _real(d)
            if d is None:
                faults = _append(faults, _type_fault(InputChannel.D_UO, x.d_uo, "a number, m"))
        if d is None:
            if x.d_uo is None:
                fault = self._held(InputChannel.D_UO, self._last_d_uo_t, t)
                if fault is not None:
                    faults = _append(faults, fault)
        elif not math.isfinite(d):
            faults = _append(
                faults, InputFault(InputChannel.D_UO, FaultKind.NOT_FINITE, d, "finite")
            )
        elif d < 0.0 or d > self._d_max:
            faults = _append(
                faults,
                InputFault(InputChannel.D_UO, FaultKind.OUT_OF_RANGE, d, f"in [0, {self._d_max}]"),
            )
        else:
            self.d_uo = d
            self._last_d_uo_t = t
            estimated = self._rate.update(t, d)
        rate = x.d_uo_rate
        if rate is not None and rate.__class__ is not float:
            rate = _real(rate)
            if rate is None:
                faults = _append(
                    faults, _type_fault(InputChannel.D_UO_RATE, x.d_uo_rate, "a number, m/s")
                )
        if rate is None:
            self.d_uo_rate = estimated
        elif not math.isfinite(rate) or abs(rate) > self._rate_max:
            faults = _append(
                faults,
                InputFault(
                    InputChannel.D_UO_RATE,
                    FaultKind.NOT_FINITE if not math.isfinite(rate) else FaultKind.OUT_OF_RANGE,
                    rate,
                    f"finite, |rate| <= {self._rate_max}",
                ),
            )
            self.d_uo_rate = estimated
        else:
            self.d_uo_rate = rate

        # r_fall and l_battery, both dimensionless in [0, 1].
        r = x.r_fall
        if r is not None and r.__class__ is not float:
            r = _real(r)
            if r is None:
                faults = _append(faults, _type_fault(InputChannel.R_FALL, x.r_fall, "a number"))
        if r is None:
            if x.r_fall is None:
                fault = self._held(InputChannel.R_FALL, self._last_r_fall_t, t)
                if fault is not None:
                    faults = _append(faults, fault)
        elif not (0.0 <= r <= 1.0):
            faults = _append(faults, _unit_fault(InputChannel.R_FALL, r))
        else:
            self.r_fall = r
            self._last_r_fall_t = t
        b = x.l_battery
        if b is not None and b.__class__ is not float:
            b = _real(b)
            if b is None:
                faults = _append(
                    faults, _type_fault(InputChannel.L_BATTERY, x.l_battery, "a number")
                )
        if b is None:
            if x.l_battery is None:
                fault = self._held(InputChannel.L_BATTERY, self._last_l_battery_t, t)
                if fault is not None:
                    faults = _append(faults, fault)
        elif not (0.0 <= b <= 1.0):
            faults = _append(faults, _unit_fault(InputChannel.L_BATTERY, b))
        else:
            self.l_battery = b
            self._last_l_battery_t = t

        # Optional quantities.
        if x.robot_speed is not None or x.human_speed is not None:
            faults = self._check_optional(faults, InputChannel.ROBOT_SPEED, x.robot_speed)
            faults = self._check_optional(faults, InputChannel.HUMAN_SPEED, x.human_speed)
        if x.stopping_time is not None or x.stopping_distance is not None:
            faults = self._check_optional(faults, InputChannel.STOPPING_TIME, x.stopping_time)
            faults = self._check_optional(
                faults, InputChannel.STOPPING_DISTANCE, x.stopping_distance
            )

        faults = self._check_optional(faults, InputChannel.SEPARATION_MARGIN, x.separation_margin)

        # The flags: a bool each, never absent.
        if not (
            x.f_uc.__class__ is bool
            and x.f_cs.__class__ is bool
            and x.f_evasion.__class__ is bool
            and x.approach_predicted.__class__ is bool
            and x.contact_established.__class__ is bool
            and x.footsteps_adapted.__class__ is bool
        ):
            faults = _check_flags(faults, x)

        # Commands and structured values.
        release = x.operator_release
        if release is not None and (
            release.__class__ is not RobotState or release not in OPERATIONAL_STATES
        ):
            faults = _append(
                faults,
                InputFault(
                    InputChannel.OPERATOR_RELEASE,
                    FaultKind.INVALID_COMMAND,
                    release,
                    "one of idle, manipulation, locomotion",
                ),
            )
        if x.task.__class__ is not TaskKind:
            faults = _append(
                faults,
                InputFault(InputChannel.TASK, FaultKind.INVALID_COMMAND, x.task, "a TaskKind"),
            )
        chain = x.contact_chain
        if chain is not None and chain.__class__ is not KinematicChain:
            faults = _append(
                faults,
                InputFault(
                    InputChannel.CONTACT_CHAIN, FaultKind.INVALID_COMMAND, chain, "a KinematicChain"
                ),
            )
        objects = x.objects
        if objects:
            if objects.__class__ is not tuple or not all(map(_valid_object, objects)):
                faults = _append(
                    faults,
                    _type_fault(
                        InputChannel.OBJECTS,
                        objects,
                        "a tuple of UnexpectedObject with finite distances, positions "
                        "and velocities",
                    ),
                )
        elif objects.__class__ is not tuple:
            faults = _append(faults, _type_fault(InputChannel.OBJECTS, objects, "a tuple"))
        surface = x.contact_surface
        if surface is not None and surface.__class__ is not ContactSurface:
            faults = _append(
                faults,
                _type_fault(InputChannel.CONTACT_SURFACE, surface, "a ContactSurface or None"),
            )
        return () if faults is None else tuple(faults)

    def _held(self, channel: InputChannel, last: float | None, t: float) -> InputFault | None:
        if last is None:
            return InputFault(channel, FaultKind.MISSING, None, "a value (none received yet)")
        if t - last > self._timeout:
            return InputFault(
                channel, FaultKind.STALE, None, f"a value newer than {self._timeout} s"
            )
        return None

    def _check_optional(
        self, faults: list[InputFault] | None, channel: InputChannel, value: float | None
    ) -> list[InputFault] | None:
        if value is None:
            return faults
        if value.__class__ is not float:
            number = _real(value)
            if number is None:
                return _append(faults, _type_fault(channel, value, "a number or None"))
            value = number
        low, high = self._bounds[channel]
        if not math.isfinite(value):
            return _append(faults, InputFault(channel, FaultKind.NOT_FINITE, value, "finite"))
        if value < low or value > high:
            return _append(
                faults,
                InputFault(channel, FaultKind.OUT_OF_RANGE, value, f"in [{low:g}, {high}]"),
            )
        return faults


def _append(faults: list[InputFault] | None, fault: InputFault) -> list[InputFault]:
    if faults is None:
        return [fault]
    faults.append(fault)
    return faults


def _unit_fault(channel: InputChannel, value: float) -> InputFault:
    kind = FaultKind.NOT_FINITE if not math.isfinite(value) else FaultKind.OUT_OF_RANGE
    return InputFault(channel, kind, value, f"finite, {_UNIT}")


def _real(value: object) -> float | None:
    """``value`` as a float if it is a real number (not a bool), else ``None``."""
    if value.__class__ is bool or value.__class__ is np.bool_:
        return None
    if isinstance(value, numbers.Real):
        return float(value)
    return None


def _check_flags(faults: list[InputFault] | None, x: SafetyInputs) -> list[InputFault] | None:
    for channel, value in (
        (InputChannel.F_UC, x.f_uc),
        (InputChannel.F_CS, x.f_cs),
        (InputChannel.F_EVASION, x.f_evasion),
        (InputChannel.APPROACH_PREDICTED, x.approach_predicted),
        (InputChannel.CONTACT_ESTABLISHED, x.contact_established),
        (InputChannel.FOOTSTEPS_ADAPTED, x.footsteps_adapted),
    ):
        if value.__class__ is not bool and value.__class__ is not np.bool_:
            faults = _append(
                faults,
                InputFault(channel, FaultKind.MISSING, None, "a bool")
                if value is None
                else _type_fault(channel, value, "a bool"),
            )
    return faults


def _type_fault(channel: InputChannel, value: object, expected: str) -> InputFault:
    return InputFault(channel, FaultKind.WRONG_TYPE, value, expected)


def _valid_object(obj: object) -> bool:
    if obj.__class__ is not UnexpectedObject:
        return False
    distance: float | None = obj.distance
    if distance.__class__ is not float:
        distance = _real(distance)
    return (
        distance is not None
        and math.isfinite(distance)
        and obj.static.__class__ is bool
        and _finite_vector(obj.position)
        and _finite_vector(obj.velocity)
    )


def _finite_vector(value: object) -> bool:
    """A 3-vector (tuple or array) of finite real numbers: an object's position or velocity."""
    if not isinstance(value, tuple | np.ndarray) or len(value) != 3:
        return False
    for v in value:
        r = v if v.__class__ is float else _real(v)
        if r is None or not math.isfinite(r):
            return False
    return True


#: The neutral value of each field a fault may make unusable (see :func:`sanitized`).
_NEUTRAL: dict[InputChannel, tuple[str, object]] = {
    InputChannel.D_UO_RATE: ("d_uo_rate", None),
    InputChannel.ROBOT_SPEED: ("robot_speed", None),
    InputChannel.HUMAN_SPEED: ("human_speed", None),
    InputChannel.STOPPING_TIME: ("stopping_time", None),
    InputChannel.STOPPING_DISTANCE: ("stopping_distance", None),
    InputChannel.SEPARATION_MARGIN: ("separation_margin", None),
    InputChannel.OPERATOR_RELEASE: ("operator_release", None),
    InputChannel.TASK: ("task", TaskKind.NONE),
    InputChannel.CONTACT_CHAIN: ("contact_chain", None),
    InputChannel.F_CS: ("f_cs", False),
    InputChannel.F_UC: ("f_uc", False),
    InputChannel.F_EVASION: ("f_evasion", True),
    InputChannel.APPROACH_PREDICTED: ("approach_predicted", False),
    InputChannel.CONTACT_ESTABLISHED: ("contact_established", False),
    InputChannel.FOOTSTEPS_ADAPTED: ("footsteps_adapted", False),
    InputChannel.OBJECTS: ("objects", ()),
    InputChannel.CONTACT_SURFACE: ("contact_surface", None),
}
_DISCARDED = (FaultKind.NOT_FINITE, FaultKind.TIME_NOT_INCREASING, FaultKind.WRONG_TYPE)


def sanitized(x: SafetyInputs, faults: tuple[InputFault, ...], time: float) -> SafetyInputs:
    """The sample the supervisor reads on a tick with ``faults``: ``x`` with every faulty field
    set to its neutral value (flags false, ``f_evasion`` true, task none, no release, no chain,
    no objects, optional quantities unknown), or entirely neutral, at ``time`` (s), when the
    sample was discarded for its timestamp. ``d_uo``, ``r_fall`` and ``l_battery`` are read
    from the monitor's held values, never from here."""
    if faults[0].channel is InputChannel.TIMESTAMP and faults[0].kind in _DISCARDED:
        return SafetyInputs(timestamp=time, d_uo=None, r_fall=None, l_battery=None)
    changes: dict[str, Any] = {}
    for fault in faults:
        neutral = _NEUTRAL.get(fault.channel)
        if neutral is not None:
            changes[neutral[0]] = neutral[1]
    return replace(x, **changes) if changes else x
