"""Shared helpers of the benchmarks: timing repeated calls, printing results."""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import NDArray


def timed_samples(fn: Callable[[], object], *, repeat: int, warmup: int = 5) -> NDArray[np.float64]:
    """Wall times (s) of ``repeat`` calls of ``fn`` after ``warmup`` untimed ones, (repeat,)."""
    for _ in range(warmup):
        fn()
    samples = np.empty(repeat)
    for i in range(repeat):
        start = time.perf_counter()
        fn()
        samples[i] = time.perf_counter() - start
    return samples


def time_calls(fn: Callable[[], object], *, repeat: int, warmup: int = 5) -> dict[str, float]:
    """Median and p99 (s) of :func:`timed_samples`."""
    samples = timed_samples(fn, repeat=repeat, warmup=warmup)
    return {"median": float(np.median(samples)), "p99": float(np.percentile(samples, 99))}


def percentiles_us(samples_s: NDArray[np.float64], prefix: str) -> dict[str, float]:
    """``{prefix}_median_us``, ``_p99_us`` and ``_max_us`` of samples in seconds."""
    us = 1e6 * np.asarray(samples_s, dtype=float)
    return {
        f"{prefix}_median_us": float(np.median(us)),
        f"{prefix}_p99_us": float(np.percentile(us, 99)),
        f"{prefix}_max_us": float(us.max()),
    }


def print_results(results: Mapping[str, float], *, as_json: bool, width: int = 50) -> None:
    """Print a benchmark's results as JSON or as aligned ``key value`` lines."""
    if as_json:
        print(json.dumps(dict(results), indent=2))
        return
    for key, value in results.items():
        print(f"{key:{width}s} {value:12.3f}")
