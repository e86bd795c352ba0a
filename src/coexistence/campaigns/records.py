"""Episode records: one JSON line per finished episode, and the Parquet table of them all.

``episodes.jsonl`` holds one object per line, appended as each episode finishes (so a crash
or an interrupt loses nothing finished): ``index``, ``seed``, ``params``, ``passed``,
``error`` (None, or the exception and the last traceback lines), ``metrics`` (the run's
metrics.json content plus ``navigation``, the metrics of
:mod:`coexistence.sim.navigation_metrics`), ``verdicts`` (name, passed, detail) and
``wall_time_s``. Non-finite numbers are written as null (strict JSON).

``episodes.parquet`` has one row per episode: ``index``, ``seed``, ``passed``, ``error``,
``wall_time_s``, one column ``param.NAME`` per parameter, one ``metric.KEY`` per scalar
metric (nested keys dotted), one ``verdict.NAME`` (bool) per verdict, and the full
``params_json`` / ``verdicts_json``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from coexistence.campaigns.verdicts import Verdict
from coexistence.errors import ScenarioError

#: Keys of an episode record, in the order written.
RECORD_KEYS = ("index", "seed", "params", "passed", "error", "metrics", "verdicts", "wall_time_s")


def json_safe(value: Any) -> Any:
    """``value`` with non-finite floats replaced by None and tuples by lists (strict JSON)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if hasattr(value, "item") and callable(value.item):  # numpy scalar
        return json_safe(value.item())
    return value


@dataclass(frozen=True)
class EpisodeRecord:
    """The outcome of one episode (see the module docstring for the fields)."""

    index: int
    seed: int
    params: dict[str, Any]
    passed: bool
    error: str | None
    metrics: dict[str, Any] = field(default_factory=dict)
    verdicts: tuple[Verdict, ...] = ()
    wall_time_s: float = 0.0

    def to_json(self) -> dict[str, Any]:
        return json_safe(
            {
                "index": self.index,
                "seed": self.seed,
                "params": self.params,
                "passed": self.passed,
                "error": self.error,
                "metrics": self.metrics,
                "verdicts": [v.to_json() for v in self.verdicts],
                "wall_time_s": self.wall_time_s,
            }
        )

    @classmethod
    def from_json(cls, obj: dict[str, Any]) -> EpisodeRecord:
        return cls(
            index=int(obj["index"]),
            seed=int(obj["seed"]),
            params=dict(obj["params"]),
            passed=bool(obj["passed"]),
            error=obj["error"],
            metrics=dict(obj.get("metrics") or {}),
            verdicts=tuple(Verdict(**v) for v in obj.get("verdicts", [])),
            wall_time_s=float(obj.get("wall_time_s") or 0.0),
        )


def append_record(path: Path, record: EpisodeRecord) -> None:
    """Append one line to ``episodes.jsonl`` and flush it to disk."""
    with path.open("a", encoding="utf-8") as f:
        f.write(json.dumps(record.to_json(), allow_nan=False) + "\n")
        f.flush()


def read_records(path: Path) -> list[EpisodeRecord]:
    """The records of an ``episodes.jsonl``; a torn last line (interrupted write) is dropped,
    a malformed line elsewhere is a :class:`ScenarioError`."""
    if not path.exists():
        return []
    lines = path.read_text(encoding="utf-8").splitlines()
    out = []
    for n, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            out.append(EpisodeRecord.from_json(json.loads(line)))
        except (json.JSONDecodeError, KeyError, TypeError, ValueError) as error:
            if n == len(lines) - 1:
                break
            raise ScenarioError(
                str(path), f"line {n + 1}", f"not an episode record: {error}"
            ) from error
    return out


def write_records(path: Path, records: Iterable[EpisodeRecord]) -> None:
    """Rewrite ``episodes.jsonl`` with ``records`` (atomically, through a temporary file)."""
    tmp = path.with_suffix(".jsonl.tmp")
    with tmp.open("w", encoding="utf-8") as f:
        for r in records:
            f.write(json.dumps(r.to_json(), allow_nan=False) + "\n")
    tmp.replace(path)


def flatten_scalars(obj: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Scalar leaves (bool, int, float, str, None) of nested dicts, keys dotted; lists are
    left out."""
    out: dict[str, Any] = {}
    for k, v in obj.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten_scalars(v, f"{key}."))
        elif v is None or isinstance(v, bool | int | float | str):
            out[key] = v
    return out


def _column(values: list[Any]) -> tuple[str, list[Any]]:
    """The Arrow type name of a column and its values: bool, float64 (ints too) or string
    (anything mixed, JSON-encoded)."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return "bool", values
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
        return "float64", [None if v is None else float(v) for v in values]
    return "string", [
        None if v is None else (v if isinstance(v, str) else json.dumps(v)) for v in values
    ]


def write_parquet(path: Path, records: Sequence[EpisodeRecord]) -> None:
    """Write ``episodes.parquet`` (see the module docstring)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = []
    for r in records:
        j = r.to_json()
        row: dict[str, Any] = {
            "index": r.index,
            "seed": r.seed,
            "passed": r.passed,
            "error": r.error,
            "wall_time_s": r.wall_time_s,
            "params_json": json.dumps(j["params"]),
            "verdicts_json": json.dumps(j["verdicts"]),
        }
        row.update({f"param.{k}": v for k, v in flatten_scalars(j["params"]).items()})
        for k, v in j["params"].items():
            if isinstance(v, list):
                row[f"param.{k}"] = v
        row.update({f"metric.{k}": v for k, v in flatten_scalars(j["metrics"]).items()})
        row.update({f"verdict.{v['name']}": v["passed"] for v in j["verdicts"]})
        rows.append(row)
    names: list[str] = []
    for row in rows:
        names.extend(k for k in row if k not in names)
    arrays = {}
    fixed = {
        "index": pa.int64(),
        "seed": pa.int64(),
        "passed": pa.bool_(),
        "error": pa.string(),
        "wall_time_s": pa.float64(),
    }
    for name in names:
        values = [row.get(name) for row in rows]
        if name in fixed:
            arrays[name] = pa.array(values, type=fixed[name])
            continue
        kind, converted = _column(values)
        arrays[name] = pa.array(
            converted,
            type={"bool": pa.bool_(), "float64": pa.float64(), "string": pa.string()}[kind],
        )
    pq.write_table(pa.table(arrays), path)
