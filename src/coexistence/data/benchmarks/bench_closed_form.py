"""Closed-form bounded CoM (eq. 3.7-3.9): time to build a whole plan and to evaluate samples.

Prints medians (and p99) in microseconds: building the trajectory (ZMP knots + both sweeps) for
a 20-step and a 500-step NAO-class walk, evaluating one sample, and evaluating 1000 samples in
one vectorised call (reported per sample).
"""

from __future__ import annotations

import argparse

import numpy as np

from coexistence.gait.closed_form import BoundedComTrajectory
from coexistence.gait.footsteps import Side, plan_along_poses, straight_walk_poses
from coexistence.gait.zmp import zmp_from_plan
from coexistence.robots.nao import NAO
from timing import print_results, time_calls  # benchmarks/ is on sys.path


def run_benchmark(repeat: int = 300) -> dict[str, float]:
    """Medians/p99 in microseconds (see the module docstring)."""
    eta = NAO.lip.eta
    results: dict[str, float] = {}
    for n_steps in (20, 500):
        plan = plan_along_poses(
            straight_walk_poses(n_steps, 0.08),
            first_support=Side.RIGHT,
            step_width=NAO.step.step_width,
            timing=NAO.evasion_timing,
        )
        zmp = zmp_from_plan(plan)
        build = time_calls(
            lambda zmp=zmp: BoundedComTrajectory(zmp, eta),
            repeat=max(20, repeat // (1 if n_steps == 20 else 10)),
        )
        results[f"build_{n_steps}_steps_median_us"] = 1e6 * build["median"]
        results[f"build_{n_steps}_steps_p99_us"] = 1e6 * build["p99"]
        traj = BoundedComTrajectory(zmp, eta)
        t_one = np.array([0.5 * plan.end_time])
        one = time_calls(lambda traj=traj, t_one=t_one: traj.sample(t_one), repeat=repeat)
        results[f"sample_one_{n_steps}_steps_median_us"] = 1e6 * one["median"]
        t_many = np.linspace(0.0, plan.end_time, 1000)
        many = time_calls(lambda traj=traj, t_many=t_many: traj.sample(t_many), repeat=repeat)
        results[f"sample_per_sample_1000_batch_{n_steps}_steps_median_us"] = (
            1e6 * many["median"] / 1000
        )
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", action="store_true", help="print a JSON object")
    parser.add_argument("--repeat", type=int, default=300)
    args = parser.parse_args()
    print_results(run_benchmark(args.repeat), as_json=args.json)


if __name__ == "__main__":
    main()
