"""Real-time factor of the full-body closed loop: the one framework loop (supervisor off, the
IS-MPC walking 0.1 m/s: ``fullbody_walk_nao`` / ``fullbody_walk_jvrc1``) -> task mapping ->
whole-body IK -> MuJoCo physics, no rendering, one core, single-threaded BLAS (as
``coexistence run``). By default each robot replans at its own rate (NAO's set every period,
the HRP-4 set every ``FullBodyConstants.replan_every`` = 5 periods); ``--replan-every N`` runs
both at the same rate (``[ismpc] replan_every``; 1 = 100 Hz, DIAG's rate).

``cpu_real_time_factor`` divides the simulated time by the process CPU time of the loop (the
one-core figure on a machine shared with other jobs); ``real_time_factor`` by its wall time.
Each walk runs ``--repeats`` times (3; ``coexistence bench`` takes the default) and every
figure is the median over the runs (``cpu_real_time_factor_runs`` lists the CPU factors; the
CPU is shared, so single runs vary). ``run_cpu_s`` is the CPU time of the whole run: scene
and controller build, the loop, the recording's post-processing (e.g. the ZMP support margin,
computed after the loop from the logged sole poses) and the metrics.
The IS-MPC figures are per solve (median, p99, max: the first cycle included), in wall time
(``mpc_solve_*``) and in thread CPU time (``mpc_cycle_cpu_*``); ``replan_hz``
is the rate at which the IS-MPC replans.

Side by side, in the same run: the public DIAG-Robotics-Lab/ismpc HRP-4 simulation
(``diag_ismpc.py``: IS-MPC replanning at 100 Hz + inverse dynamics, one 10 ms MuJoCo step per
period), given a local copy (``--diag PATH`` or ``DIAG_ISMPC_DIR``) and an interpreter with its
dependencies (``--diag-python`` or ``DIAG_ISMPC_PYTHON``); skipped without a copy, nothing is
fetched. ``cpu_ratio_to_diag`` is each robot's CPU real-time factor over DIAG's."""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import time

import diag_ismpc  # benchmarks/ is on sys.path
from coexistence.errors import ParameterError
from coexistence.robots import get_fullbody
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import (
    IsMpcSection,
    load_scenario,
    resolve_scenario_path,
    with_duration,
)

SCENARIOS = {"nao": "fullbody_walk_nao", "jvrc1": "fullbody_walk_jvrc1"}


def bench(name: str, duration: float, replan_every: int | None = None) -> dict[str, float]:
    """Run the robot's walk scenario for ``duration`` (s) of simulated time, replanning every
    ``replan_every`` control periods (None: the robot's rate)."""
    scenario = with_duration(load_scenario(resolve_scenario_path(SCENARIOS[name])), duration)
    if replan_every is not None:
        section = dataclasses.replace(scenario.ismpc or IsMpcSection(), replan_every=replan_every)
        scenario = dataclasses.replace(scenario, ismpc=section)
    cpu = time.process_time()
    m = run_scenario(scenario).metrics_json()
    run_cpu = time.process_time() - cpu  # build, loop, recording and metrics
    out = {
        key: float(m[key])  # type: ignore[arg-type]
        for key in (
            "real_time_factor", "cpu_real_time_factor", "simulated_s", "mpc_cycles",
            "mpc_solve_median_ms", "mpc_solve_p99_ms", "mpc_solve_max_ms", "fell",
        )
    }  # fmt: skip
    out["run_cpu_s"] = run_cpu
    body = get_fullbody(name)
    every = replan_every or body.replan_every
    out["replan_hz"] = 1.0 / (body.control_period * every)
    timings = m.get("mpc_cycle_timing") or []
    assert isinstance(timings, list)
    if timings:  # the walk's IS-MPC cycles in thread CPU time (the wall ones above are preempted)
        for stat in ("median", "p99", "max", "first"):
            value = timings[0].get(f"cycle_cpu_time_{stat}_s")
            if value is not None:
                out[f"mpc_cycle_cpu_{stat}_ms"] = 1e3 * float(value)
    return out


