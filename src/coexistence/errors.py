"""The library's exception hierarchy.

Every error raised for bad user input derives from :class:`CoexistenceError`, and its message
says what was expected and what arrived. ``assert`` is kept for internal invariants only.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np


class CoexistenceError(Exception):
    """Base class of every error raised by this library."""


class ParameterError(CoexistenceError, ValueError):
    """A parameter is out of range, inconsistent with another, or not finite."""


class ScenarioError(CoexistenceError):
    """A scenario file is malformed: names the file, the key and what was expected."""

    def __init__(self, path: str, key: str, message: str) -> None:
        self.path = path
        self.key = key
        super().__init__(f"{path}: [{key}] {message}" if key else f"{path}: {message}")


class SensorInputError(CoexistenceError, ValueError):
    """A perception input is NaN, infinite, out of physical range, stale or out of order."""


class PlanningError(CoexistenceError):
    """A plan cannot be built from the given inputs (e.g. an empty footstep plan)."""


class LifecycleError(CoexistenceError, RuntimeError):
    """A method was called before its precondition was met, or an illegal transition."""


class UnknownChoiceError(CoexistenceError, KeyError):
    """A name (robot, scenario, generator, ...) is not one of the valid choices."""

    def __init__(self, what: str, got: str, choices: Iterable[str]) -> None:
        self.choices = tuple(sorted(choices))
        super().__init__(f"unknown {what} {got!r}; valid choices: {', '.join(self.choices)}")

    def __str__(self) -> str:  # KeyError would repr() the message otherwise
        return str(self.args[0])


def require_finite(name: str, value: Any) -> None:
    """Raise :class:`ParameterError` unless ``value`` (scalar or array) is entirely finite."""
    array = np.asarray(value, dtype=float)
    if not np.isfinite(array).all():
        raise ParameterError(f"{name} must be finite, got {value!r}")


def finite_vector(name: str, value: Any, size: int) -> np.ndarray:
    """``value`` as a read-only float array of shape (size,); :class:`ParameterError` naming
    ``name`` if its shape differs or it is not finite."""
    array = np.array(value, dtype=float)
    if array.shape != (size,):
        raise ParameterError(f"{name} must have shape ({size},), got {array.shape}")
    if not np.isfinite(array).all():
        raise ParameterError(f"{name} must be finite, got {array}")
    array.setflags(write=False)
    return array


def require_positive(name: str, value: float) -> None:
    """Raise :class:`ParameterError` unless ``value`` is a finite number > 0."""
    if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0.0:
        raise ParameterError(f"{name} must be a finite number > 0, got {value!r}")


def require_non_negative(name: str, value: float) -> None:
    """Raise :class:`ParameterError` unless ``value`` is a finite number >= 0."""
    if not isinstance(value, int | float) or not math.isfinite(value) or value < 0.0:
        raise ParameterError(f"{name} must be a finite number >= 0, got {value!r}")
