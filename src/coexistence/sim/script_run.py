"""Run a supervisor input script (``[script]`` scenario files) and write its outputs.

The script drives :class:`~coexistence.safety.SafetySupervisor` alone, without a robot model:
``metrics.json`` gets the timeline of states and behaviors (``timeline``), the transitions taken
(``transitions``) and the event log; ``timeline.png`` plots it (states, behaviors, d_uo against
the thresholds).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from coexistence.safety import SupervisorScript, run_script
from coexistence.viz.timeline_plot import plot_timeline


def run_supervisor_script(
    script: SupervisorScript, out: str | Path
) -> tuple[dict[str, object], list[Path]]:
    """Run ``script``, write ``metrics.json`` and ``timeline.png`` to ``out``."""
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    timeline = run_script(script)
    wall = time.perf_counter() - started
    transitions = sorted(
        {(a.value, b.value, c.value if c else "task") for a, b, c in timeline.transitions()}
    )
    metrics: dict[str, object] = {
        "scenario": script.name,
        "kind": "supervisor_script",
        "duration_s": script.duration,
        "ticks": len(timeline.samples),
        "final_state": timeline.samples[-1].state.value if timeline.samples else None,
        "transitions": [list(t) for t in transitions],
        "timeline": timeline.to_dict(),
        "wall_time_s": wall,
    }
    metrics_path = folder / "metrics.json"
    metrics_path.write_text(json.dumps(metrics, indent=1) + "\n", encoding="utf-8")
    plot = plot_timeline(timeline, folder / "timeline.png")
    return metrics, [metrics_path, plot]
