"""Per-cell table and heat map of an `encounters` campaign run (docs/evasion.md, issue #15).

    coexistence campaign encounters --out OUT --workers 1
    python docs/scripts/encounters_report.py OUT/episodes.jsonl --image docs/images/encounters.png

Prints markdown: the counts over all runs, then per motion model and number of people a table
of approach angle (rows, deg) x person speed (columns, m/s) with the minimum separation (m,
clearance robot disc - person discs, true positions) and the stop outcome of the run:

    E  evaded: the robot executed an evasion and nobody touched it
    S  stood: no maneuver was feasible (or none needed); nobody touched it
    C  contact with the robot at standstill (the walker walked into it; E2, operator release)
    M  contact while the robot moved (a failure)
    D  ended stopped with its release condition met (a deadlock; a failure)
    F  fell (a failure)
    !  the episode raised an error
"""

from __future__ import annotations

import argparse
import json
import math
from collections import Counter
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def outcome(record: dict) -> str:
    if record.get("error"):
        return "!"
    m = record["metrics"]
    if m.get("fell"):
        return "F"
    if m.get("contact_while_moving"):
        return "M"
    if m.get("ended_stopped_clear"):
        return "D"
    if m.get("contact_at_standstill"):
        return "C"
    return "E" if m.get("evasions", 0) > 0 else "S"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("episodes", type=Path)
    parser.add_argument("--image", type=Path, default=None)
    args = parser.parse_args()
    rows = [json.loads(line) for line in args.episodes.read_text().splitlines() if line]
    cells: dict[tuple[str, int, int, float], tuple[float | None, str]] = {}
    for r in rows:
        p = r["params"]
        key = (p["motion"], int(p["people"]), round(math.degrees(p["angle"])), p["speed"])
        sep = r["metrics"].get("min_separation_overall_m") if not r.get("error") else None
        cells[key] = (sep, outcome(r))
    counts = Counter(o for _, o in cells.values())
    print(f"{len(cells)} runs: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    for motion in sorted({k[0] for k in cells}):
        sub = Counter(o for k, (_, o) in cells.items() if k[0] == motion)
        print(f"- {motion}: " + ", ".join(f"{k} {v}" for k, v in sorted(sub.items())))
    speeds = sorted({k[3] for k in cells})
    angles = sorted({k[2] for k in cells})
    for motion in sorted({k[0] for k in cells}):
        for people in sorted({k[1] for k in cells}):
            print(
                f"\n**{motion}, {people} {'person' if people == 1 else 'people'}**"
                " (min separation m / outcome)\n"
            )
            print("| angle | " + " | ".join(f"{s} m/s" for s in speeds) + " |")
            print("|---:|" + "---|" * len(speeds))
            for a in angles:
                out = []
                for s in speeds:
                    sep, o = cells.get((motion, people, a, s), (None, "-"))
                    out.append(f"{sep:+.2f} {o}" if sep is not None else o)
                print(f"| {a} | " + " | ".join(out) + " |")
    if args.image is not None:
        plot(cells, angles, speeds, args.image)


def plot(cells, angles, speeds, path: Path) -> None:
    motions = sorted({k[0] for k in cells})
    peoples = sorted({k[1] for k in cells})
    fig, axes = plt.subplots(
        len(motions),
        len(peoples),
        figsize=(4.2 * len(peoples), 3.2 * len(motions)),
        squeeze=False,
        sharex=True,
        sharey=True,
    )
    image = None
    for i, motion in enumerate(motions):
        for j, people in enumerate(peoples):
            ax = axes[i][j]
            grid = np.full((len(speeds), len(angles)), np.nan)
            for a_i, a in enumerate(angles):
                for s_i, s in enumerate(speeds):
                    sep, o = cells.get((motion, people, a, s), (None, "-"))
                    if sep is not None:
                        grid[s_i, a_i] = sep
                    if o in "EMDCF!S":
                        color = "red" if o in "MDF!" else "black"
                        ax.text(a_i, s_i, o, ha="center", va="center", fontsize=6, color=color)
            image = ax.imshow(
                grid, origin="lower", aspect="auto", cmap="RdYlGn", vmin=-0.4, vmax=1.0
            )
            ax.set_title(f"{motion}, {people} {'person' if people == 1 else 'people'}", fontsize=9)
            ax.set_xticks(range(0, len(angles), 3), [str(a) for a in angles[::3]], fontsize=7)
            ax.set_yticks(range(len(speeds)), [str(s) for s in speeds], fontsize=7)
            if i == len(motions) - 1:
                ax.set_xlabel("approach angle of person 0 (deg)", fontsize=8)
            if j == 0:
                ax.set_ylabel("person speed (m/s)", fontsize=8)
    fig.colorbar(image, ax=axes, shrink=0.8, label="min separation (m)")
    fig.suptitle(
        "encounters: NAO-class reduced model, predicted evasion with the S_p test", fontsize=10
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
