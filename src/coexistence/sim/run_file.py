"""Run any shipped kind of scenario file and write its outputs: the one entry point of
``coexistence run`` and ``coexistence demo``.

Kinds: supervisor input scripts (``[script]``), unicycle pursuit-evasion
(``[pursuit_evasion] model = "unicycle"``), and robot scenarios (reduced model or full body,
planned gait, IS-MPC or the whole framework).
"""

from __future__ import annotations

import dataclasses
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
        if not limit_cycle_judged(metrics):  # a start value would look converged
            verdicts = [
                dataclasses.replace(
                    v, passed=False, status="not_evaluated",
                    detail=f"not evaluated: {limit_cycle_line(metrics)}",
                )
                for v in verdicts
            ]  # fmt: skip
        _add_verdicts(metrics, verdicts)
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n", encoding="utf-8")
        line = f"{metrics['scenario']} (pursuit-evasion): {limit_cycle_line(metrics)}"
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
        *kind_lines(m),
        *_verdict_lines(verdicts),
    )
    return RunSummary(m, tuple(files), lines, not _failed(verdicts))


LIMIT_CYCLE_TOLERANCE = 0.05
"""|relative orientation - pi/2| (rad) under which the pi/2 limit cycle counts as reached."""


def limit_cycle_judged(m: dict[str, object]) -> bool:
    """The run lasted at least one revolution on the cycle (2 pi / k): a shorter one shows the
    start, which can look converged."""
    return float(m["duration_s"]) >= float(m["revolution_s"])  # type: ignore[arg-type]


def limit_cycle_line(m: dict[str, object]) -> str:
    """Whether the pi/2 limit cycle (Fig. 5.5) was reached, with the figures measured over the
    run's tail."""
    error = float(m["relative_orientation_error_rad"])  # type: ignore[arg-type]
    duration, revolution = float(m["duration_s"]), float(m["revolution_s"])  # type: ignore[arg-type]
    if not limit_cycle_judged(m):
        return (
            f"limit cycle not judged: {duration:g} s is shorter than one revolution on the "
            f"cycle (2 pi / k = {revolution:.1f} s)"
        )
    reached = error <= LIMIT_CYCLE_TOLERANCE
    verdict = "limit cycle reached" if reached else "limit cycle NOT reached"
    return (
        f"{verdict} (relative orientation {float(m['final_relative_orientation_rad']):.3f} rad, "  # type: ignore[arg-type]
        f"pi/2 within {LIMIT_CYCLE_TOLERANCE} rad: {reached}; radius "
        f"{float(m['final_radius_m']):.3f} m against v/k = {float(m['turning_radius_m']):.3f} m; "  # type: ignore[arg-type]
        f"over the last {float(m['tail_s']):g} s)"  # type: ignore[arg-type]
    )


def kind_lines(m: dict[str, object]) -> tuple[str, ...]:
    """The figures of the run's kind: people (separation per person, collisions), the
    capture-point stops of its walks (steps and time to stop), a divergence, a fall."""
    lines = []
    separation = m.get("min_separation_m")
    if isinstance(separation, dict) and separation:
        each = ", ".join(f"{name} {d:.3f} m" for name, d in separation.items())
        lines.append(f"  people: collision {m.get('collision')}; minimum separation {each}")
    stops = m.get("stops")
    single = m.get("stop")
    reports = list(stops) if isinstance(stops, list) else []
    if isinstance(single, dict) and not reports:  # a walk's one stop (a framework run's
        reports.append(single)  # first walk's is in ``stops`` already)
    for r in reports:
        if not isinstance(r, dict):
            continue
        if not r.get("reached_static_balance"):
            lines.append(f"  stop: static balance NOT reached ({r.get('mode', '')})")
            continue
        lines.append(
            f"  capture-point stop (sec. 5.3) at {float(r['trigger_time_s']):.2f} s: "
            f"{r['steps_to_stop']} step(s), at rest after "
            f"{float(r['time_to_stop_s']):.2f} s"
        )
    if m.get("diverged"):
        lines.append(f"  DIVERGED at {m.get('diverged_at_s')} s")
    if m.get("fell"):
        lines.append(f"  FELL at {m.get('fall_time_s')} s ({m.get('fall_reason', '')})")
    return tuple(lines)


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
