"""Campaign files: TOML naming a base scenario and the axes to sweep, validated on load.

Schema (every key is checked; unknown keys are errors, like scenario files)::

    [campaign]
    name = "encounters"
    description = "..."               # one line
    scenario = "evasion_move_aside"   # base: a shipped scenario name, or a path (relative to
                                      # this file's folder first)
    seed = 1                          # campaign seed: episode i gets its own seed from it
    repeats = 1                       # episodes per grid cell (random axes differ between
                                      # them); episodes = cells x repeats
    expectations = true               # aggregate the scenario's [[expect]] verdicts
    seed_key = "perception.seed"      # optional: scenario key receiving the episode seed
    metrics = ["min_zmp_margin_m"]    # metrics keys (dotted) summarised by percentiles
    keep_outputs = false              # keep every episode's run folder (plots, trajectory)

    [overrides]                       # constant values for every episode (dotted keys)
    "scenario.duration" = 20.0

    [[grid]]
    name = "angle"                    # parameter name (recorded, readable by [[derived]])
    key = "..."                       # optional: scenario key written (dotted path)
    values = [0.0, 1.57]              # or linspace = [start, stop, num]
    direction = true                  # an angle (rad): polar plots over it
    keep_first = false                # key is an array of tables: keep its first n entries

    [[random]]
    name = "noise"
    key = "perception.noise_std"
    distribution = "uniform"          # "uniform" (low, high) | "normal" (mean, std, optional
    low = 0.0                         # low/high clip) | "choice" (choices = [...])
    high = 0.02

    [[derived]]
    name = "start"                    # optional (defaults to the key)
    key = "humans.0.start"
    value = ["3 * cos(angle)", "3 * sin(angle)"]   # an expression, or an array of them

    [[criteria]]                      # campaign-level verdicts on metrics keys
    key = "fell"
    equals = false                    # or min = ..., max = ...

Every scenario key must exist in the base scenario (tables and array elements on the way; the
last key in the base or in the scenario schema at that place): otherwise a
:class:`~coexistence.errors.ScenarioError` names the campaign file, the campaign key and the
scenario key. Values are applied to the raw TOML table in this order: overrides, grids,
random draws, derived values, the seed key, then ``keep_first`` truncations; the result is
validated as a scenario file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from coexistence.campaigns.axes import (
    Choice,
    DerivedValue,
    Distribution,
    GridAxis,
    Normal,
    RandomAxis,
    Uniform,
)
from coexistence.campaigns.dotted import check_path, get_path
from coexistence.campaigns.expressions import names_in, parse_expression
from coexistence.campaigns.verdicts import Criterion
from coexistence.errors import CoexistenceError, ScenarioError
from coexistence.sim.scenario import read_toml, resolve_scenario_path

_CAMPAIGN_KEYS = {
    "name",
    "description",
    "scenario",
    "seed",
    "repeats",
    "expectations",
    "seed_key",
    "metrics",
    "keep_outputs",
}
_TOP_KEYS = {"campaign", "overrides", "grid", "random", "derived", "criteria"}


@dataclass(frozen=True)
class Campaign:
    """A validated campaign file.

    Attributes:
        name, description: identification.
        source: the campaign file.
        scenario_path: the base scenario file; ``base_table`` its raw TOML table.
        seed: campaign seed; repeats: episodes per grid cell.
        expectations: whether the scenario's expectations count in each episode's verdict.
        seed_key: scenario key receiving the episode seed, or None.
        metrics: metrics keys summarised by percentiles.
        keep_outputs: keep each episode's run folder.
        overrides: (key, value) applied to every episode.
        grid, random, derived: the axes, in file order.
        criteria: campaign-level verdicts.
    """

    name: str
    description: str
    source: Path
    scenario_path: Path
    base_table: dict[str, Any]
    seed: int
    repeats: int
    expectations: bool
    seed_key: str | None
    metrics: tuple[str, ...]
    keep_outputs: bool
    overrides: tuple[tuple[str, Any], ...]
    grid: tuple[GridAxis, ...]
    random: tuple[RandomAxis, ...]
    derived: tuple[DerivedValue, ...]
    criteria: tuple[Criterion, ...]

    @property
    def n_cells(self) -> int:
        """Number of grid cells (1 without grids)."""
        return math.prod(len(a.values) for a in self.grid)

    @property
    def n_episodes(self) -> int:
        """Number of episodes: cells x repeats."""
        return self.n_cells * self.repeats

    @property
    def direction_axis(self) -> GridAxis | RandomAxis | None:
        """The first axis marked ``direction = true``, if any."""
        axes: tuple[GridAxis | RandomAxis, ...] = (*self.grid, *self.random)
        for axis in axes:
            if axis.direction:
                return axis
        return None


def _unknown(table: dict[str, Any], allowed: set[str], source: str, where: str) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise ScenarioError(
            source,
            where,
            f"unknown key(s) {', '.join(extra)} in {where or 'top level'}; valid keys: "
            f"{', '.join(sorted(allowed))}",
        )


def _get(
    table: dict[str, Any],
    name: str,
    kind: type | tuple[type, ...],
    source: str,
    where: str,
    default: Any = ...,
) -> Any:
    key = f"{where}.{name}" if where else name
    if name not in table:
        if default is ...:
            raise ScenarioError(source, key, "missing required key")
        return default
    value = table[name]
    kinds = kind if isinstance(kind, tuple) else (kind,)
    ok = isinstance(value, kinds) and not (isinstance(value, bool) and bool not in kinds)
    if float in kinds and isinstance(value, int) and not isinstance(value, bool):
        ok = True
        value = float(value)
    if not ok:
        names = " or ".join(k.__name__ for k in kinds)
        raise ScenarioError(source, key, f"expected {names}, got {value!r}")
    if isinstance(value, float) and not math.isfinite(value):
        raise ScenarioError(source, key, f"expected a finite number, got {value!r}")
    return value


def _tables(doc: dict[str, Any], name: str, source: str) -> list[dict[str, Any]]:
    value = doc.get(name, [])
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise ScenarioError(source, name, f"expected an array of tables [[{name}]]")
    return value


def _flatten(table: dict[str, Any], prefix: str = "") -> tuple[tuple[str, Any], ...]:
    """(dotted key, value) pairs of a table whose keys may be quoted ("a.b") or nested."""
    out: list[tuple[str, Any]] = []
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.extend(_flatten(v, f"{key}."))
        else:
            out.append((key, v))
    return tuple(out)


def _base_path(spec: str, campaign_path: Path) -> Path:
    local = campaign_path.parent / spec
    if local.is_file():
        return local
    return resolve_scenario_path(spec)


def _grid(table: dict[str, Any], i: int, base: dict[str, Any], source: str) -> GridAxis:
    where = f"grid.{i}"
    _unknown(table, {"name", "key", "values", "linspace", "direction", "keep_first"}, source, where)
    key = _get(table, "key", str, source, where, None)
    name = _get(table, "name", str, source, where, key)
    if name is None:
        raise ScenarioError(source, where, "a grid axis needs a name or a key")
    if ("values" in table) == ("linspace" in table):
        raise ScenarioError(source, where, "give exactly one of values = [...] or linspace")
    if "values" in table:
        values = tuple(_get(table, "values", list, source, where))
    else:
        space = _get(table, "linspace", list, source, where)
        if len(space) != 3 or not isinstance(space[2], int) or space[2] < 1:
            raise ScenarioError(
                source, f"{where}.linspace", f"expected [start, stop, num >= 1], got {space!r}"
            )
        values = tuple(float(v) for v in np.linspace(float(space[0]), float(space[1]), space[2]))
    if not values:
        raise ScenarioError(source, f"{where}.values", "expected at least one value")
    keep_first = _get(table, "keep_first", bool, source, where, False)
    if key is not None:
        check_path(base, key, source=source, key=f"{where}.key")
        if keep_first:
            array = get_path(base, key)
            if not isinstance(array, list):
                raise ScenarioError(source, f"{where}.key", f"{key!r} is not an array of tables")
            for v in values:
                if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= len(array):
                    raise ScenarioError(
                        source,
                        f"{where}.values",
                        f"keep_first values must be integers in 0..{len(array)} (the base has "
                        f"{len(array)} entries in {key}), got {v!r}",
                    )
    elif keep_first:
        raise ScenarioError(source, where, "keep_first needs a key")
    direction = _get(table, "direction", bool, source, where, False)
    return GridAxis(name, values, key, direction, keep_first)


def _distribution(table: dict[str, Any], source: str, where: str) -> Distribution:
    kind = _get(table, "distribution", str, source, where)
    try:
        if kind == "uniform":
            return Uniform(
                _get(table, "low", float, source, where), _get(table, "high", float, source, where)
            )
        if kind == "normal":
            return Normal(
                _get(table, "mean", float, source, where),
                _get(table, "std", float, source, where),
                _get(table, "low", float, source, where, None),
                _get(table, "high", float, source, where, None),
            )
        if kind == "choice":
            return Choice(tuple(_get(table, "choices", list, source, where)))
    except CoexistenceError as error:
        if isinstance(error, ScenarioError):
            raise
        raise ScenarioError(source, where, str(error)) from error
    raise ScenarioError(
        source,
        f"{where}.distribution",
        f"expected one of 'uniform', 'normal', 'choice', got {kind!r}",
    )


def _random(table: dict[str, Any], i: int, base: dict[str, Any], source: str) -> RandomAxis:
    where = f"random.{i}"
    kind = table.get("distribution")
    params = {
        "uniform": {"low", "high"},
        "normal": {"mean", "std", "low", "high"},
        "choice": {"choices"},
    }.get(str(kind), set())
    _unknown(table, {"name", "key", "distribution", "direction", *params}, source, where)
    key = _get(table, "key", str, source, where, None)
    name = _get(table, "name", str, source, where, key)
    if name is None:
        raise ScenarioError(source, where, "a random axis needs a name or a key")
    if key is not None:
        check_path(base, key, source=source, key=f"{where}.key")
    direction = _get(table, "direction", bool, source, where, False)
    return RandomAxis(name, _distribution(table, source, where), key, direction)


def _derived(
    table: dict[str, Any], i: int, base: dict[str, Any], source: str, known: set[str]
) -> DerivedValue:
    where = f"derived.{i}"
    _unknown(table, {"name", "key", "value"}, source, where)
    key = _get(table, "key", str, source, where, None)
    name = _get(table, "name", str, source, where, key)
    if name is None:
        raise ScenarioError(source, where, "a derived value needs a name or a key")
    raw = _get(table, "value", (str, list), source, where)
    array = isinstance(raw, list)
    texts = tuple(raw) if array else (raw,)
    if not texts or not all(isinstance(t, str) for t in texts):
        raise ScenarioError(source, f"{where}.value", "expected an expression or an array of them")
    try:
        trees = tuple(parse_expression(t) for t in texts)
    except CoexistenceError as error:
        raise ScenarioError(source, f"{where}.value", str(error)) from error
    for tree, text in zip(trees, texts, strict=True):
        unknown = sorted(names_in(tree) - known)
        if unknown:
            raise ScenarioError(
                source,
                f"{where}.value",
                f"expression {text!r} reads unknown name(s) {', '.join(unknown)}; known "
                f"parameters (axes and derived values above it): {', '.join(sorted(known))}",
            )
    if key is not None:
        check_path(base, key, source=source, key=f"{where}.key")
    return DerivedValue(name, texts, array, key, trees)


def _criterion(table: dict[str, Any], i: int, source: str) -> Criterion:
    where = f"criteria.{i}"
    _unknown(table, {"key", "equals", "min", "max"}, source, where)
    try:
        return Criterion(
            _get(table, "key", str, source, where),
            _get(table, "equals", (bool, float, str), source, where, None),
            _get(table, "min", float, source, where, None),
            _get(table, "max", float, source, where, None),
        )
    except CoexistenceError as error:
        if isinstance(error, ScenarioError):
            raise
        raise ScenarioError(source, where, str(error)) from error


def load_campaign(path: str | Path) -> Campaign:
    """Read and validate a campaign file; errors name the file and the key."""
    p = Path(path)
    source = str(p)
    doc = read_toml(p)
    _unknown(doc, _TOP_KEYS, source, "")
    head = doc.get("campaign")
    if not isinstance(head, dict):
        raise ScenarioError(source, "campaign", "missing table [campaign]")
    _unknown(head, _CAMPAIGN_KEYS, source, "campaign")
    w = "campaign"
    base_path = _base_path(_get(head, "scenario", str, source, w), p)
    base = read_toml(base_path)
    if "script" in base:
        raise ScenarioError(source, "campaign.scenario", "a supervisor script cannot be swept")
    seed = _get(head, "seed", int, source, w, 0)
    repeats = _get(head, "repeats", int, source, w, 1)
    if repeats < 1:
        raise ScenarioError(source, "campaign.repeats", f"expected an integer >= 1, got {repeats}")
    seed_key = _get(head, "seed_key", str, source, w, None)
    if seed_key is not None:
        check_path(base, seed_key, source=source, key="campaign.seed_key")
    metrics = _get(head, "metrics", list, source, w, [])
    if not all(isinstance(m, str) for m in metrics):
        raise ScenarioError(source, "campaign.metrics", "expected an array of metrics keys")
    overrides_table = doc.get("overrides", {})
    if not isinstance(overrides_table, dict):
        raise ScenarioError(source, "overrides", "expected a table of dotted keys")
    overrides = _flatten(overrides_table)
    for key, _ in overrides:
        check_path(base, key, source=source, key=f"overrides.{key}")
    grid = tuple(_grid(t, i, base, source) for i, t in enumerate(_tables(doc, "grid", source)))
    random = tuple(
        _random(t, i, base, source) for i, t in enumerate(_tables(doc, "random", source))
    )
    axes: tuple[GridAxis | RandomAxis, ...] = (*grid, *random)
    known = {a.name for a in axes}
    names = [a.name for a in axes]
    derived = []
    for i, t in enumerate(_tables(doc, "derived", source)):
        d = _derived(t, i, base, source, known)
        derived.append(d)
        known.add(d.name)
        names.append(d.name)
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ScenarioError(source, "", f"parameter names must be unique: {', '.join(duplicates)}")
    criteria_tables = _tables(doc, "criteria", source)
    criteria = tuple(_criterion(t, i, source) for i, t in enumerate(criteria_tables))
    return Campaign(
        name=_get(head, "name", str, source, w, p.stem),
        description=_get(head, "description", str, source, w, ""),
        source=p,
        scenario_path=base_path,
        base_table=base,
        seed=seed,
        repeats=repeats,
        expectations=_get(head, "expectations", bool, source, w, True),
        seed_key=seed_key,
        metrics=tuple(metrics),
        keep_outputs=_get(head, "keep_outputs", bool, source, w, False),
        overrides=overrides,
        grid=grid,
        random=random,
        derived=tuple(derived),
        criteria=criteria,
    )
