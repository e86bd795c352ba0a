"""Campaign plots, chosen by the axes: heat maps over the first two grid axes with more than
one value (the pass rate, and the median of each summarised metric per cell), a polar plot
over a direction axis (angle in rad), and a histogram of each summarised metric."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from coexistence.campaigns.campaign_file import Campaign
from coexistence.campaigns.records import EpisodeRecord
from coexistence.campaigns.statistics import metric_values


def _figure() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _label(value: Any) -> str:
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def _key(value: Any) -> str:
    return repr(value)


def heat_map_values(
    records: Sequence[EpisodeRecord],
    x: str,
    x_values: Sequence[Any],
    y: str,
    y_values: Sequence[Any],
    metric: str | None = None,
) -> np.ndarray:
    """(len(y_values), len(x_values)): the pass rate of each (x, y) cell's episodes, or with
    ``metric`` the median of its finite values; NaN for a cell without episodes (or values)."""
    xi = {_key(v): i for i, v in enumerate(x_values)}
    yi = {_key(v): i for i, v in enumerate(y_values)}
    cells: dict[tuple[int, int], list[EpisodeRecord]] = {}
    for r in records:
        i, j = yi.get(_key(r.params.get(y))), xi.get(_key(r.params.get(x)))
        if i is not None and j is not None:
            cells.setdefault((i, j), []).append(r)
    value = np.full((len(y_values), len(x_values)), np.nan)
    for (i, j), members in cells.items():
        if metric is None:
            value[i, j] = float(np.mean([r.passed for r in members]))
        else:
            finite = [v for v in metric_values(members, metric) if math.isfinite(v)]
            value[i, j] = float(np.median(finite)) if finite else np.nan
    return value


def plot_heat_map(
    records: Sequence[EpisodeRecord],
    x: str,
    x_values: Sequence[Any],
    y: str,
    y_values: Sequence[Any],
    path: Path,
    title: str,
    metric: str | None = None,
) -> Path:
    """The heat map of :func:`heat_map_values` (pass rate, or the median of ``metric``)."""
    plt = _figure()
    value = heat_map_values(records, x, x_values, y, y_values, metric)
    width = max(4.5, 1.5 + 0.45 * len(x_values))
    fig, ax = plt.subplots(figsize=(width, max(2.5, 1.4 + 0.4 * len(y_values))))
    if metric is None:
        image = ax.imshow(value, vmin=0.0, vmax=1.0, cmap="RdYlGn", origin="lower", aspect="auto")
    else:
        image = ax.imshow(value, cmap="viridis", origin="lower", aspect="auto")
    norm = image.norm
    for i in range(len(y_values)):
        for j in range(len(x_values)):
            if math.isfinite(value[i, j]):
                text = f"{value[i, j]:.2f}" if metric is None else f"{value[i, j]:.3g}"
                dark = metric is not None and float(norm(value[i, j])) < 0.5  # viridis: dark
                ax.text(j, i, text, ha="center", va="center", fontsize=6,
                        color="w" if dark else "k")  # fmt: skip
    ax.set_xticks(range(len(x_values)), [_label(v) for v in x_values], rotation=45)
    ax.set_yticks(range(len(y_values)), [_label(v) for v in y_values])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title(title, fontsize=9)
    fig.colorbar(image, ax=ax, label="pass rate" if metric is None else f"median {metric}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_polar(
    records: Sequence[EpisodeRecord], direction: str, metric: str | None, path: Path, title: str
) -> Path:
    """Failure rate per direction (rad) and, if given, the median of ``metric`` per direction."""
    plt = _figure()
    groups: dict[float, list[EpisodeRecord]] = {}
    for r in records:
        value = r.params.get(direction)
        if isinstance(value, int | float) and not isinstance(value, bool):
            groups.setdefault(round(float(value), 9), []).append(r)
    angles = np.array(sorted(groups))
    fail = np.array([np.mean([not r.passed for r in groups[a]]) for a in angles])
    fig = plt.figure(figsize=(5, 5))
    ax = fig.add_subplot(projection="polar")
    closed = np.append(angles, angles[:1] + 2 * math.pi) if angles.size else angles
    ax.plot(closed, np.append(fail, fail[:1]) if fail.size else fail, "r.-", label="failure rate")
    if metric is not None:
        medians = []
        for a in angles:
            v = metric_values(groups[a], metric)
            medians.append(float(np.median(v)) if v else math.nan)
        m = np.array(medians)
        ax.plot(closed, np.append(m, m[:1]) if m.size else m, "b.-", label=f"median {metric}")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="lower left", fontsize=7, bbox_to_anchor=(-0.1, -0.15))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_histogram(records: Sequence[EpisodeRecord], metric: str, path: Path, title: str) -> Path:
    """Histogram of ``metric`` over passed and failed episodes."""
    plt = _figure()
    ok = metric_values([r for r in records if r.passed], metric)
    bad = metric_values([r for r in records if not r.passed], metric)
    values = [v for v in ok + bad if math.isfinite(v)]
    fig, ax = plt.subplots(figsize=(5, 3.2))
    if values:
        lo, hi = min(values), max(values)
        if hi - lo <= 1e-9 * max(1.0, abs(hi)):  # one value: one bar around it
            pad = max(0.05 * abs(hi), 1e-6)
            lo, hi = lo - pad, hi + pad
        bins = np.linspace(lo, hi, min(30, max(5, len(values) // 3)) + 1)
        ax.hist(
            [[v for v in ok if math.isfinite(v)], [v for v in bad if math.isfinite(v)]],
            bins=bins,
            stacked=True,
            color=["tab:green", "tab:red"],
            label=["passed", "failed"],
        )
        ax.legend(fontsize=7)
    ax.set_xlabel(metric)
    ax.set_ylabel("episodes")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def campaign_plots(campaign: Campaign, records: Sequence[EpisodeRecord], out: Path) -> list[Path]:
    """The plots the campaign's axes call for, written into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    varied = [a for a in campaign.grid if len(a.values) > 1]
    if len(varied) >= 2:
        x, y = varied[0], varied[1]
        if len(y.values) > len(x.values):  # the longer axis across the page
            x, y = y, x
        # the pass rate, then the median of each summarised metric
        for metric in (None, *campaign.metrics):
            suffix = "" if metric is None else "_" + metric.replace(".", "_")
            title = "pass rate" if metric is None else f"median {metric}"
            written.append(
                plot_heat_map(
                    records, x.name, x.values, y.name, y.values,
                    out / f"heat_map_{x.name}_{y.name}{suffix}.png",
                    f"{campaign.name}: {title}", metric=metric,
                )
            )  # fmt: skip
    direction = campaign.direction_axis
    if direction is not None:
        metric = campaign.metrics[0] if campaign.metrics else None
        written.append(
            plot_polar(
                records,
                direction.name,
                metric,
                out / f"polar_{direction.name}.png",
                f"{campaign.name} over {direction.name} (rad)",
            )
        )
    for metric in campaign.metrics:
        safe = metric.replace(".", "_")
        written.append(
            plot_histogram(records, metric, out / f"hist_{safe}.png", f"{campaign.name}: {metric}")
        )
    return written
