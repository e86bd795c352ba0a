"""The largest push recovered per direction, from full-body push-sweep campaigns.

Reads the ``episodes.jsonl`` of campaigns over direction x force x push time (the shipped
``push_sweep`` (JVRC-1) and ``push_sweep_nao``: each episode a walk with one push of ``force``
held ``duration`` in world direction ``direction``, judged by metrics.json ``fell``) and
reports, per direction, two figures of the largest impulse recovered (N s, and the CoM velocity
jump impulse / mass, m/s):

- **at every phase**: the largest force such that this force and every smaller one were
  recovered at every push time tried (the guaranteed figure);
- **at some phase**: the largest force recovered at one push time at least.

Usage::

    python -m coexistence.sim.push_sweep_report --plot docs/campaigns/push_sweep_polar.png \\
        nao=/tmp/sweep_nao jvrc1=/tmp/sweep_jvrc1

prints a Markdown table and writes a polar plot of the velocity jumps (both robots, with the
peers' figures as circles: :data:`PEERS`).
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from coexistence.errors import ParameterError
from coexistence.robots import get_robot

PEERS = (
    ("iCub walking, sim.: 150 N x 0.05 s on 33 kg", 150.0 * 0.05 / 33.0),
    ("HRP-4 IS-MPC + step timing, sim.: 55 N x 0.1 s on 39 kg", 55.0 * 0.1 / 39.0),
)
"""(label, CoM velocity jump m/s) of published push recoveries: a walking iCub in simulation
rejects 150 N for 0.05 s; an IS-MPC HRP-4 with step timing adaptation in simulation 40-55 N for
0.1 s (the masses are the robots' nominal ones, for the velocity jump)."""


@dataclass(frozen=True)
class DirectionLimit:
    """Largest push recovered in one direction (world, rad; 0 = pushed towards +x).

    Attributes:
        every_phase_n, some_phase_n: the largest force (N) recovered at every push time
            (with every smaller force) / at some push time (0 if none).
        tried_max_n: the largest force tried.
        episodes, falls: episodes in this direction, and how many fell.
    """

    direction: float
    every_phase_n: float
    some_phase_n: float
    tried_max_n: float
    episodes: int
    falls: int


def read_episodes(folder: Path) -> list[dict[str, object]]:
    """The episode records (JSON objects) of a campaign output ``folder``."""
    path = folder / "episodes.jsonl"
    if not path.is_file():
        raise ParameterError(f"no episodes.jsonl in {folder}")
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def direction_limits(episodes: Sequence[dict[str, object]]) -> list[DirectionLimit]:
    """Per direction, the largest force recovered (module docstring); episodes that errored
    count as falls."""
    cells: dict[float, dict[float, list[bool]]] = {}
    for e in episodes:
        params = e["params"]
        metrics = e.get("metrics") or {}
        assert isinstance(params, dict) and isinstance(metrics, dict)
        recovered = e.get("error") is None and metrics.get("fell") is False
        d = round(float(params["direction"]), 9)
        cells.setdefault(d, {}).setdefault(float(params["force"]), []).append(recovered)
    out = []
    for d in sorted(cells):
        forces = cells[d]
        every = 0.0
        for f in sorted(forces):
            if not all(forces[f]):
                break
            every = f
        some = max((f for f, ok in forces.items() if any(ok)), default=0.0)
        n = sum(len(v) for v in forces.values())
        falls = sum(not ok for v in forces.values() for ok in v)
        out.append(DirectionLimit(d, every, some, max(forces), n, falls))
    return out


def markdown_table(
    limits: dict[str, list[DirectionLimit]], duration: float, masses: dict[str, float]
) -> str:
    """One row per direction, two columns per robot (every / some phase: N s and m/s)."""
    names = list(limits)
    head = "| direction (world) | " + " | ".join(
        f"{n}: every phase | {n}: some phase" for n in names
    )
    rule = "|---|" + "---|---|" * len(names)
    rows = [head + " |", rule]
    directions = [x.direction for x in limits[names[0]]]
    for i, d in enumerate(directions):
        cells = [f"{math.degrees(d):.0f} deg"]
        for n in names:
            x = limits[n][i]
            for force in (x.every_phase_n, x.some_phase_n):
                impulse = force * duration
                mark = "+" if force >= x.tried_max_n else ""
                cells.append(f"{impulse:.1f}{mark} N s ({impulse / masses[n]:.2f} m/s)")
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


def plot_limits(
    limits: dict[str, list[DirectionLimit]],
    duration: float,
    masses: dict[str, float],
    path: Path,
) -> Path:
    """Polar plot of the velocity jump recovered at every phase per direction, per robot,
    with :data:`PEERS` as circles."""
    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="polar")
    for name, rows in limits.items():
        a = np.array([x.direction for x in rows])
        every = np.array([x.every_phase_n for x in rows]) * duration / masses[name]
        some = np.array([x.some_phase_n for x in rows]) * duration / masses[name]
        closed = np.append(a, a[0] + 2 * math.pi)
        line = ax.plot(closed, np.append(every, every[0]), ".-", label=f"{name}: every phase")
        ax.plot(closed, np.append(some, some[0]), ":", color=line[0].get_color(),
                label=f"{name}: some phase")  # fmt: skip
    circle = np.linspace(0.0, 2 * math.pi, 100)
    for (label, dv), style in zip(PEERS, ("k--", "k-."), strict=True):
        ax.plot(circle, np.full_like(circle, dv), style, linewidth=0.8, label=label)
    ax.set_title("largest push recovered: CoM velocity jump (m/s), world direction\n"
                 "0 deg = pushed forwards (+x), 90 deg = to the left", fontsize=9)  # fmt: skip
    ax.legend(loc="lower left", fontsize=7, bbox_to_anchor=(-0.15, -0.25))
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", help="robot=campaign output folder")
    parser.add_argument("--duration", type=float, default=0.1, help="push duration (s)")
    parser.add_argument("--plot", type=Path, help="polar plot to write (PNG)")
    args = parser.parse_args(argv)
    limits, masses = {}, {}
    for run in args.runs:
        name, _, folder = run.partition("=")
        if not folder:
            raise ParameterError(f"expected robot=folder, got {run!r}")
        limits[name] = direction_limits(read_episodes(Path(folder)))
        masses[name] = get_robot(name).mass
    print(markdown_table(limits, args.duration, masses))
    for name, rows in limits.items():
        print(f"{name}: {sum(x.episodes for x in rows)} episodes, "
              f"{sum(x.falls for x in rows)} falls")  # fmt: skip
    if args.plot is not None:
        print(f"wrote {plot_limits(limits, args.duration, masses, args.plot)}")


if __name__ == "__main__":
    main()
