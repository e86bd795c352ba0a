"""Typed loading of TOML tables into frozen dataclasses, at the boundary.

:func:`from_table` maps a TOML table onto a dataclass by field name and annotation, so the
dataclass *is* the schema: field types (``float``, ``int``, ``bool``, ``str``, ``Literal``
choices, ``tuple[float, ...]``, nested dataclasses, ``tuple[Dataclass, ...]`` for arrays of
tables, ``X | None`` for optional keys) and defaults. An unknown key, a missing required key, a
wrong type or a value outside the choices raises :class:`~coexistence.errors.ScenarioError`
naming the file, the key and what was expected. Errors raised by a dataclass's own validation
(``__post_init__``) are re-raised as ScenarioError with the table's key.
"""

from __future__ import annotations

import dataclasses
import math
import types
from typing import Any, Literal, TypeVar, Union, get_args, get_origin, get_type_hints

from coexistence.errors import CoexistenceError, ScenarioError

T = TypeVar("T")


def _describe(annotation: Any) -> str:
    origin = get_origin(annotation)
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(annotation))
    if origin in (Union, types.UnionType):
        return " or ".join(_describe(a) for a in get_args(annotation))
    if origin is tuple:
        return f"an array of {_describe(get_args(annotation)[0])}"
    if dataclasses.is_dataclass(annotation) and isinstance(annotation, type):
        return f"a table ({annotation.__name__})"
    return {
        float: "a number",
        int: "an integer",
        bool: "true or false",
        str: "a string",
        type(None): "absent",
    }.get(annotation, str(annotation))


def _convert(value: Any, annotation: Any, source: str, key: str) -> Any:
    origin = get_origin(annotation)
    if origin in (Union, types.UnionType):
        options = [a for a in get_args(annotation) if a is not type(None)]
        if len(options) == 1:
            return _convert(value, options[0], source, key)
        for option in options:
            try:
                return _convert(value, option, source, key)
            except ScenarioError:
                continue
        raise ScenarioError(source, key, f"expected {_describe(annotation)}, got {value!r}")
    if origin is Literal:
        choices = get_args(annotation)
        if value not in choices:
            raise ScenarioError(source, key, f"expected {_describe(annotation)}, got {value!r}")
        return value
    if origin is tuple:
        if not isinstance(value, list):
            raise ScenarioError(source, key, f"expected {_describe(annotation)}, got {value!r}")
        item_type = get_args(annotation)[0]
        return tuple(
            _convert(item, item_type, source, f"{key}[{i}]") for i, item in enumerate(value)
        )
    if dataclasses.is_dataclass(annotation) and isinstance(annotation, type):
        if not isinstance(value, dict):
            raise ScenarioError(source, key, f"expected {_describe(annotation)}, got {value!r}")
        return from_table(annotation, value, source=source, key=key)
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ScenarioError(source, key, f"expected a number, got {value!r}")
        if not math.isfinite(value):
            raise ScenarioError(source, key, f"expected a finite number, got {value!r}")
        return float(value)
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(source, key, f"expected an integer, got {value!r}")
        return value
    if annotation is bool:
        if not isinstance(value, bool):
            raise ScenarioError(source, key, f"expected true or false, got {value!r}")
        return value
    if annotation is str:
        if not isinstance(value, str):
            raise ScenarioError(source, key, f"expected a string, got {value!r}")
        return value
    raise TypeError(f"unsupported schema annotation {annotation!r} for key {key}")


#: Field metadata marking a field that code sets and a TOML file may not.
NOT_IN_FILE = {"toml": False}


def _file_fields(cls: type) -> dict[str, dataclasses.Field[Any]]:
    return {
        f.name: f
        for f in dataclasses.fields(cls)
        if f.init and not f.name.startswith("_") and f.metadata.get("toml", True)
    }


def from_table(
    cls: type[T],
    table: dict[str, Any],
    *,
    source: str,
    key: str = "",
    code_fields: dict[str, Any] | None = None,
) -> T:
    """Build dataclass ``cls`` from a TOML ``table`` read from file ``source``.

    ``key`` is the dotted path of the table in the file (for messages); ``code_fields`` set the
    fields marked :data:`NOT_IN_FILE`.
    """
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not a dataclass")
    hints = get_type_hints(cls)
    fields = _file_fields(cls)
    unknown = sorted(set(table) - set(fields))
    if unknown:
        where = key or "top level"
        raise ScenarioError(
            source,
            key,
            f"unknown key(s) {', '.join(unknown)} in {where}; valid keys: "
            f"{', '.join(sorted(fields))}",
        )
    kwargs: dict[str, Any] = dict(code_fields or {})
    for name, f in fields.items():
        full = f"{key}.{name}" if key else name
        if name not in table:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ScenarioError(
                    source, full, f"missing required key; expected {_describe(hints[name])}"
                )
            continue
        kwargs[name] = _convert(table[name], hints[name], source, full)
    try:
        return cls(**kwargs)
    except CoexistenceError as error:
        if isinstance(error, ScenarioError):
            raise
        raise ScenarioError(source, key, str(error)) from error


def schema_lines(cls: type, prefix: str = "") -> list[str]:
    """Human-readable schema of dataclass ``cls``: one ``key: type [= default]`` per line."""
    lines = []
    hints = get_type_hints(cls)
    for f in _file_fields(cls).values():
        default = "" if f.default is dataclasses.MISSING else f" = {f.default!r}"
        lines.append(f"{prefix}{f.name}: {_describe(hints[f.name])}{default}")
    return lines


__all__ = ["from_table", "schema_lines"]