def bench_repeated(
    name: str, duration: float, repeats: int, replan_every: int | None = None
) -> dict[str, float | list[float]]:
    """:func:`bench` ``repeats`` times: the median of every figure, and the CPU factors."""
    if repeats < 1:
        raise ParameterError(f"repeats must be >= 1, got {repeats}")
    runs = [bench(name, duration, replan_every) for _ in range(repeats)]
    out: dict[str, float | list[float]] = {
        key: float(statistics.median(r[key] for r in runs)) for key in runs[0]
    }
    out["cpu_real_time_factor_runs"] = [r["cpu_real_time_factor"] for r in runs]
    return out


def run_benchmark(
    duration: float = 5.0,
    diag: str | None = None,
    diag_python: str | None = None,
    repeats: int = 3,
    replan_every: int | None = None,
) -> dict[str, object]:
    """Every robot: {robot: figures} (medians over ``repeats`` runs), DIAG's simulation when a
    copy is given, the machine's load average before and after."""
    load_before = os.getloadavg()[0]
    out: dict[str, object] = {
        n: bench_repeated(n, duration, repeats, replan_every) for n in SCENARIOS
    }
    found = diag_ismpc.locate(diag, diag_python)
    if isinstance(found, str):
        out["diag_hrp4"] = {"skipped": found}
    else:
        figures = diag_ismpc.run(*found, duration)
        out["diag_hrp4"] = figures
        rtf = figures.get("cpu_real_time_factor")
        if isinstance(rtf, float):
            for name in SCENARIOS:
                ours = out[name]
                assert isinstance(ours, dict)
                ours["cpu_ratio_to_diag"] = ours["cpu_real_time_factor"] / rtf
    out["repeats"] = repeats
    out["replan_every"] = replan_every  # None: each robot's own rate
    out["load_average_1min_before"] = load_before
    out["load_average_1min"] = os.getloadavg()[0]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=5.0, help="simulated seconds")
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.add_argument("--repeats", type=int, default=3, help="runs per robot (figures: medians)")
    parser.add_argument(
        "--diag", help=f"local copy of DIAG-Robotics-Lab/ismpc ({diag_ismpc.DIR_VARIABLE})"
    )
    parser.add_argument(
        "--diag-python", help=f"interpreter with its dependencies ({diag_ismpc.PYTHON_VARIABLE})"
    )
    parser.add_argument(
        "--replan-every",
        type=int,
        help="replan both robots every N control periods (default: each robot's own rate)",
    )
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats must be >= 1, got {args.repeats}")
    if args.replan_every is not None and args.replan_every < 1:
        parser.error(f"--replan-every must be >= 1, got {args.replan_every}")
    results = run_benchmark(
        args.duration, args.diag, args.diag_python, args.repeats, args.replan_every
    )
    if args.json:
        print(json.dumps(results, indent=2))
        return
    for name, r in results.items():
        if not isinstance(r, dict):
            print(f"{name}: {r}")
            continue
        if name == "diag_hrp4":
            if "skipped" in r:
                print(f"DIAG   skipped: {r['skipped']}")
            else:
                print(
                    f"DIAG   {r['real_time_factor']:5.1f}x real time "
                    f"({r['cpu_real_time_factor']:.1f}x on CPU time) over {r['simulated_s']:.2f} s,"
                    f" replanning at {r['replan_hz']:.0f} Hz; {r['last_perf']}"
                )
            continue
        print(
            f"{name:6s} {r['real_time_factor']:5.1f}x real time "
            f"({r['cpu_real_time_factor']:.1f}x on CPU time) over {r['simulated_s']:.2f} s; "
            f"IS-MPC {r['mpc_cycles']:.0f} solves, median {r['mpc_solve_median_ms']:.2f} ms, "
            f"p99 {r['mpc_solve_p99_ms']:.2f} ms, max {r['mpc_solve_max_ms']:.2f} ms, "
            f"replanning at {r['replan_hz']:.0f} Hz; fell: {bool(r['fell'])}"
        )


if __name__ == "__main__":
    main()
