"""Scripted input streams for the safety supervisor, and the timeline they produce.

A :class:`SupervisorScript` describes the supervisor inputs over time as piecewise-constant
levels: an initial value for every input channel, then :class:`ScriptEvent` s that change some
channels from a given time on. The operator release is a momentary command: it is applied at
the first tick at or after its event time only. The script is built from a plain mapping (e.g.
parsed from TOML) by :meth:`SupervisorScript.from_mapping`, which validates every key.

TOML schema (every table but ``[script]`` optional; units: m, s, m/s)::

    [script]
    name = "fig_4_2"              # str
    description = "..."           # str, optional
    dt = 0.01                     # tick period, s (> 0)
    duration = 30.0               # s (> 0); ticks at t = k dt, k = 0 .. round(duration / dt)

    [thresholds]                  # any field of Thresholds (d_stop, d_evasion, d_footstep,
                                  # d_track, d_scale, r_fall_low, r_fall_high, l_battery_low)
    [limits]                      # any field of InputLimits (d_uo_max, ..., timeout)
    [supervisor]                  # rate_window, standstill_timeout, standstill_speed, scale_floor
    [separation]                  # present = ISO/TS 15066 mode; any field of SeparationParameters

    [initial]                     # channel levels at t = 0 (see CHANNELS below)
    d_uo = 5.0

    [[events]]                    # in increasing time
    time = 1.0                    # s (>= 0)
    note = "human approaches"     # str, optional
    d_uo = 1.2                    # any channel: new level from `time` on
    operator_release = "idle"     # momentary: idle | manipulation | locomotion

Channels: ``d_uo``, ``r_fall``, ``l_battery`` (float, or ``"missing"``; TOML ``nan``/``inf``
allowed to exercise the input monitor); ``d_uo_rate``, ``robot_speed``, ``human_speed``,
``stopping_time``, ``stopping_distance``, ``separation_margin`` (float or ``"missing"`` = not
given); ``f_cs``,
``f_uc``, ``f_evasion``, ``contact_established``, ``footsteps_adapted`` (bool);
``contact_chain`` (a :class:`KinematicChain` value or ``"none"``); ``task`` (a
:class:`TaskKind` value); ``object_position`` ([x, y, z] of the closest object, or ``"none"``);
``clock_offset`` (s added to every later timestamp: negative to make time go backwards,
positive to leave a gap).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any

from coexistence.errors import CoexistenceError, ScenarioError
from coexistence.safety.config import SupervisorConfig
from coexistence.safety.events import EventKind, SupervisorEvent
from coexistence.safety.input_monitor import InputLimits
from coexistence.safety.inputs import (
    KinematicChain,
    SafetyInputs,
    TaskKind,
    UnexpectedObject,
)
from coexistence.safety.separation import SeparationParameters
from coexistence.safety.states import OPERATIONAL_STATES, Behavior, RobotState
from coexistence.safety.supervisor import SafetySupervisor
from coexistence.safety.thresholds import Thresholds

_MISSING = "missing"
_NONE = "none"
_EPS = 1e-9


@dataclass(frozen=True, slots=True)
class InputLevels:
    """The level of every scripted input channel over one segment (see module docstring)."""

    d_uo: float | None = 10.0
    r_fall: float | None = 0.0
    l_battery: float | None = 1.0
    f_cs: bool = False
    f_uc: bool = False
    contact_chain: KinematicChain | None = None
    task: TaskKind = TaskKind.NONE
    f_evasion: bool = True
    d_uo_rate: float | None = None
    contact_established: bool = False
    footsteps_adapted: bool = False
    robot_speed: float | None = None
    human_speed: float | None = None
    stopping_time: float | None = None
    stopping_distance: float | None = None
    separation_margin: float | None = None
    object_position: tuple[float, float, float] | None = None
    clock_offset: float = 0.0

    def inputs(self, t: float, release: RobotState | None) -> SafetyInputs:
        """The :class:`SafetyInputs` at script time ``t`` (s) with this level."""
        objects: tuple[UnexpectedObject, ...] = ()
        if self.object_position is not None and self.d_uo is not None:
            objects = (UnexpectedObject(self.d_uo, self.object_position),)
        return SafetyInputs(
            timestamp=t + self.clock_offset,
            d_uo=self.d_uo,
            r_fall=self.r_fall,
            l_battery=self.l_battery,
            f_cs=self.f_cs,
            f_uc=self.f_uc,
            contact_chain=self.contact_chain,
            task=self.task,
            operator_release=release,
            f_evasion=self.f_evasion,
            d_uo_rate=self.d_uo_rate,
            contact_established=self.contact_established,
            footsteps_adapted=self.footsteps_adapted,
            objects=objects,
            robot_speed=self.robot_speed,
            human_speed=self.human_speed,
            stopping_time=self.stopping_time,
            stopping_distance=self.stopping_distance,
            separation_margin=self.separation_margin,
        )


@dataclass(frozen=True, slots=True)
class ScriptEvent:
    """From ``time`` (s) on the inputs have ``levels``; ``operator_release`` is momentary."""

    time: float
    levels: InputLevels
    operator_release: RobotState | None = None
    note: str = ""


@dataclass(frozen=True, slots=True)
class SupervisorScript:
    """A scripted input stream (validated by :meth:`from_mapping`).

    Attributes:
        name: identifier of the script.
        dt: tick period, s.
        duration: scripted time span, s.
        config: the supervisor configuration the script runs with.
        initial: the levels at ``t = 0``.
        events: level changes in non-decreasing time.
        description: free text.
    """

    name: str
    dt: float
    duration: float
    config: SupervisorConfig = field(default_factory=SupervisorConfig)
    initial: InputLevels = field(default_factory=InputLevels)
    events: tuple[ScriptEvent, ...] = ()
    description: str = ""

    @property
    def tick_count(self) -> int:
        """Number of ticks: ``round(duration / dt) + 1``."""
        return round(self.duration / self.dt) + 1

    def inputs(self) -> Iterator[SafetyInputs]:
        """The input samples tick by tick, at ``t = k dt``."""
        levels = self.initial
        pending = list(self.events)
        index = 0
        for k in range(self.tick_count):
            t = k * self.dt
            release = None
            while index < len(pending) and pending[index].time <= t + _EPS:
                event = pending[index]
                levels = event.levels
                if event.operator_release is not None:
                    release = event.operator_release
                index += 1
            yield levels.inputs(t, release)

    @classmethod
    def from_mapping(
        cls, mapping: Mapping[str, Any], source: str = "<mapping>"
    ) -> SupervisorScript:
        """Build a script from a plain mapping (a parsed TOML file).

        Args:
            mapping: the parsed document.
            source: the file name, for error messages.

        Raises:
            ScenarioError: a key is unknown, a value has the wrong type or is out of range;
                the message names the file, the key and what was expected.
        """
        return _Parser(source).script(mapping)


@dataclass(frozen=True, slots=True)
class TimelineSample:
    """The supervisor at one tick."""

    time: float
    state: RobotState
    behaviors: frozenset[Behavior]
    d_uo: float | None
    d_stop: float
    scale_factor: float


@dataclass(frozen=True, slots=True)
class Timeline:
    """What a script run produced: one sample per tick and the event log.

    Attributes:
        name: the script name.
        thresholds: the thresholds used.
        samples: one per tick.
        events: the supervisor event log of the run.
    """

    name: str
    thresholds: Thresholds
    samples: tuple[TimelineSample, ...]
    events: tuple[SupervisorEvent, ...]

    def transitions(self) -> tuple[tuple[RobotState, RobotState, Behavior | None], ...]:
        """(from, to, behavior) of every state change, in order (behavior ``None``: task)."""
        return tuple(
            (e.from_state, e.to_state, e.behavior)
            for e in self.events
            if e.kind is EventKind.STATE_CHANGED
        )

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable view (non-finite numbers become ``None``)."""
        th = self.thresholds
        return {
            "name": self.name,
            "thresholds": {f.name: getattr(th, f.name) for f in fields(th)},
            "time": [s.time for s in self.samples],
            "state": [s.state.value for s in self.samples],
            "behaviors": [sorted(b.value for b in s.behaviors) for s in self.samples],
            "d_uo": [_json_float(s.d_uo) for s in self.samples],
            "d_stop": [s.d_stop for s in self.samples],
            "scale_factor": [s.scale_factor for s in self.samples],
            "events": [
                {
                    "time": e.time,
                    "kind": e.kind.value,
                    "from": e.from_state.value,
                    "to": e.to_state.value,
                    "behavior": e.behavior.value if e.behavior is not None else None,
                    "cause": e.cause.value,
                    "stop_events": sorted(s.value for s in e.stop_events),
                    "stop_action": e.stop_action.value if e.stop_action is not None else None,
                    "faults": [f.describe() for f in e.faults],
                    "text": e.describe(),
                }
                for e in self.events
            ],
        }


