"""Time per tick of the safety supervisor under the scripted input stream of
scenarios/supervisor_script.toml (every Fig. 4.2 transition, faults included).

Prints the median, 99th percentile and maximum of the tick time in microseconds (target:
< 20 us, so the supervisor never matters next to a 10 ms control period), with the machine's
load average (``os.getloadavg``, 1 min) before and after the run and the number of CPUs: the
figures depend on the load, and a test never asserts them.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
import tomllib

from coexistence.safety import SafetyInputs, SafetySupervisor, SupervisorScript
from coexistence.sim.scenario import SCENARIO_DIR

SCRIPT = SCENARIO_DIR / "supervisor_script.toml"


def load_stream() -> tuple[SupervisorScript, list[SafetyInputs]]:
    """The shipped script and its input samples (built once, outside the timed loop)."""
    with SCRIPT.open("rb") as f:
        script = SupervisorScript.from_mapping(tomllib.load(f), source=str(SCRIPT))
    return script, list(script.inputs())


def run_benchmark(ticks: int = 20000) -> dict[str, float]:
    """Time ``ticks`` supervisor ticks; returns median, p99, mean and max in microseconds, and
    the 1-minute load average before and after the run with the CPU count."""
    script, stream = load_stream()
    samples: list[float] = []
    clock = time.perf_counter_ns
    load_before = os.getloadavg()[0]
    while len(samples) < ticks:
        supervisor = SafetySupervisor(script.config)
        tick = supervisor.tick
        for x in stream[: ticks - len(samples)]:
            start = clock()
            tick(x)
            samples.append((clock() - start) * 1e-3)
    load_after = os.getloadavg()[0]
    samples.sort()
    return {
        "ticks": float(len(samples)),
        "median_us": statistics.median(samples),
        "p99_us": samples[min(len(samples) - 1, int(0.99 * len(samples)))],
        "mean_us": statistics.fmean(samples),
        "max_us": samples[-1],
        "load_avg_1min_before": load_before,
        "load_avg_1min_after": load_after,
        "cpus": float(os.cpu_count() or 0),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--ticks", type=int, default=20000, help="number of ticks to time")
    parser.add_argument("--json", action="store_true", help="print a JSON object")
    args = parser.parse_args()
    result = run_benchmark(args.ticks)
    if args.json:
        print(json.dumps(result))
    else:
        print(
            f"supervisor tick over {int(result['ticks'])} ticks: median "
            f"{result['median_us']:.2f} us, p99 {result['p99_us']:.2f} us, "
            f"max {result['max_us']:.1f} us (load average "
            f"{result['load_avg_1min_before']:.2f} -> {result['load_avg_1min_after']:.2f} "
            f"on {int(result['cpus'])} CPUs)"
        )


if __name__ == "__main__":
    main()
