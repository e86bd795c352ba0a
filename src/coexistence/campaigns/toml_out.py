"""Write a raw scenario table back to a TOML file (with ``tomli-w``), optionally under a
comment header; floats are written with ``repr`` so the file reads back bit for bit."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import tomli_w


def scenario_toml(table: dict[str, Any], header: tuple[str, ...] = ()) -> str:
    """The TOML text of ``table`` after ``header`` lines written as ``#`` comments."""
    comments = "".join(f"# {line}\n" if line else "#\n" for line in header)
    return comments + tomli_w.dumps(table)


def write_scenario_toml(path: Path, table: dict[str, Any], header: tuple[str, ...] = ()) -> None:
    """Write ``table`` to ``path`` (see :func:`scenario_toml`)."""
    path.write_text(scenario_toml(table, header), encoding="utf-8")
