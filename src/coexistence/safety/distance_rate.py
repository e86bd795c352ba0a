"""Rate of change of ``d_uo`` from its recent history (thesis sec. 4.3.1, evasion).

"The condition on the time derivative of d_uo can be implemented by looking at variations of
this quantity over a small time interval." The estimate is the finite difference between the
newest sample and the newest sample at least ``window`` seconds older (or the oldest kept,
if the history is shorter):

    d_uo_rate(t_k) = (d_uo(t_k) - d_uo(t_j)) / (t_k - t_j),  t_j = max{t_i : t_k - t_i >= window}.
"""

from __future__ import annotations

from collections import deque

from coexistence.errors import require_positive


class DistanceRateEstimator:
    """Finite-difference estimate of ``d_uo_rate`` (m/s) over a window (s).

    Args:
        window: length of the interval over which the variation is taken, s (> 0).
    """

    __slots__ = ("_samples", "window")

    def __init__(self, window: float = 0.1) -> None:
        require_positive("rate window", window)
        self.window = float(window)
        self._samples: deque[tuple[float, float]] = deque()

    def update(self, t: float, d_uo: float) -> float | None:
        """Add the sample ``(t [s], d_uo [m])`` and return the rate in m/s.

        Returns ``None`` while only one sample is known. Times must increase (the input monitor
        discards out-of-order samples before they get here).
        """
        samples = self._samples
        samples.append((t, d_uo))
        window = self.window
        while len(samples) > 2 and t - samples[1][0] >= window:
            samples.popleft()
        if len(samples) < 2:
            return None
        t0, d0 = samples[0]
        return (d_uo - d0) / (t - t0)

    def reset(self) -> None:
        """Forget the history (e.g. after a gap longer than the input timeout)."""
        self._samples.clear()
