"""Full-body timing: IK step time (median, p99) and the real-time factor of IK + physics while
standing, for each robot (no rendering, one core)."""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from coexistence.control import KinematicController
from coexistence.plants.mujoco import FullBodySimulation, SceneSpec, build_scene
from coexistence.robots import fullbody_names, get_fullbody


def bench(name: str, duration: float) -> dict[str, float]:
    """Stand for ``duration`` (s of simulated time); timings in ms and the real-time factor."""
    robot = get_fullbody(name)
    scene = build_scene(robot, SceneSpec())
    sim = FullBodySimulation(scene)
    controller = KinematicController(robot, scene.model)
    reference = controller.standing_reference(sim.data.qpos)
    q = sim.data.qpos.copy()
    ik_times = []
    steps = round(duration / robot.control_period)
    start = time.perf_counter()
    for _ in range(steps):
        command = controller.step(q, reference, robot.control_period)
        q = command.q
        ik_times.append(command.solve_time)
        sim.step(command)
    wall = time.perf_counter() - start
    ik = np.array(ik_times) * 1e3
    return {
        "ik_median_ms": float(np.median(ik)),
        "ik_p99_ms": float(np.percentile(ik, 99)),
        "real_time_factor": duration / wall,
        "physics_step_ms": scene.model.opt.timestep * 1e3,
        "fell": float(sim.state().fell),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds")
    parser.add_argument("--robot", choices=fullbody_names(), action="append")
    parser.add_argument("--json", action="store_true", help="print JSON")
    args = parser.parse_args()
    results = {name: bench(name, args.duration) for name in args.robot or fullbody_names()}
    if args.json:
        print(json.dumps(results, indent=2))
        return
    for name, r in results.items():
        print(
            f"{name:6s} IK median {r['ik_median_ms']:.3f} ms  p99 {r['ik_p99_ms']:.3f} ms  "
            f"IK+physics {r['real_time_factor']:.1f}x real time  (fell: {bool(r['fell'])})"
        )


if __name__ == "__main__":
    main()
