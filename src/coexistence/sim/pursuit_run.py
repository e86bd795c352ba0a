"""Pursuit-evasion scenarios (thesis sec. 5.1.2 and 7.2: Fig. 5.5 with unicycles, Fig. 7.5 and
7.7-7.10 with two reduced-model humanoids driven by the IS-MPC with footstep adaptation).

Writes ``metrics.json`` (the limit cycle: relative orientation of the agents, radius of the
circles, separation, measured over the scenario's ``tail``; for humanoids also the minimum
clearance between any footstep's sole and any obstacle and the smallest margin to the
forbidden half-planes of eq. 5.14), ``trajectory.npz`` (``t`` (n,) s, ``pursuer`` and
``evader`` (n, 3): x (m), y (m), theta (rad); for humanoids also ``com`` and ``zmp``
(2, n, 2) m, ``pursuer_footsteps`` / ``evader_footsteps`` (k, 4): x, y, yaw, side) and
``pursuit_evasion.png``.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from coexistence.behaviors.pursuit_evasion import (
    PursuitEvasionParameters,
    measure_limit_cycle,
    simulate_pursuit_evasion,
)
from coexistence.sim.pursuit_humanoids import (
    HumanoidPursuitEvasionParameters,
    game_result,
)
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import Scenario
from coexistence.viz.evasion_plots import plot_pursuit_evasion
from coexistence.viz.gait_plots import draw_obstacles


def run_pursuit_evasion(
    scenario: Scenario, out: str | Path
) -> tuple[dict[str, object], list[Path]]:
    """Run a ``[pursuit_evasion]`` scenario and write its outputs into ``out``."""
    section = scenario.pursuit_evasion
    assert section is not None
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    params = PursuitEvasionParameters.identical(
        section.speed, section.k, control_period=scenario.scenario.control_period
    )
    arrays: dict[str, np.ndarray] = {}
    extra: dict[str, object] = {}
    obstacles = tuple(o.build_shape() for o in scenario.obstacles)
    if section.model == "humanoid":
        run = run_scenario(scenario)
        humanoids = game_result(
            run, HumanoidPursuitEvasionParameters(game=params, obstacles=obstacles)
        )
        result = humanoids.as_unicycle_result()
        arrays = {
            "com": humanoids.com,
            "zmp": humanoids.zmp,
            "pursuer_footsteps": humanoids.footsteps[0],
            "evader_footsteps": humanoids.footsteps[1],
        }
        extra = {
            "min_footstep_clearance_m": humanoids.clearance() if obstacles else None,
            "min_half_plane_margin_m": humanoids.min_half_plane_margin if obstacles else None,
            # per IS-MPC generator: the robot's (the evader's walks), then the pursuer's
            "mpc_cycle_timing": run.metrics_json().get("mpc_cycle_timing"),
        }
    else:
        result = simulate_pursuit_evasion(
            section.pursuer, section.evader, params, duration=scenario.scenario.duration
        )
    cycle = measure_limit_cycle(result, tail=section.tail)
    metrics: dict[str, object] = {
        "scenario": scenario.scenario.name,
        "kind": f"pursuit_evasion_{section.model}",
        "duration_s": scenario.scenario.duration,
        "final_relative_orientation_rad": cycle.relative_orientation,
        "relative_orientation_error_rad": abs(cycle.relative_orientation - 0.5 * math.pi),
        "final_radius_m": cycle.radius,
        "pursuer_radius_m": cycle.pursuer_circle.radius,
        "evader_radius_m": cycle.evader_circle.radius,
        "turning_radius_m": section.speed / section.k,
        "tail_s": section.tail,
        "revolution_s": 2.0 * math.pi / section.k,
        "final_separation_m": cycle.separation,
        "min_separation_m": float(np.min(result.separation)),
        **extra,
        "wall_time_s": time.perf_counter() - started,
    }
    metrics_path = folder / "metrics.json"
    metrics_path.write_text(json.dumps(metrics, indent=2) + "\n", encoding="utf-8")
    trajectory = folder / "trajectory.npz"
    arrays.update(t=result.t, pursuer=result.pursuer, evader=result.evader)
    np.savez_compressed(trajectory, **arrays)  # type: ignore[arg-type]
    plot = folder / "pursuit_evasion.png"
    figure = plot_pursuit_evasion(result)
    draw_obstacles(figure.axes[0], obstacles)
    if section.model == "humanoid":
        figure.axes[0].set_title("Pursuit-evasion with humanoids (CoM paths)")
    figure.savefig(plot, dpi=120)
    return metrics, [metrics_path, trajectory, plot]
