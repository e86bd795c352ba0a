"""Plot the full-body emergency-stop phase sweep (docs/emergency_stop.md): falls and time to
stop over the trigger time x motion, from the campaigns' ``episodes.jsonl``.

    python docs/images/plot_estop_phase_sweep.py OUT.png RUN_DIR [RUN_DIR ...]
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


def _records(folders: list[Path]) -> list[dict]:
    out = []
    for folder in folders:
        for line in (folder / "episodes.jsonl").read_text().splitlines():
            out.append(json.loads(line))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("out", type=Path)
    parser.add_argument("runs", type=Path, nargs="+")
    args = parser.parse_args()
    records = _records(args.runs)
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    for r in records:
        motion, t = int(r["params"]["motion"]), float(r["params"]["stop_time"])
        m = r["metrics"]
        fell = bool(m.get("fell")) or m.get("stop_mode") != "stopped"
        axes[0].scatter(t, motion, marker="x" if fell else "o", s=14,
                        c="red" if fell else "tab:green")  # fmt: skip
        tts = m.get("time_to_stop_s")
        if tts is not None:
            axes[1].scatter(t, tts, s=10, c=f"C{motion}", label=MOTIONS[motion])
    axes[0].set_yticks(range(len(MOTIONS)), MOTIONS)
    axes[0].set_title("full-body NAO: stop at rest (o) or fall / not stopped (x)")
    handles, labels = axes[1].get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))
    axes[1].legend(unique.values(), unique.keys(), fontsize=8, ncol=5)
    axes[1].set_ylabel("time to stop (s)")
    axes[1].set_xlabel(
        "stop requested at (s); grey: planned double support (gait cycle 0.6 s: two steps "
        "of 0.2 s single + 0.1 s double support)"
    )
    for ax in axes:  # the planned double supports (grey): [2.9 + 0.3 k, 3.0 + 0.3 k] s
        for start in np.arange(2.9, 4.2, 0.3):
            ax.axvspan(start, start + 0.1, color="0.9", zorder=0)
        ax.set_xlim(2.98, 4.22)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)


if __name__ == "__main__":
    main()
