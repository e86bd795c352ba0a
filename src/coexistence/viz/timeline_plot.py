"""Plot of a supervisor timeline: state, active behaviors and d_uo against time.

Three stacked panels sharing the time axis (s): the robot state (step plot), one bar per
active behavior, and ``d_uo`` (m) with the thresholds of sec. 4.4 (and the per-tick stop
distance when the separation mode makes it vary).
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt

from coexistence.safety.script import Timeline
from coexistence.safety.states import Behavior, RobotState

_STATES = list(RobotState)
_BEHAVIORS = list(Behavior)


def plot_timeline(timeline: Timeline, path: str | Path) -> Path:
    """Draw ``timeline`` to the image file ``path`` (format from its suffix); return the path."""
    path = Path(path)
    times = [s.time for s in timeline.samples]
    fig, (ax_state, ax_beh, ax_d) = plt.subplots(
        3, 1, sharex=True, figsize=(11, 7), gridspec_kw={"height_ratios": [1.2, 1.6, 1.4]}
    )
    ax_state.step(times, [_STATES.index(s.state) for s in timeline.samples], where="post")
    ax_state.set_yticks(range(len(_STATES)), [s.value for s in _STATES])
    ax_state.set_ylabel("state")
    ax_state.set_title(f"safety supervisor timeline: {timeline.name}")
    ax_state.grid(True, alpha=0.3)

    for row, behavior in enumerate(_BEHAVIORS):
        spans = _spans(times, [behavior in s.behaviors for s in timeline.samples])
        color = "tab:red" if behavior.is_override else "tab:blue"
        ax_beh.broken_barh(spans, (row - 0.4, 0.8), facecolors=color)
    ax_beh.set_yticks(range(len(_BEHAVIORS)), [b.value for b in _BEHAVIORS])
    ax_beh.set_ylim(-0.6, len(_BEHAVIORS) - 0.4)
    ax_beh.set_ylabel("behaviors")
    ax_beh.grid(True, axis="x", alpha=0.3)

    d_uo = [
        s.d_uo if s.d_uo is not None and math.isfinite(s.d_uo) else math.nan
        for s in timeline.samples
    ]
    ax_d.plot(times, d_uo, color="black", label="d_uo")
    th = timeline.thresholds
    names_at: dict[float, list[str]] = {}
    for name, value in (
        ("d_stop", th.d_stop),
        ("d_evasion", th.d_evasion),
        ("d_footstep", th.d_footstep),
        ("d_scale", th.scale_distance),
        ("d_track", th.d_track),
    ):
        names_at.setdefault(value, []).append(name)
    for value, names in names_at.items():
        ax_d.axhline(value, linestyle="--", linewidth=0.9, color="tab:gray")
        ax_d.annotate(" = ".join(names), (times[0] if times else 0.0, value), fontsize=7)
    d_stop = [s.d_stop for s in timeline.samples]
    if d_stop and max(d_stop) > min(d_stop):
        ax_d.plot(times, d_stop, color="tab:red", linewidth=0.9, label="d_stop (S_p)")
    finite = [v for v in d_uo if math.isfinite(v)]
    top = 1.1 * max([th.d_track, *finite]) if finite else 1.3 * th.d_track
    ax_d.set_ylim(0.0, top)
    ax_d.set_ylabel("distance [m]")
    ax_d.set_xlabel("time [s]")
    ax_d.legend(loc="upper right", fontsize=8)
    ax_d.grid(True, alpha=0.3)

    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _spans(times: list[float], active: list[bool]) -> list[tuple[float, float]]:
    """(start, width) of each run of ``True``, in s; a run lasts until the next sample."""
    spans = []
    start = None
    for i, on in enumerate(active):
        if on and start is None:
            start = times[i]
        elif not on and start is not None:
            spans.append((start, times[i] - start))
            start = None
    if start is not None and times:
        end = times[-1] + (times[-1] - times[-2] if len(times) > 1 else 0.0)
        spans.append((start, end - start))
    return spans
