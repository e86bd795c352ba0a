"""Real-time factor of the full-body closed loop (gait generator + task mapping + IK + physics,
no rendering, one core) for each robot and generator: the planned gait walking 0.02 m steps
and the IS-MPC asked for 0.1 m/s (:func:`fullbody_generator`: NAO set replanned every period,
HRP-4 set every 5th). ``generator_share`` is the fraction of the wall time spent in the
generator. A run that falls is timed up to the fall (reported).

``cpu_real_time_factor`` divides by the process CPU time instead of the wall time: on a machine
shared with other jobs (the wall time then includes waiting for a core) it is the figure that
estimates the one-core real-time factor; on an idle machine the two agree. The loop runs with
single-threaded BLAS (:mod:`coexistence.sim.mujoco.threads`), as ``coexistence run`` does."""

from __future__ import annotations

import argparse
import json
import time

from coexistence.control import KinematicController
from coexistence.gait.locomotion import LocomotionGenerator, VelocityReference
from coexistence.gait.timing import GaitTiming
from coexistence.robots.fullbody import fullbody_names, get_fullbody
from coexistence.sim.mujoco import FullBodySimulation, SceneSpec, build_scene
from coexistence.sim.mujoco.fullbody_loop import run_fullbody_closed_loop, settle
from coexistence.sim.mujoco.gaits import fullbody_generator, planned_walk
from coexistence.sim.mujoco.threads import single_threaded_blas

GENERATORS = ("planned", "ismpc")


def bench(name: str, generator: str, duration: float) -> dict[str, float]:
    """Run ``generator`` on robot ``name`` for ``duration`` (s); RTF, per-tick times (ms)."""
    robot = get_fullbody(name)
    scene = build_scene(robot, SceneSpec())
    sim = FullBodySimulation(scene)
    controller = KinematicController(robot, scene.model)
    settle(sim, controller, duration=0.5)
    gen: LocomotionGenerator
    vx = 0.0
    if generator == "planned":
        timing = GaitTiming(0.4, 0.2) if name == "nao" else None
        swing = 0.04 if name == "nao" else 0.08
        gen = planned_walk(sim, steps=40, step_length=0.02, timing=timing, swing_height=swing)
    else:
        gen = fullbody_generator(sim)
        vx = 0.1
    t0 = sim.time
    start = time.perf_counter()
    cpu_start = time.process_time()
    with single_threaded_blas():  # as coexistence run (sim/mujoco/threads.py)
        ticks = run_fullbody_closed_loop(
            gen, simulation=sim, controller=controller,
            reference=lambda t, s: VelocityReference(vx=vx), duration=duration,
        )  # fmt: skip
    wall = time.perf_counter() - start
    cpu = time.process_time() - cpu_start
    simulated = ticks[-1].robot.time - t0
    n = len(ticks)
    return {
        "real_time_factor": simulated / wall,
        "cpu_real_time_factor": simulated / cpu,
        "simulated_s": simulated,
        "generator_ms": 1e3 * sum(t.output.solve_time for t in ticks) / n,
        "generator_share": sum(t.output.solve_time for t in ticks) / wall,
        "ik_ms": 1e3 * sum(t.command.solve_time for t in ticks) / n,
        "tick_ms": 1e3 * wall / n,
        "fell": float(ticks[-1].fell),
    }


def run_benchmark(duration: float = 5.0) -> dict[str, dict[str, dict[str, float]]]:
    """Every robot x generator: {robot: {generator: figures}}."""
    return {n: {g: bench(n, g, duration) for g in GENERATORS} for n in fullbody_names()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=5.0, help="simulated seconds")
    parser.add_argument("--json", action="store_true", help="print JSON")
    args = parser.parse_args()
    results = run_benchmark(args.duration)
    if args.json:
        print(json.dumps(results, indent=2))
        return
    for name, by_gen in results.items():
        for gen, r in by_gen.items():
            print(
                f"{name:6s} {gen:8s} {r['real_time_factor']:5.1f}x real time "
                f"({r['cpu_real_time_factor']:.1f}x on CPU time) over "
                f"{r['simulated_s']:.2f} s  (generator {r['generator_ms']:.2f} ms per tick = "
                f"{100 * r['generator_share']:.0f}% of the time, IK "
                f"{r['ik_ms']:.2f} ms, tick {r['tick_ms']:.2f} ms, fell: {bool(r['fell'])})"
            )


if __name__ == "__main__":
    main()
