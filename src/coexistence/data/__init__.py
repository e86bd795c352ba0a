"""Data shipped inside the package, found through :mod:`importlib.resources`.

- ``scenarios/``: the shipped scenario files (``coexistence scenarios`` lists them; the
  repository's top-level ``scenarios`` is a link to this folder);
- ``benchmarks/``: the benchmark scripts ``coexistence bench NAME`` runs (top-level
  ``benchmarks`` is a link to this folder);
- ``campaigns/``: the shipped campaign files.

The package must be installed as files (pip does so), not zipped: the folders are returned as
:class:`pathlib.Path`.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def data_dir(name: str) -> Path:
    """The shipped data folder ``name`` ("scenarios", "benchmarks" or "campaigns")."""
    return Path(str(files(__name__).joinpath(name)))


__all__ = ["data_dir"]