def run_script(script: SupervisorScript, supervisor: SafetySupervisor | None = None) -> Timeline:
    """Run ``script`` through ``supervisor`` (a new one on ``script.config`` if ``None``)."""
    sup = supervisor if supervisor is not None else SafetySupervisor(script.config)
    first_event = len(sup.event_log)
    samples = []
    for x in script.inputs():
        out = sup.tick(x)
        samples.append(
            TimelineSample(out.time, out.state, out.behaviors, x.d_uo, out.d_stop, out.scale_factor)
        )
    return Timeline(
        name=script.name,
        thresholds=sup.config.thresholds,
        samples=tuple(samples),
        events=sup.event_log[first_event:],
    )


def _json_float(value: float | None) -> float | None:
    if value is None or not math.isfinite(value):
        return None
    return value


# ------------------------------------------------------------------------------- parsing
_SCRIPT_KEYS = ("name", "description", "dt", "duration")
_TOP_KEYS = ("script", "thresholds", "limits", "supervisor", "separation", "initial", "events")
_SUPERVISOR_KEYS = ("rate_window", "standstill_timeout", "standstill_speed", "scale_floor")
_REQUIRED_FLOATS = ("d_uo", "r_fall", "l_battery")
_OPTIONAL_FLOATS = (
    "d_uo_rate",
    "robot_speed",
    "human_speed",
    "stopping_time",
    "stopping_distance",
    "separation_margin",
)
_BOOLS = ("f_cs", "f_uc", "f_evasion", "contact_established", "footsteps_adapted")
_CHANNELS = (
    *_REQUIRED_FLOATS,
    *_OPTIONAL_FLOATS,
    *_BOOLS,
    "contact_chain",
    "task",
    "object_position",
    "clock_offset",
)
_EVENT_KEYS = ("time", "note", "operator_release", *_CHANNELS)


