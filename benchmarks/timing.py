"""Shared timing helper for the benchmarks: medians and 99th percentiles of repeated calls."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np


def time_calls(fn: Callable[[], object], *, repeat: int, warmup: int = 5) -> dict[str, float]:
    """Run ``fn`` ``warmup + repeat`` times; return median and p99 of the timed calls (s)."""
    for _ in range(warmup):
        fn()
    samples = np.empty(repeat)
    for i in range(repeat):
        start = time.perf_counter()
        fn()
        samples[i] = time.perf_counter() - start
    return {"median": float(np.median(samples)), "p99": float(np.percentile(samples, 99))}
