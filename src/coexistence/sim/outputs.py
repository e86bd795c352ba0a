"""Write a run's outputs to a folder: ``metrics.json``, ``trajectory.npz`` and PNG plots."""

from __future__ import annotations

import json
from pathlib import Path

from coexistence.sim.runner import RunResult
from coexistence.viz.gait_plots import plot_com_zmp_time, plot_top_view
from coexistence.viz.timeline_plot import plot_timeline


def write_outputs(result: RunResult, out: str | Path) -> list[Path]:
    """Write everything about ``result`` into folder ``out`` (created); returns the files."""
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    name = result.scenario.scenario.name
    metrics = folder / "metrics.json"
    metrics.write_text(json.dumps(result.metrics_json(), indent=2) + "\n", encoding="utf-8")
    trajectory = folder / "trajectory.npz"
    result.recording.save(trajectory)
    top = folder / "top_view.png"
    plot_top_view(result.recording, result.robot.foot, top, title=f"{name}: top view")
    timeplot = folder / "com_zmp.png"
    plot_com_zmp_time(result.recording, timeplot, title=f"{name}: CoM and ZMP")
    written = [metrics, trajectory, top, timeplot]
    if result.timeline is not None:
        written.append(plot_timeline(result.timeline, folder / "timeline.png"))
    written.extend(result.videos)
    return written
