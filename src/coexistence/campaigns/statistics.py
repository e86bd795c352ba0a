"""Summary statistics of a campaign: rates with Wilson 95% intervals, metric percentiles.

Wilson score interval for k successes in n trials (Wilson 1927), with z = 1.959964 (95%)::

    p = k / n,  centre = (p + z^2 / 2n) / (1 + z^2 / n),
    half = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / 4n^2)

It stays inside [0, 1] and is informative at k = 0 or k = n, where the normal approximation
collapses to a point. Percentiles are numpy's linear interpolation (``method="linear"``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from coexistence.campaigns.records import EpisodeRecord
from coexistence.campaigns.verdicts import lookup
from coexistence.errors import ParameterError

#: z of a two-sided 95% interval.
Z95 = 1.959963984540054
#: Percentiles reported for each chosen metric.
PERCENTILES = (5.0, 50.0, 95.0)


def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval (lower, upper) of the rate k / n; (0, 1) when n = 0."""
    if n < 0 or not 0 <= k <= max(n, 0):
        raise ParameterError(f"need 0 <= k <= n, got k = {k}, n = {n}")
    if n == 0:
        return 0.0, 1.0
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1.0 - p) / n + z * z / (4 * n * n))
    low = 0.0 if k == 0 else max(0.0, centre - half)  # exact ends: no rounding residue
    high = 1.0 if k == n else min(1.0, centre + half)
    return low, high


@dataclass(frozen=True)
class Rate:
    """``k`` of ``n`` episodes, the rate and its Wilson 95% interval."""

    name: str
    k: int
    n: int
    rate: float | None
    low: float
    high: float

    @classmethod
    def of(cls, name: str, k: int, n: int) -> Rate:
        low, high = wilson_interval(k, n)
        return cls(name, k, n, k / n if n else None, low, high)


@dataclass(frozen=True)
class MetricStats:
    """Distribution of one metric over the episodes that report it as a number."""

    key: str
    n: int
    min: float | None
    p5: float | None
    p50: float | None
    p95: float | None
    max: float | None
    mean: float | None

    @classmethod
    def of(cls, key: str, values: Sequence[float]) -> MetricStats:
        v = np.asarray(values, dtype=float)
        v = v[np.isfinite(v)]
        if v.size == 0:
            return cls(key, 0, None, None, None, None, None, None)
        p5, p50, p95 = (float(x) for x in np.percentile(v, PERCENTILES))
        return cls(key, int(v.size), float(v.min()), p5, p50, p95, float(v.max()), float(v.mean()))


def metric_values(records: Sequence[EpisodeRecord], key: str) -> list[float]:
    """The numeric values of metrics key ``key`` (dotted; booleans count as 0/1)."""
    out = []
    for r in records:
        found, value = lookup(r.metrics, key)
        if found and isinstance(value, bool | int | float) and value is not None:
            out.append(float(value))
    return out


@dataclass(frozen=True)
class CampaignSummary:
    """What ``summary.json`` holds and the printed table shows."""

    campaign: str
    description: str
    scenario: str
    executor: str
    workers: int
    n_episodes: int
    n_errors: int
    passed: Rate
    verdicts: tuple[Rate, ...]
    metrics: tuple[MetricStats, ...]
    wall_time_s: float
    episode_wall_time_s: MetricStats
    errors: tuple[tuple[int, str], ...]
    n_run: int | None = None
    """Episodes run by this invocation in ``wall_time_s`` (the rest were resumed); None: all."""

    def to_json(self) -> dict[str, object]:
        out = asdict(self)
        out["errors"] = [{"index": i, "error": e} for i, e in self.errors]
        return out

    def table(self) -> str:
        """The printed table: rates with Wilson 95% intervals, then metric percentiles."""
        rate_w = max([len("passed"), *(len(v.name) for v in self.verdicts)]) + 2
        run = self.n_episodes if self.n_run is None else self.n_run
        resumed = "" if run == self.n_episodes else f" ({self.n_episodes - run} resumed)"
        rate = (
            f"{60.0 * run / max(self.wall_time_s, 1e-9):.1f} episodes/min"
            if run
            else "none run now"
        )
        lines = [
            f"campaign {self.campaign}: {self.n_episodes} episodes{resumed}, {self.n_errors} "
            f"errors, {self.wall_time_s:.1f} s on {self.workers} {self.executor} worker(s) "
            f"({rate})",
            f"{'verdict':{rate_w}s} {'k/n':>9s} {'rate':>6s}  95% CI (Wilson)",
        ]
        for r in (self.passed, *self.verdicts):
            shown = "-" if r.rate is None else f"{r.rate:.3f}"
            lines.append(
                f"{r.name:{rate_w}s} {f'{r.k}/{r.n}':>9s} {shown:>6s}  [{r.low:.3f}, {r.high:.3f}]"
            )
        if self.metrics:
            key_w = max(len("metric"), *(len(m.key) for m in self.metrics)) + 2
            lines.append(
                f"{'metric':{key_w}s} {'n':>5s} {'min':>9s} {'p5':>9s} {'p50':>9s} "
                f"{'p95':>9s} {'max':>9s}"
            )
            for m in self.metrics:
                cells = [m.min, m.p5, m.p50, m.p95, m.max]
                shown = " ".join(f"{'-':>9s}" if c is None else f"{c:9.4g}" for c in cells)
                lines.append(f"{m.key:{key_w}s} {m.n:5d} {shown}")
        for index, error in self.errors[:5]:
            lines.append(f"episode {index} error: {error.splitlines()[0]}")
        return "\n".join(lines)


def summarize(
    records: Sequence[EpisodeRecord],
    *,
    campaign: str,
    description: str,
    scenario: str,
    metrics: Sequence[str],
    executor: str,
    workers: int,
    wall_time_s: float,
    n_run: int | None = None,
) -> CampaignSummary:
    """The summary of a campaign's records; ``n_run`` of them were run in ``wall_time_s`` (s)
    by this invocation (None: all of them)."""
    names: list[str] = []
    for r in records:
        names.extend(v.name for v in r.verdicts if v.name not in names)
    verdicts = []
    for name in names:
        outcomes = [v.passed for r in records for v in r.verdicts if v.name == name]
        verdicts.append(Rate.of(name, sum(outcomes), len(outcomes)))
    errors = tuple((r.index, r.error) for r in records if r.error is not None)
    return CampaignSummary(
        campaign=campaign,
        description=description,
        scenario=scenario,
        executor=executor,
        workers=workers,
        n_episodes=len(records),
        n_errors=len(errors),
        passed=Rate.of("passed", sum(r.passed for r in records), len(records)),
        verdicts=tuple(verdicts),
        metrics=tuple(MetricStats.of(k, metric_values(records, k)) for k in metrics),
        wall_time_s=wall_time_s,
        episode_wall_time_s=MetricStats.of("wall_time_s", [r.wall_time_s for r in records]),
        errors=errors,
        n_run=n_run,
    )
