"""Run one episode: write its scenario file, run it, compute its verdicts, never raise.

:func:`run_episode` is the one place a campaign runs a scenario
(:func:`coexistence.sim.run_file.run_scenario_file`); it takes a picklable
:class:`EpisodeTask` so that any executor (process pool, Ray worker) can call it, and returns
an :class:`~coexistence.campaigns.records.EpisodeRecord`. The run goes into a temporary folder
(removed after) unless ``keep_dir`` is given. Any exception becomes the record's ``error``.
"""

from __future__ import annotations

import shutil
import tempfile
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from coexistence.campaigns.records import EpisodeRecord, json_safe
from coexistence.campaigns.toml_out import write_scenario_toml
from coexistence.campaigns.verdicts import Criterion, Verdict, expectation_verdicts

#: Default robot disc radius (m) when the scenario has no [perception] table.
DEFAULT_ROBOT_RADIUS = 0.15


@dataclass(frozen=True)
class EpisodeTask:
    """What a worker needs to run one episode (picklable).

    Attributes:
        index, seed, params: the episode (see :class:`~coexistence.campaigns.episodes.Episode`).
        table: the scenario as a raw TOML table.
        criteria: campaign-level verdicts; expectations: count the scenario's own.
        keep_dir: folder for the run's outputs (kept), or None for a temporary one.
    """

    index: int
    seed: int
    params: dict[str, Any]
    table: dict[str, Any]
    criteria: tuple[Criterion, ...] = ()
    expectations: bool = True
    keep_dir: str | None = None


def _goal(table: dict[str, Any]) -> list[float] | None:
    """The last walking goal of the scenario's events, if any (m, world)."""
    goals = [e["goal"] for e in table.get("events", []) if e.get("task") == "walking_goal"]
    return list(goals[-1]) if goals else None


def _heading(t: np.ndarray, footsteps: np.ndarray) -> np.ndarray | None:
    """Heading (rad) at each sample: the yaw of the latest footstep touched down."""
    if footsteps.ndim != 2 or footsteps.shape[0] == 0:
        return None
    k = np.searchsorted(footsteps[:, 0], t, side="right") - 1
    return np.where(k >= 0, footsteps[np.maximum(k, 0), 3], footsteps[0, 3])


def navigation_from_run(run_dir: Path, table: dict[str, Any]) -> dict[str, Any] | None:
    """The navigation metrics of a finished run, from its ``trajectory.npz`` (None when the
    run wrote no trajectory with a CoM, e.g. a pursuit-evasion of unicycles)."""
    from coexistence.sim.navigation_metrics import navigation_metrics

    path = run_dir / "trajectory.npz"
    if not path.exists():
        return None
    with np.load(path) as data:
        if "t" not in data or "com" not in data:
            return None
        t, com = data["t"], data["com"]
        humans = data["humans"] if "humans" in data else np.zeros((t.size, 0, 2))
        com_vel = data["com_vel"][:, :2] if "com_vel" in data else None
        footsteps = data["footsteps"] if "footsteps" in data else np.zeros((0, 5))
    radii = [float(h.get("radius", 0.25)) for h in table.get("humans", [])]
    robot_radius = float(table.get("perception", {}).get("robot_radius", DEFAULT_ROBOT_RADIUS))
    tolerance = float(table.get("goal_reaching", {}).get("tolerance", 0.08))
    nav = navigation_metrics(
        t,
        com[:, :2],
        humans[:, : len(radii)] if humans.ndim == 3 else np.zeros((t.size, 0, 2)),
        radii,
        robot_radius=robot_radius,
        goal=_goal(table),
        goal_tolerance=tolerance,
        robot_velocity=com_vel,
        robot_heading=_heading(t, footsteps),
    )
    return nav.to_json()


def _run(path: Path, out: Path) -> tuple[dict[str, Any], bool]:
    """The single call into the scenario runner (plots and video off where possible)."""
    from coexistence.sim.run_file import run_scenario_file

    summary = run_scenario_file(path, out, progress=None, video=False)
    return dict(summary.metrics), summary.passed


def run_episode(task: EpisodeTask) -> EpisodeRecord:
    """Run one episode and return its record; exceptions are recorded, never raised."""
    start = time.perf_counter()
    base = Path(task.keep_dir) if task.keep_dir is not None else Path(tempfile.mkdtemp("-episode"))
    metrics: dict[str, Any] = {}
    verdicts: list[Verdict] = []
    error: str | None = None
    try:
        base.mkdir(parents=True, exist_ok=True)
        scenario_file = base / "scenario.toml"
        write_scenario_toml(scenario_file, task.table)
        metrics, _ = _run(scenario_file, base / "run")
        try:
            navigation = navigation_from_run(base / "run", task.table)
        except Exception as nav_error:  # metrics are extra: record, do not fail the run
            navigation = {"error": f"{type(nav_error).__name__}: {nav_error}"}
        if navigation is not None:
            metrics["navigation"] = navigation
        if task.expectations:
            verdicts.extend(expectation_verdicts(metrics))
        verdicts.extend(c.check(metrics) for c in task.criteria)
    except Exception as exc:  # a crashing episode is a result, not the campaign's end
        lines = traceback.format_exception(exc)
        error = f"{type(exc).__name__}: {exc}\n" + "".join(lines[-4:])
    finally:
        if task.keep_dir is None:
            shutil.rmtree(base, ignore_errors=True)
    passed = error is None and all(v.passed for v in verdicts)
    return EpisodeRecord(
        index=task.index,
        seed=task.seed,
        params=json_safe(task.params),
        passed=passed,
        error=error,
        metrics=json_safe(metrics),
        verdicts=tuple(verdicts),
        wall_time_s=time.perf_counter() - start,
    )