class _Parser:
    def __init__(self, source: str) -> None:
        self.source = source

    def error(self, key: str, message: str) -> ScenarioError:
        return ScenarioError(self.source, key, message)

    def table(self, value: object, key: str, allowed: Sequence[str]) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.error(key, f"expected a table, got {type(value).__name__}")
        for name in value:
            if name not in allowed:
                where = f"{key}.{name}" if key else str(name)
                raise self.error(
                    where, f"unknown key {name!r}; expected one of: {', '.join(allowed)}"
                )
        return value

    def number(self, value: object, key: str, *, positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(key, f"expected a number, got {value!r}")
        number = float(value)
        if positive and not (math.isfinite(number) and number > 0.0):
            raise self.error(key, f"expected a finite number > 0, got {value!r}")
        return number

    def script(self, mapping: Mapping[str, Any]) -> SupervisorScript:
        top = self.table(mapping, "", _TOP_KEYS)
        if "script" not in top:
            raise self.error("script", "missing table; expected name, dt and duration")
        head = self.table(top["script"], "script", _SCRIPT_KEYS)
        for required in ("name", "dt", "duration"):
            if required not in head:
                raise self.error(f"script.{required}", "missing key")
        name = head["name"]
        if not isinstance(name, str) or not name:
            raise self.error("script.name", f"expected a non-empty string, got {name!r}")
        description = head.get("description", "")
        if not isinstance(description, str):
            raise self.error("script.description", f"expected a string, got {description!r}")
        dt = self.number(head["dt"], "script.dt", positive=True)
        duration = self.number(head["duration"], "script.duration", positive=True)
        config = self.config(top)
        initial = self.levels(top.get("initial", {}), "initial", InputLevels())
        events = self.events(top.get("events", []), initial, duration)
        return SupervisorScript(
            name=name,
            dt=dt,
            duration=duration,
            config=config,
            initial=initial,
            events=events,
            description=description,
        )

    def dataclass_table(self, top: Mapping[str, Any], key: str, cls: type[Any]) -> Any:
        names = tuple(f.name for f in fields(cls))
        table = self.table(top[key], key, names)
        values = {n: self.number(v, f"{key}.{n}") for n, v in table.items()}
        try:
            return cls(**values)
        except CoexistenceError as exc:
            raise self.error(key, str(exc)) from exc

    def config(self, top: Mapping[str, Any]) -> SupervisorConfig:
        thresholds = (
            self.dataclass_table(top, "thresholds", Thresholds)
            if "thresholds" in top
            else Thresholds()
        )
        limits = (
            self.dataclass_table(top, "limits", InputLimits) if "limits" in top else InputLimits()
        )
        separation = (
            self.dataclass_table(top, "separation", SeparationParameters)
            if "separation" in top
            else None
        )
        options: dict[str, float] = {}
        if "supervisor" in top:
            table = self.table(top["supervisor"], "supervisor", _SUPERVISOR_KEYS)
            options = {n: self.number(v, f"supervisor.{n}") for n, v in table.items()}
        try:
            return SupervisorConfig(  # options: the _SUPERVISOR_KEYS, all numbers
                thresholds=thresholds,
                limits=limits,
                separation=separation,
                **options,  # type: ignore[arg-type]
            )
        except CoexistenceError as exc:
            raise self.error("supervisor", str(exc)) from exc

    def events(
        self, value: object, initial: InputLevels, duration: float
    ) -> tuple[ScriptEvent, ...]:
        if not isinstance(value, list):
            raise self.error("events", f"expected an array of tables, got {type(value).__name__}")
        levels = initial
        out = []
        last_time = 0.0
        for i, item in enumerate(value):
            key = f"events[{i}]"
            table = self.table(item, key, _EVENT_KEYS)
            if "time" not in table:
                raise self.error(f"{key}.time", "missing key")
            time = self.number(table["time"], f"{key}.time")
            if not (math.isfinite(time) and 0.0 <= time <= duration):
                raise self.error(f"{key}.time", f"expected a time in [0, {duration}], got {time!r}")
            if time < last_time:
                raise self.error(
                    f"{key}.time", f"events must be in time order, got {time} after {last_time}"
                )
            last_time = time
            note = table.get("note", "")
            if not isinstance(note, str):
                raise self.error(f"{key}.note", f"expected a string, got {note!r}")
            release = None
            if "operator_release" in table:
                release = self.operator_state(table["operator_release"], f"{key}.operator_release")
            channels = {k: v for k, v in table.items() if k in _CHANNELS}
            levels = self.levels(channels, key, levels)
            out.append(ScriptEvent(time=time, levels=levels, operator_release=release, note=note))
        return tuple(out)

    def operator_state(self, value: object, key: str) -> RobotState:
        choices = [s.value for s in RobotState if s in OPERATIONAL_STATES]
        if not isinstance(value, str) or value not in choices:
            raise self.error(key, f"expected one of: {', '.join(choices)}; got {value!r}")
        return RobotState(value)

    def levels(self, value: object, key: str, base: InputLevels) -> InputLevels:
        table = self.table(value, key, _CHANNELS)
        changes: dict[str, Any] = {}
        for name, raw in table.items():
            where = f"{key}.{name}"
            if name in _REQUIRED_FLOATS or name in _OPTIONAL_FLOATS:
                changes[name] = None if raw == _MISSING else self.number_or(raw, where, _MISSING)
            elif name in _BOOLS:
                if not isinstance(raw, bool):
                    raise self.error(where, f"expected true or false, got {raw!r}")
                changes[name] = raw
            elif name == "contact_chain":
                changes[name] = None if raw == _NONE else self.choice(raw, where, KinematicChain)
            elif name == "task":
                changes[name] = self.choice(raw, where, TaskKind)
            elif name == "object_position":
                changes[name] = None if raw == _NONE else self.point(raw, where)
            else:  # clock_offset
                changes[name] = self.number(raw, where)
        return replace(base, **changes)

    def number_or(self, raw: object, key: str, word: str) -> float:
        if isinstance(raw, str):
            raise self.error(key, f"expected a number or {word!r}, got {raw!r}")
        return self.number(raw, key)

    def choice(self, raw: object, key: str, enum: type[Any]) -> Any:
        choices = [member.value for member in enum]
        if not isinstance(raw, str) or raw not in choices:
            raise self.error(key, f"expected one of: {', '.join(choices)}; got {raw!r}")
        return enum(raw)

    def point(self, raw: object, key: str) -> tuple[float, float, float]:
        if not isinstance(raw, list) or len(raw) != 3:
            raise self.error(key, f"expected [x, y, z] or 'none', got {raw!r}")
        x, y, z = (self.number(v, key) for v in raw)
        return (x, y, z)
