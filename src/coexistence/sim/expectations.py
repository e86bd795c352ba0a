"""Expectations written in a scenario file and checked after the run (``[[expect]]``).

Each table is one expectation; ``kind`` says what is checked::

    [[expect]]
    kind = "state_at"          # the robot state at `time` (s) is `state`
    time = 30.0
    state = "idle"

    [[expect]]
    kind = "behavior_during"   # `behavior` active for at least `fraction` of [start, end] (s)
    behavior = "evasion"
    start = 19.0
    end = 30.0
    fraction = 0.9             # default 0.9

    [[expect]]
    kind = "behavior_never"    # `behavior` never active (optionally within [start, end])
    behavior = "emergency_stop"

    [[expect]]
    kind = "state_visited"     # the robot was in `state` at some time (within [start, end])
    state = "stopping"

    [[expect]]
    kind = "metric"            # a number of metrics.json within [min, max] (true = 1)
    key = "min_zmp_margin_m"   # a dotted key reaches into nested metrics:
    min = 0.0                  # "stop.steps_to_stop", "min_separation_m.walker",
                               # "stops.0.time_to_stop_s" (a list index)

    [[expect]]
    kind = "no_collision"      # metrics.json collision is false
    [[expect]]
    kind = "never_fell"        # the robot never fell (full body) / never entered falling

States and behaviors are read from the supervisor timeline (framework scenarios only).

Checked when the file is loaded (:func:`validate_expectations`): the keys each kind needs,
``min <= max``, ``start <= end``, every time within the scenario's duration. After the run each
expectation is ``passed``, ``failed`` or ``not_evaluated``: a time or window past the end of a
run shortened by ``--duration`` cannot be judged, and is never reported as passed.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np

from coexistence.errors import ParameterError, ScenarioError
from coexistence.safety import Behavior, RobotState, Timeline

STATES = tuple(s.value for s in RobotState)
BEHAVIORS = tuple(b.value for b in Behavior)


@dataclass(frozen=True)
class Expectation:
    """``[[expect]]``: one expectation (see the module docstring)."""

    kind: Literal[
        "state_at",
        "behavior_during",
        "behavior_never",
        "state_visited",
        "metric",
        "no_collision",
        "never_fell",
    ]
    time: float | None = None
    state: str | None = None
    behavior: str | None = None
    start: float | None = None
    end: float | None = None
    fraction: float = 0.9
    key: str | None = None
    min: float | None = None
    max: float | None = None

    def __post_init__(self) -> None:
        need = {
            "state_at": ("time", "state"),
            "behavior_during": ("behavior", "start", "end"),
            "behavior_never": ("behavior",),
            "state_visited": ("state",),
            "metric": ("key",),
        }.get(self.kind, ())
        missing = [k for k in need if getattr(self, k) is None]
        if missing:
            raise ParameterError(f"expectation {self.kind!r} needs {', '.join(missing)}")
        if self.state is not None and self.state not in STATES:
            raise ParameterError(f"unknown state {self.state!r}; valid: {', '.join(STATES)}")
        if self.behavior is not None and self.behavior not in BEHAVIORS:
            raise ParameterError(
                f"unknown behavior {self.behavior!r}; valid: {', '.join(BEHAVIORS)}"
            )
        if self.kind == "metric" and self.min is None and self.max is None:
            raise ParameterError("a metric expectation needs min and/or max")
        if not 0.0 < self.fraction <= 1.0:
            raise ParameterError(f"fraction must be in (0, 1], got {self.fraction}")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ParameterError(f"min = {self.min:g} is above max = {self.max:g}")
        if self.start is not None and self.end is not None and self.start > self.end:
            raise ParameterError(f"start = {self.start:g} s is after end = {self.end:g} s")
        for name in ("time", "start", "end"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value >= 0.0):
                raise ParameterError(f"{name} must be a time >= 0 s, got {value!r}")

    @property
    def latest_time(self) -> float | None:
        """The latest time (s) the expectation refers to (None: the whole run)."""
        times = [v for v in (self.time, self.end, self.start) if v is not None]
        return max(times) if times else None

    def describe(self) -> str:
        """One line, e.g. "state at t = 30 s is idle"."""
        if self.kind == "state_at":
            return f"state at t = {self.time:g} s is {self.state}"
        if self.kind == "behavior_during":
            return (
                f"{self.behavior} active for {100 * self.fraction:.0f}% of "
                f"{self.start:g}-{self.end:g} s"
            )
        if self.kind == "behavior_never":
            return f"{self.behavior} never active{self._window()}"
        if self.kind == "state_visited":
            return f"state {self.state} visited{self._window()}"
        if self.kind == "metric":
            lo = "" if self.min is None else f"{self.min:g} <= "
            hi = "" if self.max is None else f" <= {self.max:g}"
            return f"{lo}{self.key}{hi}"
        return self.kind.replace("_", " ")

    def _window(self) -> str:
        if self.start is None and self.end is None:
            return ""
        return f" in {self.start or 0:g}-{self.end if self.end is not None else math.inf:g} s"


@dataclass(frozen=True)
class ExpectationResult:
    """The verdict on one expectation: ``passed`` and what was found (``detail``)."""

    expectation: str
    passed: bool
    detail: str
    status: Literal["passed", "failed", "not_evaluated"] = "passed"

    def to_json(self) -> dict[str, object]:
        return asdict(self)


def validate_expectations(
    expectations: Sequence[Expectation], *, duration: float, source: str
) -> None:
    """Refuse, before the run, an expectation about a time past ``duration`` (s)."""
    for i, e in enumerate(expectations):
        latest = e.latest_time
        if latest is not None and latest > duration + 1e-9:
            raise ScenarioError(
                source,
                f"expect.{i}",
                f"{e.describe()}: refers to t = {latest:g} s, past the scenario's duration "
                f"{duration:g} s",
            )


def metric_value(metrics: Mapping[str, object], key: str) -> object:
    """The value at dotted ``key`` in nested ``metrics`` (dicts by name, lists by index);
    raises KeyError naming the part that is missing."""
    value: object = metrics
    for i, part in enumerate(key.split(".")):
        where = ".".join(key.split(".")[:i]) or "metrics.json"
        if isinstance(value, Mapping):
            if part not in value:
                raise KeyError(f"{where} has no {part!r} (has {', '.join(map(str, value))})")
            value = value[part]
        elif isinstance(value, list | tuple) and part.isdigit():
            if int(part) >= len(value):
                raise KeyError(f"{where} has {len(value)} entries, no index {part}")
            value = value[int(part)]
        else:
            raise KeyError(f"{where} is {value!r}, not a table to look {part!r} up in")
    return value


def check_expectations(
    expectations: Sequence[Expectation],
    metrics: dict[str, object],
    timeline: Timeline | None,
    *,
    end_time: float | None = None,
) -> list[ExpectationResult]:
    """Check every expectation against the run's metrics and supervisor timeline; one whose
    time lies past ``end_time`` (s, the end of a shortened run) is not evaluated."""
    results = []
    t = np.array([s.time for s in timeline.samples]) if timeline is not None else np.zeros(0)
    for e in expectations:
        latest = e.latest_time
        if end_time is not None and latest is not None and latest > end_time + 1e-9:
            results.append(
                ExpectationResult(
                    e.describe(),
                    False,
                    f"not evaluated: refers to t = {latest:g} s, the run ended at {end_time:g} s",
                    "not_evaluated",
                )
            )
            continue
        result = _check(e, metrics, timeline, t)
        status: Literal["passed", "failed"] = "passed" if result.passed else "failed"
        results.append(dataclasses.replace(result, status=status))
    return results


def _window(e: Expectation, t: np.ndarray) -> np.ndarray:
    lo = -math.inf if e.start is None else e.start
    hi = math.inf if e.end is None else e.end
    return (t >= lo) & (t <= hi)


def _check(
    e: Expectation, metrics: dict[str, object], timeline: Timeline | None, t: np.ndarray
) -> ExpectationResult:
    name = e.describe()
    if e.kind == "metric":
        assert e.key is not None
        try:
            value = metric_value(metrics, e.key)
        except KeyError as error:
            return ExpectationResult(name, False, f"metric {e.key!r}: {error.args[0]}")
        if isinstance(value, bool):
            value = float(value)  # true = 1, false = 0
        if not isinstance(value, int | float):
            return ExpectationResult(name, False, f"metric {e.key!r} is {value!r}")
        ok = (e.min is None or value >= e.min) and (e.max is None or value <= e.max)
        return ExpectationResult(name, ok, f"{e.key} = {value:.6g}")
    if e.kind == "no_collision":
        value = metrics.get("collision")
        return ExpectationResult(name, value is False, f"collision = {value}")
    if e.kind == "never_fell":
        fell = metrics.get("fell", False)
        visited = metrics.get("states_visited", [])
        ok = fell is False and "falling" not in (visited if isinstance(visited, list) else [])
        return ExpectationResult(name, ok, f"fell = {fell}")
    if timeline is None or not timeline.samples:
        return ExpectationResult(name, False, "no supervisor timeline in this scenario")
    samples = timeline.samples
    if e.kind == "state_at":
        assert e.time is not None
        i = int(np.clip(np.searchsorted(t, e.time), 0, len(samples) - 1))
        found = samples[i].state.value
        return ExpectationResult(name, found == e.state, f"state at {t[i]:.2f} s: {found}")
    window = _window(e, t)
    if e.kind == "state_visited":
        seen = {samples[i].state.value for i in np.flatnonzero(window)}
        return ExpectationResult(name, e.state in seen, f"states: {', '.join(sorted(seen))}")
    behavior = Behavior(e.behavior)
    active = np.array([behavior in samples[i].behaviors for i in np.flatnonzero(window)])
    share = float(np.mean(active)) if active.size else 0.0
    if e.kind == "behavior_never":
        return ExpectationResult(name, not active.any(), f"active {100 * share:.1f}% of the time")
    return ExpectationResult(name, share >= e.fraction, f"active {100 * share:.1f}% of the time")
