"""Tracks of the closest moving object, from the perception observations (for evasion)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from coexistence.world.motion import Track

FloatArray = NDArray[np.float64]


class ClosestObjectTracker:
    """Keeps a sliding-window :class:`Track` of the closest person (mutable).

    The track restarts when the closest person changes. ``window`` is in s.
    """

    def __init__(self, window: float = 1.0) -> None:
        self.window = window
        self._who = -2
        self._times: list[float] = []
        self._positions: list[FloatArray] = []

    def update(self, t: float, who: int, position: FloatArray | None) -> None:
        """Add the observation of person ``who`` at ``t`` (s); -1 or None clears the track."""
        if position is None or who < 0:
            self._who, self._times, self._positions = -2, [], []
            return
        if who != self._who:
            self._who, self._times, self._positions = who, [], []
        if self._times and t <= self._times[-1]:
            return
        self._times.append(t)
        self._positions.append(np.asarray(position, dtype=float))
        while self._times and self._times[0] < t - self.window:
            self._times.pop(0)
            self._positions.pop(0)

    @property
    def track(self) -> Track | None:
        """The current track (None without observations)."""
        if not self._times:
            return None
        return Track(np.array(self._times), np.array(self._positions))
