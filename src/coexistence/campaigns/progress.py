"""Campaign progress on stderr: episodes done, failures so far and the ETA; a tqdm bar on a
terminal, plain lines (about every 5% or 30 s) otherwise."""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO


def _clock(seconds: float) -> str:
    s = round(seconds)
    return f"{s // 3600}h{s // 60 % 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


class CampaignProgress:
    """Counts finished episodes of ``total`` (``done`` already finished before, on resume)."""

    def __init__(
        self,
        name: str,
        total: int,
        done: int = 0,
        stream: TextIO | None = None,
        enabled: bool = True,
    ) -> None:
        self.name = name
        self.total = total
        self.done = done
        self.failures = 0
        self._start_done = done
        self._start = time.monotonic()
        self._stream = stream if stream is not None else sys.stderr
        self._enabled = enabled
        self._last_line = 0.0
        self._bar: Any = None
        if enabled and self._stream.isatty():
            from tqdm import tqdm

            self._bar = tqdm(
                total=total, initial=done, desc=name, unit="ep", file=self._stream, leave=False
            )

    def eta_s(self) -> float | None:
        """Seconds left at the rate of this session, None before the first episode."""
        finished = self.done - self._start_done
        if finished <= 0:
            return None
        rate = finished / max(time.monotonic() - self._start, 1e-9)
        return (self.total - self.done) / rate

    def line(self) -> str:
        eta = self.eta_s()
        return (
            f"campaign {self.name}: {self.done}/{self.total} done, {self.failures} failures, "
            f"ETA {'?' if eta is None else _clock(eta)}"
        )

    def update(self, passed: bool) -> None:
        self.done += 1
        self.failures += not passed
        if not self._enabled:
            return
        if self._bar is not None:
            self._bar.set_postfix(failures=self.failures)
            self._bar.update(1)
            return
        now = time.monotonic()
        step = max(1, self.total // 20)
        if self.done == self.total or self.done % step == 0 or now - self._last_line > 30.0:
            self._last_line = now
            print(self.line(), file=self._stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
