"""Run any shipped kind of scenario file and write its outputs: the one entry point of
``coexistence run`` and ``coexistence demo``.

Kinds: supervisor input scripts (``[script]``), unicycle pursuit-evasion
(``[pursuit_evasion] model = "unicycle"``), and robot scenarios (reduced model or full body,
planned gait, IS-MPC or the whole framework).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from coexistence.safety import SupervisorScript
from coexistence.sim.expectations import ExpectationResult, check_expectations
from coexistence.sim.scenario import load_scenario_file, with_duration


@dataclass(frozen=True)
class RunSummary:
    """What a run wrote: ``metrics`` (the content of metrics.json), the files, and a short
    human-readable summary (one string per line); ``passed`` is False when an expectation of
    the scenario file failed."""

    metrics: dict[str, object]
    files: tuple[Path, ...]
    lines: tuple[str, ...]
    passed: bool = True


def run_scenario_file(
    path: str | Path,
    out: str | Path,
    *,
    progress: Callable[[float], None] | None = None,
    video: bool = False,
    duration: float | None = None,
) -> RunSummary:
    """Load the scenario file at ``path``, run it and write its outputs into ``out``.

    ``duration`` (s) replaces the file's duration (a quick look at a long scenario)."""
    out = Path(out)
    scenario = load_scenario_file(path)
    if duration is not None:
        scenario = with_duration(scenario, duration)
    if isinstance(scenario, SupervisorScript):
        from coexistence.sim.script_run import run_supervisor_script

        metrics, written = run_supervisor_script(scenario, out)
        line = (
            f"{metrics['scenario']} (supervisor script): {metrics['ticks']} ticks in "
            f"{float(metrics['wall_time_s']):.2f} s, "  # type: ignore[arg-type]
            f"{len(metrics['transitions'])} distinct transitions, "  # type: ignore[arg-type]
            f"final state {metrics['final_state']}"
        )
        return RunSummary(metrics, tuple(written), (line,))
    end_time = duration
    if scenario.pursuit_evasion is not None:
        from coexistence.sim.pursuit_run import run_pursuit_evasion

        metrics, written = run_pursuit_evasion(scenario, out)
        verdicts = check_expectations(scenario.expect, metrics, None, end_time=end_time)
        _add_verdicts(metrics, verdicts)
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n", encoding="utf-8")
        line = (
            f"{metrics['scenario']} (pursuit-evasion): relative orientation "
            f"{metrics['final_relative_orientation_rad']:.3f} rad, "
            f"radius {metrics['final_radius_m']:.3f} m"
        )
        return RunSummary(metrics, tuple(written), (line, *_verdict_lines(verdicts)),
                          not _failed(verdicts))  # fmt: skip
    from coexistence.sim.outputs import write_outputs
    from coexistence.sim.runner import check_metric_keys, run_scenario

    check_metric_keys(scenario)
    result = run_scenario(scenario, progress=progress, video_dir=out if video else None)
    m = result.metrics_json()
    if duration is not None:
        end_time = float(result.recording.t[-1])
    verdicts = check_expectations(scenario.expect, m, result.timeline, end_time=end_time)
    _add_verdicts(m, verdicts)
    files = write_outputs(result, out, metrics=m)
    lines = (
        f"{m['scenario']} ({m['robot']}, {m['model']}, {m['kind']}): "
        f"{m['simulated_s']:.1f} s simulated in {m['wall_time_s']:.2f} s",
        f"  ZMP in support polygon: {not m['zmp_left_support_polygon']} "
        f"(min margin {1000 * float(m['min_zmp_margin_m']):.2f} mm), "  # type: ignore[arg-type]
        f"CoM bounded: {m['com_bounded']}, final at rest: {m['final_at_rest']}, "
        f"{m['n_footsteps']} footsteps",
        *_verdict_lines(verdicts),
    )
    return RunSummary(m, tuple(files), lines, not _failed(verdicts))


def _add_verdicts(metrics: dict[str, object], verdicts: list[ExpectationResult]) -> None:
    """The verdicts into ``metrics.json``: ``expectations_passed`` only when every expectation
    was judged and passed (one not evaluated is not a pass)."""
    metrics["expectations"] = [v.to_json() for v in verdicts]
    metrics["expectations_passed"] = all(v.status == "passed" for v in verdicts)
    metrics["expectations_not_evaluated"] = sum(v.status == "not_evaluated" for v in verdicts)


def _failed(verdicts: list[ExpectationResult]) -> bool:
    return any(v.status == "failed" for v in verdicts)


def _verdict_lines(verdicts: list[ExpectationResult]) -> tuple[str, ...]:
    label = {"passed": "PASS", "failed": "FAIL", "not_evaluated": "NOT EVALUATED"}
    return tuple(f"  expectation {label[v.status]}: {v.expectation} ({v.detail})" for v in verdicts)
