"""Dotted paths into a raw scenario table: ``emergency_stop.time``, ``humans.0.speed``.

A path is a sequence of keys separated by dots; a segment that is an integer indexes an array
of tables (``humans.0``). :func:`check_path` validates a path against a base table and the
scenario schema; :func:`set_path` writes a value into a (copied) table.
"""

from __future__ import annotations

import dataclasses
import types
from typing import Any, Union, get_args, get_origin, get_type_hints

from coexistence.errors import ScenarioError
from coexistence.sim.scenario import Scenario


def split_path(path: str) -> tuple[str, ...]:
    """The segments of a dotted path; empty segments are refused by :func:`check_path`."""
    return tuple(path.split("."))


def _schema_fields(annotation: Any) -> dict[str, Any] | None:
    """The file fields (name -> annotation) of the dataclass behind ``annotation``, if any."""
    origin = get_origin(annotation)
    if origin in (Union, types.UnionType):
        for option in get_args(annotation):
            fields = _schema_fields(option)
            if fields is not None:
                return fields
        return None
    if dataclasses.is_dataclass(annotation) and isinstance(annotation, type):
        hints = get_type_hints(annotation)
        return {
            f.name: hints[f.name]
            for f in dataclasses.fields(annotation)
            if f.init and not f.name.startswith("_") and f.metadata.get("toml", True)
        }
    return None


def _item_annotation(annotation: Any) -> Any:
    """``X`` for ``tuple[X, ...]`` (or ``tuple[X, ...] | None``), else None."""
    origin = get_origin(annotation)
    if origin in (Union, types.UnionType):
        for option in get_args(annotation):
            item = _item_annotation(option)
            if item is not None:
                return item
        return None
    if origin is tuple:
        return get_args(annotation)[0]
    return None


def check_path(base: dict[str, Any], path: str, *, source: str, key: str) -> None:
    """Raise :class:`ScenarioError` (file ``source``, campaign key ``key``) unless ``path``
    names a key of the base scenario: every table and array element on the way must exist
    in ``base``; the last key must exist there or be a key of the scenario schema at that
    place (a default the base leaves out, e.g. ``humans.0.behavior``)."""
    segments = split_path(path)
    node: Any = base
    annotation: Any = Scenario
    for depth, segment in enumerate(segments):
        where = ".".join(segments[:depth]) or "top level"
        last = depth == len(segments) - 1
        if segment == "":
            raise ScenarioError(source, key, f"scenario key {path!r} has an empty segment")
        if isinstance(node, list):
            if not segment.isdigit() or int(segment) >= len(node):
                raise ScenarioError(
                    source,
                    key,
                    f"scenario key {path!r} does not exist in the base scenario: {where} is an "
                    f"array of {len(node)} table(s), expected an index 0..{len(node) - 1}, got "
                    f"{segment!r}",
                )
            node = node[int(segment)]
            annotation = _item_annotation(annotation)
            continue
        if not isinstance(node, dict):
            raise ScenarioError(
                source,
                key,
                f"scenario key {path!r} does not exist: {where} is a value, not a table",
            )
        fields = _schema_fields(annotation) if annotation is not None else None
        if segment in node:
            node = node[segment]
            annotation = fields.get(segment) if fields is not None else None
            continue
        if last and fields is not None and segment in fields:
            return
        valid = sorted(set(node) | set(fields or ()))
        raise ScenarioError(
            source,
            key,
            f"scenario key {path!r} does not exist in the base scenario: no key {segment!r} in "
            f"{where}; valid keys there: {', '.join(valid)}",
        )


def set_path(table: dict[str, Any], path: str, value: Any) -> None:
    """Write ``value`` at ``path`` into ``table`` in place (the path was checked)."""
    segments = split_path(path)
    node: Any = table
    for segment in segments[:-1]:
        node = node[int(segment)] if isinstance(node, list) else node[segment]
    last = segments[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


def get_path(table: dict[str, Any], path: str) -> Any:
    """The value at ``path`` in a nested mapping (``KeyError``/``IndexError`` if absent)."""
    node: Any = table
    for segment in split_path(path):
        node = node[int(segment)] if isinstance(node, list) else node[segment]
    return node
