"""Verdicts on an episode: the scenario's expectations and the campaign's criteria.

A criterion reads one metrics key (dotted for nested keys, e.g. ``navigation.min_distance_m``
or ``min_separation_m.walker``) and checks ``equals`` (true/false, a number or a string), or
``min`` <= value <= ``max``. A missing key or a non-number under min/max fails with a detail
saying what was found.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from coexistence.errors import ParameterError


@dataclass(frozen=True)
class Verdict:
    """One verdict: ``name`` (e.g. ``"criterion: fell = false"``), ``passed``, ``detail``."""

    name: str
    passed: bool
    detail: str

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def lookup(metrics: dict[str, Any], key: str) -> tuple[bool, Any]:
    """(found, value) of a dotted key in nested metrics."""
    node: Any = metrics
    for segment in key.split("."):
        if isinstance(node, dict) and segment in node:
            node = node[segment]
        elif isinstance(node, list) and segment.isdigit() and int(segment) < len(node):
            node = node[int(segment)]
        else:
            return False, None
    return True, node


@dataclass(frozen=True)
class Criterion:
    """``[[criteria]]``: a campaign-level check on one metrics key."""

    key: str
    equals: bool | float | str | None = None
    min: float | None = None
    max: float | None = None

    def __post_init__(self) -> None:
        if self.equals is None and self.min is None and self.max is None:
            raise ParameterError(f"criterion on {self.key!r} needs equals, min or max")
        if self.equals is not None and (self.min is not None or self.max is not None):
            raise ParameterError(f"criterion on {self.key!r}: equals excludes min and max")

    def describe(self) -> str:
        if self.equals is not None:
            shown = str(self.equals).lower() if isinstance(self.equals, bool) else self.equals
            return f"{self.key} = {shown}"
        lo = "" if self.min is None else f"{self.min:g} <= "
        hi = "" if self.max is None else f" <= {self.max:g}"
        return f"{lo}{self.key}{hi}"

    def check(self, metrics: dict[str, Any]) -> Verdict:
        name = f"criterion: {self.describe()}"
        found, value = lookup(metrics, self.key)
        if not found:
            return Verdict(name, False, f"metric {self.key!r} is absent")
        if self.equals is not None:
            if isinstance(self.equals, bool) or isinstance(value, bool):
                ok = value is self.equals
            elif isinstance(self.equals, str) or isinstance(value, str):
                ok = value == self.equals
            else:
                ok = isinstance(value, int | float) and float(value) == float(self.equals)
            return Verdict(name, ok, f"{self.key} = {value!r}")
        if isinstance(value, bool) or not isinstance(value, int | float) or math.isnan(value):
            return Verdict(name, False, f"{self.key} = {value!r} is not a number")
        ok = (self.min is None or value >= self.min) and (self.max is None or value <= self.max)
        return Verdict(name, ok, f"{self.key} = {value:.6g}")


def expectation_verdicts(metrics: dict[str, Any]) -> list[Verdict]:
    """The scenario's own expectation verdicts, from ``metrics["expectations"]``; one that was
    not evaluated (``status = "not_evaluated"``, e.g. about a time the run did not reach) is
    not a pass."""
    out = []
    for e in metrics.get("expectations", []) or []:
        status = e.get("status", "passed" if e["passed"] else "failed")
        detail = str(e["detail"]) + (" (not evaluated)" if status == "not_evaluated" else "")
        out.append(Verdict(f"expect: {e['expectation']}", status == "passed", detail))
    return out
