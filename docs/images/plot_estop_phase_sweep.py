"""Plot the full-body emergency-stop phase sweep (docs/emergency_stop.md): falls, steps to stop
and time to stop over the trigger time x motion, from the campaigns' ``episodes.jsonl``, and
print the table (markdown) per motion.

    python docs/images/plot_estop_phase_sweep.py OUT.png --robot nao RUN_DIR [RUN_DIR ...]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

MOTIONS = ("0.05 m/s", "0.10 m/s", "0.15 m/s", "turning", "sideways")
STEP_COLORS = {0: "tab:green", 1: "tab:blue"}
"""Marker colour per number of steps to stop (``stop.steps_to_stop``)."""
DOUBLE_SUPPORT = {"nao": (2.9, 0.3, 0.1, 4.2), "jvrc1": (4.0, 1.0, 0.3, 8.0)}
"""Planned double supports per robot: first start (s), period (s), duration (s), end (s)."""


def _records(folders: list[Path]) -> list[dict]:
    """The episodes of every folder, one per (motion, trigger time): a later folder's wins."""
    out: dict[tuple[int, float], dict] = {}
    for folder in folders:
        for line in (folder / "episodes.jsonl").read_text().splitlines():
            r = json.loads(line)
            out[(int(r["params"]["motion"]), round(float(r["params"]["stop_time"]), 4))] = r
    return list(out.values())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("out", type=Path)
    parser.add_argument("--robot", choices=sorted(DOUBLE_SUPPORT), default="nao")
    parser.add_argument("runs", type=Path, nargs="+")
    args = parser.parse_args()
    records = _records(args.runs)
    _table(records)
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    for r in records:
        motion, t = int(r["params"]["motion"]), float(r["params"]["stop_time"])
        m = r["metrics"]
        fell = bool(m.get("fell")) or m.get("stop_mode") != "stopped"
        steps = (m.get("stop") or {}).get("steps_to_stop")
        color = "red" if fell else STEP_COLORS.get(steps, "black")
        axes[0].scatter(t, motion, marker="x" if fell else "o", s=14, c=color)
        tts = m.get("time_to_stop_s")
        if tts is not None:
            axes[1].scatter(t, tts, s=10, c=f"C{motion}", label=MOTIONS[motion])
    axes[0].set_yticks(range(len(MOTIONS)), MOTIONS)
    name = "NAO" if args.robot == "nao" else "JVRC-1"
    axes[0].set_title(
        f"full-body {name}: at rest after 0 steps (green) / 1 step (blue) / 2+ (black), "
        "fall or not stopped (red x)",
        fontsize=10,
    )
    handles, labels = axes[1].get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))
    axes[1].legend(unique.values(), unique.keys(), fontsize=8, ncol=5)
    axes[1].set_ylabel("time to stop (s)")
    first, period, length, end = DOUBLE_SUPPORT[args.robot]
    axes[1].set_xlabel("stop requested at (s); grey: the planned double supports")
    times = [float(r["params"]["stop_time"]) for r in records]
    for ax in axes:
        for start in np.arange(first, end, period):
            ax.axvspan(start, start + length, color="0.9", zorder=0)
        ax.set_xlim(min(times) - 0.02, max(times) + 0.02)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)


def _table(records: list[dict]) -> None:
    """Print one markdown row per motion: trigger times, falls, stops, time to stop."""
    print("| motion | triggers (s) | episodes | falls | not stopped | time to stop median / max "
          "(s) | MPC fallbacks max | max tilt (rad) |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    for motion, label in enumerate(MOTIONS):
        rows = [r for r in records if int(r["params"]["motion"]) == motion]
        if not rows:
            continue
        t = sorted(float(r["params"]["stop_time"]) for r in rows)
        step = np.median(np.diff(t)) if len(t) > 1 else 0.0
        m = [r["metrics"] for r in rows]
        falls = sum(bool(x.get("fell")) for x in m)
        open_ = sum(x.get("stop_mode") != "stopped" for x in m)
        tts = [x["time_to_stop_s"] for x in m if x.get("time_to_stop_s") is not None]
        fb = max(int(x.get("mpc_fallbacks") or 0) for x in m)
        tilt = max(float(x.get("max_tilt_rad") or 0.0) for x in m)
        stop = f"{np.median(tts):.2f} / {max(tts):.2f}" if tts else "-"
        print(f"| {label} | {t[0]:.2f}-{t[-1]:.2f}, every {1e3 * step:.0f} ms | {len(rows)} | "
              f"{falls} | {open_} | {stop} | {fb} | {tilt:.3f} |")  # fmt: skip


if __name__ == "__main__":
    main()
