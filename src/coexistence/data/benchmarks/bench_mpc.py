"""IS-MPC cycle time (thesis sec. 3.3) over scenario-like closed loops, every cycle counted.

Each loop runs the generator in closed loop on the LIP (propagated with the exact
discretisation of ``gait/lipm.py`` and the first planned ZMP velocity), from rest, the first
cycle included, the garbage collector run between cycles as ``coexistence run`` runs it
(``sim/collector.py``), for the NAO-class set (``robots/nao.py`` NAO_MPC, N = 60) and the
HRP-4-class set (``robots/jvrc1.py`` HRP4_MPC, N = 100):

- ``straight``: v_x constant; ``turn``: v_x and a constant turning rate;
- ``steps``: velocity steps (forward, sideways, backwards, turning, stop);
- ``sine_turn``: a sinusoidal turning rate (the footstep yaws change every cycle);
- ``over_clip``: a turning rate beyond theta_max / T_s (the first stage clips it);
- ``estop`` (HRP-4): fast walking, then the reference drops to zero, as in an emergency stop;

each without and with measurement noise on the state fed back (Gaussian, 0.2 mm on the CoM,
2 mm/s on its velocity, 0.1 mm on the ZMP by default; ``--com-noise`` etc.). Per loop:
median, p99 and max of the whole :meth:`IsMpc.step` in wall time (``*_wall``) and in thread
CPU time (``*_cpu``, the figure to trust on a machine shared with other jobs), the first
cycle, the build time of the generator (apart), and the share of cycles on each solve path
(``IsMpc.cycle_stats``).

Generic baseline: the same QPs (every 10th cycle of the ``turn`` loop), assembled densely
from scratch and solved by plain DAQP through qpsolvers, polish off (no caching, no warm
start); the ratio is its median over the fast path's median on those loops.

Shipped scenarios (``--scenarios``, default :data:`SCENARIOS`: every ``ismpc_*``,
``estop_*`` and ``pe_*`` walk and ``framework_demo_lipm``, run as ``coexistence run`` runs
them): each run's ``mpc_cycle_timing`` (per IS-MPC generator: median, p99, max in wall and
thread CPU time, first cycle, build time, path shares), prefixed ``scenario_<name>_`` (a
second generator, the pursuer of a ``pe_*`` run, ``scenario_<name>_walk1_``), and the worst
over them (``scenarios_*``).
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from coexistence.gait.ismpc import IsMpc, MpcParameters
from coexistence.gait.ismpc.assembly import assemble_qp
from coexistence.gait.ismpc.reference_solver import solve_dense
from coexistence.gait.lipm import LipState, propagate
from coexistence.gait.locomotion import VelocityReference
from coexistence.robots.jvrc1 import HRP4_MPC
from coexistence.robots.nao import NAO_MPC
from coexistence.sim.collector import collection_between_ticks
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import load_scenario, resolve_scenario_path
from timing import percentiles_us, print_results  # benchmarks/ is on sys.path

#: The shipped scenarios whose IS-MPC cycles are reported by default.
SCENARIOS = (
    "ismpc_straight",
    "ismpc_turn",
    "ismpc_velocity_steps",
    "ismpc_push",
    "estop_fast",
    "estop_single_support",
    "estop_double_support",
    "framework_demo_lipm",
    "pe_cylinder",
    "pe_cylinder_free",
    "pe_wall",
    "pe_complex",
)

Reference = Callable[[float], VelocityReference]


class Noise(NamedTuple):
    """Standard deviations of the measurement noise: CoM (m), CoM velocity (m/s), ZMP (m).

    (A NamedTuple, not a dataclass: ``coexistence bench`` loads this file without registering
    it as a module, which dataclasses need.)"""

    com: float = 2e-4
    com_velocity: float = 2e-3
    zmp: float = 1e-4


def _schedule(steps: list[tuple[float, VelocityReference]]) -> Reference:
    def reference(t: float) -> VelocityReference:
        return [r for start, r in steps if t >= start][-1]

    return reference


def _loops(vx: float, theta_max: float, step_duration: float) -> dict[str, Reference]:
    """The reference of each loop for a set walking at ``vx`` (m/s)."""
    over = 1.5 * theta_max / step_duration  # rad/s, beyond the first stage's clip
    loops: dict[str, Reference] = {
        "straight": lambda t: VelocityReference(vx, 0.0, 0.0),
        "turn": lambda t: VelocityReference(vx, 0.0, 0.2),
        "steps": _schedule(
            [
                (0.0, VelocityReference(vx, 0.0, 0.0)),
                (2.0, VelocityReference(0.0, 0.05, 0.0)),
                (4.0, VelocityReference(-0.6 * vx, 0.0, 0.0)),
                (6.0, VelocityReference(0.5 * vx, -0.05, -0.2)),
                (8.0, VelocityReference(0.0, 0.0, 0.0)),
            ]
        ),
        "sine_turn": lambda t: VelocityReference(vx, 0.0, 0.3 * math.sin(1.5 * t)),
        "over_clip": lambda t: VelocityReference(vx, 0.0, over),
    }
    return loops


def _run(
    params: MpcParameters,
    reference: Reference,
    duration: float,
    noise: Noise | None,
    seed: int,
    keep_inputs: bool = False,
) -> tuple[IsMpc, np.ndarray, list]:
    """Closed loop on the LIP; returns the generator, the CPU time of every step (s) and, if
    asked, the stage inputs of every 10th solved cycle."""
    rng = np.random.default_rng(seed)
    gen = IsMpc.standing(params)
    state = LipState.at_rest([0.0, 0.0])
    cpu = np.empty(round(duration / params.delta))
    inputs = []
    with collection_between_ticks() as between_cycles:  # as `coexistence run` collects
        for k in range(cpu.size):
            t = k * params.delta
            measured = state
            if noise is not None:
                measured = LipState(
                    state.com + rng.normal(0.0, noise.com, 2),
                    state.com_velocity + rng.normal(0.0, noise.com_velocity, 2),
                    state.zmp + rng.normal(0.0, noise.zmp, 2),
                )
            started = time.thread_time()
            out = gen.step(t, measured, reference(t))
            cpu[k] = time.thread_time() - started
            if keep_inputs and k % 10 == 0 and gen.last_solution is not None:
                inputs.append(gen.last_solution.stage_input)
            state = propagate(state, params.lip, out.zmp_velocity, params.delta)
            between_cycles()
    return gen, cpu, inputs


def _generic(params: MpcParameters, gen: IsMpc, inputs: list) -> np.ndarray:
    """Wall time (s) of the plain dense path on ``inputs``: assembly + DAQP, polish off."""
    times = np.empty(len(inputs))
    for i, inp in enumerate(inputs):
        started = time.perf_counter()
        qp = assemble_qp(params, gen.prediction, inp, gen._row)
        solve_dense(qp, solver="daqp", polish=False)
        times[i] = time.perf_counter() - started
    return times


def scenario_timings(names: tuple[str, ...]) -> dict[str, float]:
    """The IS-MPC cycle timing of each shipped scenario run (module docstring), microseconds
    and shares; the worst over them as ``scenarios_*``."""
    results: dict[str, float] = {}
    worst = {"max_wall": 0.0, "max_cpu": 0.0, "p99_cpu": 0.0, "median_cpu": 0.0}
    for name in names:
        scenario = load_scenario(resolve_scenario_path(name))
        timings = run_scenario(scenario).metrics_json().get("mpc_cycle_timing") or []
        assert isinstance(timings, list)
        for k, timing in enumerate(timings):
            key = f"scenario_{name}" + (f"_walk{k}" if k else "")
            for field, value in timing.items():
                if value is None:
                    continue
                if field.endswith("_s"):
                    results[f"{key}_{field[:-2]}_us"] = 1e6 * float(value)
                else:
                    results[f"{key}_{field}"] = float(value)
            worst["max_wall"] = max(worst["max_wall"], 1e6 * float(timing["cycle_time_max_s"]))
            for stat in ("max", "p99", "median"):
                value = timing.get(f"cycle_cpu_time_{stat}_s")
                if value is not None:
                    worst[f"{stat}_cpu"] = max(worst[f"{stat}_cpu"], 1e6 * float(value))
    results["scenarios_worst_cycle_wall_us"] = worst["max_wall"]
    results["scenarios_worst_cycle_cpu_us"] = worst["max_cpu"]
    results["scenarios_largest_p99_cpu_us"] = worst["p99_cpu"]
    results["scenarios_largest_median_cpu_us"] = worst["median_cpu"]
    return results


def run_benchmark(
    duration: float = 10.0,
    noise: Noise | None = None,
    sets: tuple[str, ...] = ("nao", "hrp4"),
    scenarios: tuple[str, ...] = SCENARIOS,
) -> dict[str, float]:
    """Timings of every loop, clean and noisy, and of the shipped scenarios (see the module
    docstring), microseconds."""
    noise = Noise() if noise is None else noise
    configs = {"nao": (NAO_MPC, 0.1), "hrp4": (HRP4_MPC, 0.2)}
    results: dict[str, float] = {}
    for name in sets:
        params, vx = configs[name]
        loops = _loops(vx, params.theta_max, params.step_duration)
        if name == "hrp4":
            loops["estop"] = _schedule(
                [(0.0, VelocityReference(0.3, 0.0, 0.0)), (0.6 * duration, VelocityReference())]
            )
        worst_wall = worst_cpu = 0.0
        all_cpu = []
        for loop, reference in loops.items():
            for noisy in (False, True):
                key = f"{name}_{loop}{'_noisy' if noisy else ''}"
                gen, cpu, inputs = _run(
                    params, reference, duration, noise if noisy else None, seed=7,
                    keep_inputs=(loop == "turn" and not noisy),
                )  # fmt: skip
                stats = gen.cycle_stats
                wall = gen.cycle_times
                results.update(percentiles_us(wall, f"{key}_wall"))
                results.update(percentiles_us(cpu, f"{key}_cpu"))
                results[f"{key}_first_cycle_wall_us"] = 1e6 * wall[0]
                results[f"{key}_first_cycle_cpu_us"] = 1e6 * cpu[0]
                for path, share in stats.path_shares:
                    results[f"{key}_share_{path}"] = share
                worst_wall = max(worst_wall, float(wall.max()))
                worst_cpu = max(worst_cpu, float(cpu.max()))
                all_cpu.append(cpu)
                if inputs:
                    generic = _generic(params, gen, inputs)
                    results.update(percentiles_us(generic, f"{name}_generic_dense_daqp"))
                    results[f"{name}_generic_over_fast_median_ratio"] = float(
                        np.median(generic) / np.median(wall)
                    )
        cpu_all = np.concatenate(all_cpu)
        results.update(percentiles_us(cpu_all, f"{name}_all_loops_cpu"))
        results[f"{name}_worst_cycle_wall_us"] = 1e6 * worst_wall
        results[f"{name}_worst_cycle_cpu_us"] = 1e6 * worst_cpu
        results[f"{name}_build_ms"] = 1e3 * IsMpc.standing(params).cycle_stats.build_time_s
    results.update(scenario_timings(scenarios))
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", action="store_true", help="print a JSON object")
    parser.add_argument("--duration", type=float, default=10.0, help="each loop's length (s)")
    parser.add_argument("--com-noise", type=float, default=2e-4, help="CoM noise std (m)")
    parser.add_argument("--vel-noise", type=float, default=2e-3, help="CoM velocity (m/s)")
    parser.add_argument("--zmp-noise", type=float, default=1e-4, help="ZMP noise std (m)")
    parser.add_argument("--sets", default="nao,hrp4", help="comma-separated: nao, hrp4")
    parser.add_argument(
        "--scenarios",
        default=",".join(SCENARIOS),
        help="comma-separated shipped scenarios ('' for none)",
    )
    args = parser.parse_args()
    noise = Noise(args.com_noise, args.vel_noise, args.zmp_noise)
    sets = tuple(s for s in args.sets.split(",") if s)
    scenarios = tuple(s for s in args.scenarios.split(",") if s)
    print_results(run_benchmark(args.duration, noise, sets, scenarios), as_json=args.json)


if __name__ == "__main__":
    main()
