"""Pursuit-evasion scenarios (thesis sec. 5.1.2, Fig. 5.5 with unicycles).

Writes ``metrics.json`` (the limit cycle: relative orientation of the agents, radius of the
circles, separation, measured over the scenario's ``tail``), ``trajectory.npz`` (``t`` (n,) s,
``pursuer`` and ``evader`` (n, 3): x (m), y (m), theta (rad)) and ``pursuit_evasion.png``.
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
from coexistence.sim.scenario import Scenario
from coexistence.viz.evasion_plots import plot_pursuit_evasion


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
        "final_separation_m": cycle.separation,
        "min_separation_m": float(np.min(result.separation)),
        "wall_time_s": time.perf_counter() - started,
    }
    metrics_path = folder / "metrics.json"
    metrics_path.write_text(json.dumps(metrics, indent=2) + "\n", encoding="utf-8")
    trajectory = folder / "trajectory.npz"
    np.savez_compressed(trajectory, t=result.t, pursuer=result.pursuer, evader=result.evader)
    plot = folder / "pursuit_evasion.png"
    plot_pursuit_evasion(result).savefig(plot, dpi=120)
    return metrics, [metrics_path, trajectory, plot]
