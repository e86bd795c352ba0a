"""Write a run's outputs to a folder: ``metrics.json``, ``trajectory.npz`` and PNG plots."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from coexistence.behaviors.evasion import (
    EvasionManeuver,
    EvasionStrategy,
    EvasionUnicycle,
    choose_evasion,
)
from coexistence.gait.support import foot_rectangle
from coexistence.sim.runner import RunResult
from coexistence.viz.evasion_plots import plot_evasion_footsteps, plot_unicycle_paths
from coexistence.viz.gait_plots import plot_com_zmp_time, plot_top_view
from coexistence.viz.stop_plot import plot_emergency_stop
from coexistence.viz.timeline_plot import plot_timeline


def write_outputs(
    result: RunResult, out: str | Path, metrics: dict[str, object] | None = None
) -> list[Path]:
    """Write everything about ``result`` into folder ``out`` (created); returns the files.
    ``metrics`` replaces ``result.metrics_json()`` (e.g. with the expectation verdicts)."""
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    name = result.scenario.scenario.name
    metrics_path = folder / "metrics.json"
    content = result.metrics_json() if metrics is None else metrics
    metrics_path.write_text(json.dumps(content, indent=2) + "\n", encoding="utf-8")
    trajectory = folder / "trajectory.npz"
    result.recording.save(trajectory)
    top = folder / "top_view.png"
    obstacles = tuple(o.build_shape() for o in result.scenario.obstacles)
    plot_top_view(
        result.recording, result.robot.foot, top, title=f"{name}: top view", obstacles=obstacles
    )
    timeplot = folder / "com_zmp.png"
    plot_com_zmp_time(result.recording, timeplot, title=f"{name}: CoM and ZMP")
    written = [metrics_path, trajectory, top, timeplot]
    if result.timeline is not None:
        written.append(plot_timeline(result.timeline, folder / "timeline.png"))
    if result.maneuvers:
        written.extend(_evasion_plots(result.maneuvers[0], folder))
    if result.stops or result.scenario.emergency_stop is not None:
        written.append(_stop_plot(result, folder / "estop.png"))
    written.extend(result.videos)
    return written


def _stop_plot(result: RunResult, path: Path) -> Path:
    """Fig. 7.12-7.14 of the run's first emergency stop (the requested one if it never
    reached static balance)."""
    rec = result.recording
    foot = result.robot.foot
    support = np.array(
        [
            [(c.min(axis=0)[a], c.max(axis=0)[a]) for a in (0, 1)]
            for c in (
                np.vstack([foot_rectangle(f, foot) for f in tick.support]) for tick in result.ticks
            )
        ]
    )
    if result.stops:
        trigger, standstill = result.stops[0].trigger_time, result.stops[0].static_time
    else:
        section = result.scenario.emergency_stop
        assert section is not None
        trigger, standstill = section.time, None
    n = min(len(result.ticks), len(rec.t))
    return plot_emergency_stop(
        rec.t[:n], rec.com[:n, :2], rec.com_vel[:n, :2], rec.zmp[:n], support[:n],
        eta=result.robot.lip.eta, trigger=trigger, standstill=standstill, path=path,
        title=f"{result.scenario.scenario.name}: emergency stop (Fig. 7.12-7.14)",
    )  # fmt: skip


def _evasion_plots(maneuver: EvasionManeuver, folder: Path) -> list[Path]:
    """Fig. 5.3 (the unicycle paths of both strategies for the first detection's n_obs, robot
    frame) and Fig. 5.4 (the first maneuver's footsteps with CoM and ZMP)."""
    estimate, params = maneuver.estimate, maneuver.params
    unicycles = [
        EvasionUnicycle(params.v_bar, params.k, choose_evasion(s, estimate, params).theta_eva)
        for s in EvasionStrategy
    ]
    duration = max(u.t_s for u in unicycles) + params.straight_distance / params.speed
    paths = folder / "evasion_unicycle.png"
    plot_unicycle_paths(
        unicycles,
        [s.value for s in EvasionStrategy],
        duration=duration,
        n_obs=tuple(estimate.n_obs.tolist()),
    ).savefig(paths, dpi=120)
    steps = folder / "evasion_footsteps.png"
    plot_evasion_footsteps(maneuver).savefig(steps, dpi=120)
    return [paths, steps]
