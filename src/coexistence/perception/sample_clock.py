"""The sample clock of a periodic sensor read by a control loop.

A sensor at ``rate`` Hz samples at the multiples of its period ``1 / rate`` (s); a loop ticking
at its own period reads a new sample at the first tick at or after each of them. Scheduling the
next sample one period after the tick that read the last one instead would drift to the loop's
quantisation (a 30 Hz sensor read by a 100 Hz loop would give a sample every 40 ms: 25 Hz).
"""

from __future__ import annotations

import math

#: Times this close to a multiple of the period count as on it (s; the loop's float clock).
CLOCK_TOLERANCE = 1e-9


def next_sample_time(t: float, period: float) -> float:
    """The sensor's next sample time (s) after a sample read at ``t`` (s): the first multiple
    of ``period`` (s, > 0) after ``t``."""
    return (math.floor((t + CLOCK_TOLERANCE) / period) + 1.0) * period


__all__ = ["CLOCK_TOLERANCE", "next_sample_time"]
