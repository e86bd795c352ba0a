"""The axes of a campaign: grids, random draws from named distributions, derived values.

- :class:`GridAxis`: a list of values; the campaign runs the Cartesian product of its grids.
- :class:`RandomAxis`: one draw per episode from :class:`Uniform`, :class:`Normal` or
  :class:`Choice`, with the episode's own generator (so a draw depends only on the campaign
  seed and the episode index).
- :class:`DerivedValue`: an expression (:mod:`coexistence.campaigns.expressions`) of the
  other parameters, or an array of them, e.g. a person's start from an approach angle.

Each axis has a ``name`` (the parameter recorded per episode and readable by derived values)
and optionally a scenario ``key`` (dotted path) it writes. ``direction = true`` marks an angle
(rad) for polar plots; ``keep_first = true`` on a grid over an array of tables (``humans``)
keeps the first n entries, n being the value (the number of people).
"""

from __future__ import annotations

import ast
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from coexistence.campaigns.expressions import evaluate
from coexistence.errors import ParameterError


@dataclass(frozen=True)
class Uniform:
    """Uniform on [low, high)."""

    low: float
    high: float

    def __post_init__(self) -> None:
        if not self.high > self.low:
            raise ParameterError(f"uniform needs high > low, got [{self.low}, {self.high}]")

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.uniform(self.low, self.high))


@dataclass(frozen=True)
class Normal:
    """Normal with ``mean`` and standard deviation ``std`` (> 0), optionally clipped to
    [``low``, ``high``]."""

    mean: float
    std: float
    low: float | None = None
    high: float | None = None

    def __post_init__(self) -> None:
        if not self.std > 0.0:
            raise ParameterError(f"normal needs std > 0, got {self.std}")

    def draw(self, rng: np.random.Generator) -> float:
        value = float(rng.normal(self.mean, self.std))
        if self.low is not None:
            value = max(value, self.low)
        if self.high is not None:
            value = min(value, self.high)
        return value


@dataclass(frozen=True)
class Choice:
    """One of ``choices``, each with equal probability."""

    choices: tuple[Any, ...]

    def __post_init__(self) -> None:
        if not self.choices:
            raise ParameterError("choice needs at least one value in choices")

    def draw(self, rng: np.random.Generator) -> Any:
        return self.choices[int(rng.integers(len(self.choices)))]


Distribution = Uniform | Normal | Choice


@dataclass(frozen=True)
class GridAxis:
    """A grid axis: ``values`` in order; writes ``key`` if given."""

    name: str
    values: tuple[Any, ...]
    key: str | None = None
    direction: bool = False
    keep_first: bool = False


@dataclass(frozen=True)
class RandomAxis:
    """A random axis: one draw of ``distribution`` per episode; writes ``key`` if given."""

    name: str
    distribution: Distribution
    key: str | None = None
    direction: bool = False


@dataclass(frozen=True)
class DerivedValue:
    """A derived value: ``expressions`` (one, or one per array element when ``array``),
    evaluated with the parameters known so far; writes ``key`` if given."""

    name: str
    expressions: tuple[str, ...]
    array: bool = False
    key: str | None = None
    trees: tuple[ast.Expression, ...] = field(default=(), repr=False, compare=False)

    def value(self, params: dict[str, Any]) -> Any:
        values = [
            evaluate(t, params, text=s) for t, s in zip(self.trees, self.expressions, strict=True)
        ]
        return values if self.array else values[0]
