"""Evasion detection-to-plan time (thesis ch. 7.1 reports about 21 ms on NAO's 1.6 GHz Atom).

One call of :func:`coexistence.behaviors.evasion.plan_evasion` per sample, NAO thesis parameters
(v = 0.04 m/s, k = 0.2 rad/s, Delta = 0.08 m, DS/SS 0.122 s / 0.425 s), a person tracked for
0.5 s at 30 Hz with 1 cm noise: least-squares direction estimate, strategy (move aside: both
sides' clearance predicted), closed-form unicycle, footsteps every Delta t with the kinematic
check, ZMP and the bounded CoM (eq. 3.9) for the whole maneuver. Reports medians and p99 in
milliseconds per strategy; target below 1 ms median. ``sample_100hz`` adds evaluating the CoM
of the whole maneuver at 100 Hz.
"""

from __future__ import annotations

import argparse

import numpy as np

from coexistence.behaviors.evasion import (
    EvasionManeuver,
    EvasionParameters,
    EvasionStrategy,
    plan_evasion,
)
from coexistence.world.motion import StraightLineMotion, observe
from timing import print_results, timed_samples  # benchmarks/ is on sys.path


def run_benchmark(repeat: int = 500) -> dict[str, float]:
    """Detection-to-plan medians/p99 in milliseconds, keys
    ``<strategy>_plan_{median,p99}_ms`` and ``<strategy>_plan_and_sample_100hz_median_ms``, plus
    ``n_steps_<strategy>`` and ``target_median_ms`` (1.0)."""
    params = EvasionParameters.nao_thesis()
    person = StraightLineMotion.towards((2.0, 0.6), (0.0, 0.0), 0.5)
    track = observe(
        person, np.arange(0.0, 0.5, 1.0 / 30.0), noise_std=0.01, rng=np.random.default_rng(0)
    )
    robot = (0.0, 0.0, 0.0)
    results: dict[str, float] = {"target_median_ms": 1.0}
    for strategy in EvasionStrategy:

        def plan(strategy: EvasionStrategy = strategy) -> EvasionManeuver:
            return plan_evasion(track, robot, strategy=strategy, params=params)

        maneuver = plan()
        t = np.arange(maneuver.start_time, maneuver.end_time, 0.01)
        timed = timed_samples(plan, repeat=repeat, warmup=10)
        both = timed_samples(
            lambda plan=plan, t=t: plan().com_samples(t), repeat=max(50, repeat // 5), warmup=10
        )
        name = strategy.value
        results[f"{name}_plan_median_ms"] = 1e3 * float(np.median(timed))
        results[f"{name}_plan_p99_ms"] = 1e3 * float(np.percentile(timed, 99))
        results[f"{name}_plan_and_sample_100hz_median_ms"] = 1e3 * float(np.median(both))
        results[f"n_steps_{name}"] = float(maneuver.plan.n_steps)
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", action="store_true", help="print a JSON object")
    parser.add_argument("--repeat", type=int, default=500)
    args = parser.parse_args()
    print_results(run_benchmark(args.repeat), as_json=args.json)


if __name__ == "__main__":
    main()
