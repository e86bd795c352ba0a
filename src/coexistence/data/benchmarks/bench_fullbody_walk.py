"""Real-time factor of the full-body closed loop: the one framework loop (supervisor off, the
IS-MPC walking 0.1 m/s: ``fullbody_walk_nao`` / ``fullbody_walk_jvrc1``) -> task mapping ->
whole-body IK -> MuJoCo physics, no rendering, one core, single-threaded BLAS (as
``coexistence run``). NAO's set replans every period, the HRP-4 set every
``FullBodyConstants.replan_every`` periods (5).

``cpu_real_time_factor`` divides the simulated time by the process CPU time of the loop (the
one-core figure on a machine shared with other jobs); ``real_time_factor`` by its wall time.
The IS-MPC figures are per solve (median, p99, max: the first cycle included)."""

from __future__ import annotations

import argparse
import json
import os

from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import load_scenario, resolve_scenario_path, with_duration

SCENARIOS = {"nao": "fullbody_walk_nao", "jvrc1": "fullbody_walk_jvrc1"}


def bench(name: str, duration: float) -> dict[str, float]:
    """Run the robot's walk scenario for ``duration`` (s) of simulated time."""
    scenario = with_duration(load_scenario(resolve_scenario_path(SCENARIOS[name])), duration)
    m = run_scenario(scenario).metrics_json()
    return {
        key: float(m[key])  # type: ignore[arg-type]
        for key in (
            "real_time_factor", "cpu_real_time_factor", "simulated_s", "mpc_cycles",
            "mpc_solve_median_ms", "mpc_solve_p99_ms", "mpc_solve_max_ms", "fell",
        )
    }  # fmt: skip


def run_benchmark(duration: float = 5.0) -> dict[str, object]:
    """Every robot: {robot: figures}, with the machine's load average."""
    out: dict[str, object] = {n: bench(n, duration) for n in SCENARIOS}
    out["load_average_1min"] = os.getloadavg()[0]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=5.0, help="simulated seconds")
    parser.add_argument("--json", action="store_true", help="print JSON")
    args = parser.parse_args()
    results = run_benchmark(args.duration)
    if args.json:
        print(json.dumps(results, indent=2))
        return
    for name, r in results.items():
        if not isinstance(r, dict):
            print(f"{name}: {r}")
            continue
        print(
            f"{name:6s} {r['real_time_factor']:5.1f}x real time "
            f"({r['cpu_real_time_factor']:.1f}x on CPU time) over {r['simulated_s']:.2f} s; "
            f"IS-MPC {r['mpc_cycles']:.0f} solves, median {r['mpc_solve_median_ms']:.2f} ms, "
            f"p99 {r['mpc_solve_p99_ms']:.2f} ms, max {r['mpc_solve_max_ms']:.2f} ms; "
            f"fell: {bool(r['fell'])}"
        )


if __name__ == "__main__":
    main()
