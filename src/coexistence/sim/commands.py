"""Scripted high-level commands: reference velocities that change at given times."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from coexistence.errors import ParameterError
from coexistence.gait.locomotion import VelocityReference


@dataclass(frozen=True)
class VelocityCommand:
    """``[[commands]]``: from ``time`` (s) on, track (vx, vy) (m/s, robot frame), omega (rad/s)."""

    time: float
    vx: float = 0.0
    vy: float = 0.0
    omega: float = 0.0

    def __post_init__(self) -> None:
        if self.time < 0.0:
            raise ParameterError(f"command time must be >= 0 s, got {self.time}")

    @property
    def reference(self) -> VelocityReference:
        return VelocityReference(self.vx, self.vy, self.omega)


class CommandSchedule:
    """Piecewise-constant reference velocities; zero before the first command."""

    def __init__(self, commands: Sequence[VelocityCommand]) -> None:
        ordered = list(commands)
        times = np.array([c.time for c in ordered], dtype=float)
        if np.any(np.diff(times) <= 0.0):
            raise ParameterError(f"command times must be strictly increasing, got {times}")
        self._times = times
        self._references = [c.reference for c in ordered]
        self._zero = VelocityReference()

    def at(self, t: float) -> VelocityReference:
        """The reference in force at time ``t`` (s)."""
        i = int(np.searchsorted(self._times, t, side="right")) - 1
        return self._zero if i < 0 else self._references[i]
