"""Push recovery of the IS-MPC on the reduced model (thesis sec. 7.2, Fig. 7.11).

For a parameter set stepping in place (zero reference velocity), the largest impulse (N s)
recovered in each of 8 directions (world = robot frame at the start, 0 deg = pushed from
behind, counter-clockwise), with the push at mid single support and at mid double support, by
bisection on the impulse magnitude, every trial a run of the one loop
(:func:`coexistence.sim.studies.push_recovery_sweep`;
"recovered" is defined in :mod:`coexistence.behaviors.push_recovery`: no FAILED cycle, the ZMP
always in the support polygon, the CoM back to bounded stepping within 3 s).

Keys: ``<set>_<ss|ds>_<direction in deg>_impulse_Ns`` and ``..._dv_mps`` (the CoM velocity jump
impulse / mass), plus the trial count and the wall time.
"""

from __future__ import annotations

import argparse
import json
import math
import time

from coexistence.gait.footsteps import PhaseKind
from coexistence.robots import get_robot
from coexistence.robots.jvrc1 import HRP4_MPC
from coexistence.robots.nao import NAO_MPC
from coexistence.sim.studies import push_recovery_sweep

#: parameter set: (robot, its IS-MPC set, upper end of the impulse search (N s))
SETS = {
    "nao": ("nao", NAO_MPC, 2.0),
    "hrp4": ("jvrc1", HRP4_MPC, 40.0),
}


def run_benchmark(sets: tuple[str, ...] = ("nao",), iterations: int = 6) -> dict[str, float]:
    """Largest recovered impulse per set, phase and direction (module docstring)."""
    results: dict[str, float] = {}
    for name in sets:
        robot, params, max_impulse = SETS[name]
        started = time.perf_counter()
        sweep = push_recovery_sweep(
            robot,
            params,
            mass=get_robot(robot).mass,
            max_impulse=max_impulse,
            iterations=iterations,
        )
        for e in sweep.entries:
            phase = "ss" if e.phase is PhaseKind.SINGLE_SUPPORT else "ds"
            key = f"{name}_{phase}_{round(math.degrees(e.direction)):03d}"
            results[f"{key}_impulse_Ns"] = e.impulse
            results[f"{key}_dv_mps"] = e.velocity_jump
        results[f"{name}_resolution_Ns"] = sweep.resolution
        results[f"{name}_trials"] = float(sweep.trials)
        results[f"{name}_wall_s"] = time.perf_counter() - started
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", action="store_true", help="print a JSON object")
    parser.add_argument(
        "--sets", nargs="+", choices=sorted(SETS), default=["nao"], help="parameter sets"
    )
    parser.add_argument("--iterations", type=int, default=6, help="bisection steps")
    args = parser.parse_args()
    results = run_benchmark(tuple(args.sets), args.iterations)
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        for key, value in results.items():
            print(f"{key:40s} {value:10.4f}")


if __name__ == "__main__":
    main()
