"""IS-MPC iteration time (thesis sec. 3.3), fast path vs the generic path, closed-loop walks.

For each parameter set (NAO-class of ch. 7.2 and HRP-4-class, two-stage with footstep
optimisation, periodic tail) a reduced-model walk is run (the LIP propagated exactly with the
first ZMP velocity). Every cycle is timed three ways on the same data:

- ``iteration``: one full MPC iteration (``IsMpc.last_iteration_time``): the gait clock, the
  first stage (eq. 3.11), the cycle's data in the planning frame, the matrix update, the solve
  (cached active-set check, else warm DAQP) and the CoM/ZMP/footstep plan extraction;
- ``step``: the whole :meth:`IsMpc.step` (also the gait clock and the output objects);
- ``generic``: the same QPs (the recorded data of every cycle), assembled densely from scratch
  and solved by DAQP through qpsolvers (no caching, no warm start), which is what a plain
  implementation does; run after the walk so that the two paths do not evict each other's
  cached data.

Medians and p99 in microseconds over the walk after ``warmup`` seconds (the first cycles of each
phase offset set up their solver workspaces; that cost is reported as ``setup_total_ms``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from coexistence.gait.ismpc import IsMpc
from coexistence.gait.ismpc.qp import assemble_qp
from coexistence.gait.ismpc.reference_solver import solve_dense
from coexistence.gait.lipm import LipState, propagate
from coexistence.gait.locomotion import VelocityReference
from coexistence.robots.jvrc1 import HRP4_MPC
from coexistence.robots.nao import NAO_MPC
from timing import print_results  # benchmarks/ is on sys.path

SETS = {
    "nao": (NAO_MPC.replace, VelocityReference(0.1, 0.0, 0.1)),
    "hrp4": (HRP4_MPC.replace, VelocityReference(0.2, 0.0, 0.1)),
}


def _walk(name: str, duration: float, warmup: float) -> dict[str, float]:
    make, reference = SETS[name]
    params = make()
    gen = IsMpc.standing(params)
    state = LipState.at_rest([0.0, 0.0])
    iteration, step, generic, setup = [], [], [], 0.0
    inputs = []
    n_warm = round(warmup / params.delta)
    for k in range(round(duration / params.delta)):
        t = k * params.delta
        out = gen.step(t, state, reference)
        elapsed = gen.last_iteration_time  # clock, both stages, update, solve, plan extraction
        if k >= n_warm:
            iteration.append(elapsed)
            step.append(out.solve_time)
            solution = gen.last_solution
            if solution is not None:
                inputs.append(solution.stage_input)
        else:
            setup += elapsed
        state = propagate(state, params.lip, out.zmp_velocity, params.delta)
    for inp in inputs:  # the same problems, after the walk (so neither pollutes the other's cache)
        started = time.perf_counter()
        qp = assemble_qp(params, gen.prediction, inp, gen._row)
        solve_dense(qp, solver="daqp")
        generic.append(time.perf_counter() - started)
    it, st, ge = (1e6 * np.array(v) for v in (iteration, step, generic))
    return {
        f"{name}_iteration_median_us": float(np.median(it)),
        f"{name}_iteration_p99_us": float(np.percentile(it, 99)),
        f"{name}_step_median_us": float(np.median(st)),
        f"{name}_step_p99_us": float(np.percentile(st, 99)),
        f"{name}_generic_median_us": float(np.median(ge)),
        f"{name}_generic_p99_us": float(np.percentile(ge, 99)),
        f"{name}_generic_over_iteration_median_ratio": float(np.median(ge) / np.median(it)),
        f"{name}_cached_active_set_fraction": gen._fast.cached_solves
        / max(1, gen._fast.cached_solves + gen._fast.daqp_solves),
        f"{name}_setup_total_ms": 1e3 * setup,
    }


def run_benchmark(duration: float = 12.0, warmup: float = 4.0) -> dict[str, float]:
    """Timings for both parameter sets (see the module docstring), microseconds."""
    results: dict[str, float] = {}
    for name in SETS:
        results.update(_walk(name, duration, warmup))
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", action="store_true", help="print a JSON object")
    parser.add_argument("--duration", type=float, default=12.0, help="walk duration (s)")
    parser.add_argument("--warmup", type=float, default=4.0, help="excluded start (s)")
    args = parser.parse_args()
    print_results(run_benchmark(args.duration, args.warmup), as_json=args.json)


if __name__ == "__main__":
    main()
