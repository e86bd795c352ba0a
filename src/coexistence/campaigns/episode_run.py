"""Run one episode in memory, compute its verdicts, never raise.

:func:`run_episode` is the one place a campaign runs a scenario; it takes a picklable
:class:`EpisodeTask` so that any executor (process pool, Ray worker) can call it, and returns
an :class:`~coexistence.campaigns.records.EpisodeRecord`. A robot scenario is parsed from the
task's table (cached per worker: repeats of one table parse once), run by
:func:`coexistence.sim.runner.run_scenario` and judged in memory: no scenario file, no
``trajectory.npz``, no plots, no video, unless ``keep_dir`` asks for the outputs (then the
scenario file and ``run/`` with everything ``coexistence run`` writes). The metrics are those
of ``metrics.json`` (the navigation metrics computed once, from the recording, for every robot
run). Supervisor scripts and pursuit-evasions go through
:func:`coexistence.sim.run_file.run_scenario_file` (their runners write files), in a
temporary folder. Any exception becomes the record's ``error``.
"""

from __future__ import annotations

import functools
import json
import shutil
import tempfile
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coexistence.campaigns.records import EpisodeRecord, json_safe
from coexistence.campaigns.toml_out import write_scenario_toml
from coexistence.campaigns.verdicts import Criterion, Verdict, expectation_verdicts
from coexistence.safety import SupervisorScript
from coexistence.sim.expectations import check_expectations
from coexistence.sim.navigation_metrics import recording_navigation
from coexistence.sim.outputs import write_outputs
from coexistence.sim.run_file import run_scenario_file
from coexistence.sim.runner import check_metric_keys, run_scenario
from coexistence.sim.scenario import Scenario, parse_scenario

#: The source named by errors in an episode's scenario table.
EPISODE_SOURCE = "<campaign episode>"


@dataclass(frozen=True)
class EpisodeTask:
    """What a worker needs to run one episode (picklable).

    Attributes:
        index, seed, params: the episode (see :class:`~coexistence.campaigns.episodes.Episode`).
        table: the scenario as a raw TOML table.
        criteria: campaign-level verdicts; expectations: count the scenario's own.
        keep_dir: folder for the outputs (scenario file, ``run/``), or None for none.
    """

    index: int
    seed: int
    params: dict[str, Any]
    table: dict[str, Any]
    criteria: tuple[Criterion, ...] = ()
    expectations: bool = True
    keep_dir: str | None = None


@functools.lru_cache(maxsize=64)
def _parsed(canonical: str) -> Scenario | SupervisorScript:
    """The scenario of a table given as canonical JSON (cached: tables repeat in a campaign)."""
    table = json.loads(canonical)
    if "script" in table:
        return SupervisorScript.from_mapping(table, source=EPISODE_SOURCE)
    return parse_scenario(table, source=EPISODE_SOURCE)


def parsed_scenario(table: dict[str, Any]) -> Scenario | SupervisorScript:
    """The validated scenario of an episode's table (a frozen value, shared between the
    episodes of a worker that have the same table)."""
    return _parsed(json.dumps(table, sort_keys=True))


def _run_file(table: dict[str, Any], out: Path | None) -> dict[str, Any]:
    """A script or pursuit-evasion through its file runner (into ``out`` or a temporary
    folder)."""
    folder = out if out is not None else Path(tempfile.mkdtemp("-episode"))
    try:
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / "scenario.toml"
        write_scenario_toml(path, table)
        return dict(run_scenario_file(path, folder / "run", progress=None, video=False).metrics)
    finally:
        if out is None:
            shutil.rmtree(folder, ignore_errors=True)


def _run(task: EpisodeTask, out: Path | None) -> dict[str, Any]:
    """The single call into the scenario runner: the metrics of ``metrics.json`` with the
    scenario's expectation verdicts (as ``coexistence run`` writes them); the outputs go into
    ``out`` only when it is given."""
    scenario = parsed_scenario(task.table)
    if isinstance(scenario, SupervisorScript) or scenario.pursuit_evasion is not None:
        return _run_file(task.table, out)
    check_metric_keys(scenario)
    result = run_scenario(scenario)
    metrics = result.metrics_json()
    if "navigation" not in metrics:
        navigation = recording_navigation(scenario, result.recording)
        if navigation is not None:
            metrics["navigation"] = navigation.to_json()
    verdicts = check_expectations(scenario.expect, metrics, result.timeline)
    metrics["expectations"] = [v.to_json() for v in verdicts]
    metrics["expectations_passed"] = all(v.status == "passed" for v in verdicts)
    metrics["expectations_not_evaluated"] = sum(v.status == "not_evaluated" for v in verdicts)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_scenario_toml(out / "scenario.toml", task.table)
        write_outputs(result, out / "run", metrics=metrics)
    return metrics


def run_episode(task: EpisodeTask) -> EpisodeRecord:
    """Run one episode and return its record; exceptions are recorded, never raised."""
    start = time.perf_counter()
    metrics: dict[str, Any] = {}
    verdicts: list[Verdict] = []
    error: str | None = None
    try:
        metrics = _run(task, Path(task.keep_dir) if task.keep_dir is not None else None)
        if task.expectations:
            verdicts.extend(expectation_verdicts(metrics))
        verdicts.extend(c.check(metrics) for c in task.criteria)
    except Exception as exc:  # a crashing episode is a result, not the campaign's end
        lines = traceback.format_exception(exc)
        error = f"{type(exc).__name__}: {exc}\n" + "".join(lines[-4:])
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
