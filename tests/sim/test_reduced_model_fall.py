"""A reduced-model framework run whose LIPM diverges has fallen: the run ends and says so.

Before, only walk runs (``[[commands]]``) ended at ``[ismpc] divergence_distance``; a framework
run (``[[events]]``) whose IS-MPC lost the CoM kept integrating the diverging LIPM to the end
(a CoM at 1e47 m in a 45 s goal walk) and reported ``fell = false``.
"""

from __future__ import annotations

import numpy as np

from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import parse_scenario

SCENARIO = {
    "scenario": {"name": "diverging_framework_lipm", "robot": "nao", "duration": 10.0,
                 "description": "the standard MPC at a short horizon walks to a goal"},
    "thresholds": {"d_stop": 0.2, "d_evasion": 1.0, "d_footstep": 1.0, "d_track": 2.5},
    # Fig. 3.5: without the stability constraint at T_h = 0.6 s the CoM diverges
    "ismpc": {"formulation": "standard", "horizon": 0.6, "k_x": 0.1, "k_y": 0.1},
    "events": [{"time": 0.5, "task": "walking_goal", "goal": [3.0, 0.0]}],
}  # fmt: skip


def test_a_diverging_lipm_is_a_fall_that_ends_the_run() -> None:
    result = run_scenario(parse_scenario(SCENARIO, source="divergence test"))
    metrics = result.metrics_json()
    assert metrics["fell"] is True
    fall_time = metrics["fall_time_s"]
    assert isinstance(fall_time, float) and 0.5 < fall_time < 10.0
    assert metrics["simulated_s"] == fall_time  # ended there
    # independently of the runner's test: the CoM is more than 0.25 m from the last stance
    com = result.recording.com[-1, :2]
    last = np.array([f[1:3] for f in result.recording.footsteps[-2:]])
    assert float(np.linalg.norm(com - last.mean(axis=0))) > 0.2


def test_the_same_goal_walk_with_is_mpc_does_not_fall() -> None:
    stable = {**SCENARIO, "ismpc": {"horizon": 0.6}}
    metrics = run_scenario(parse_scenario(stable, source="divergence test")).metrics_json()
    assert metrics["fell"] is False and metrics["simulated_s"] == 10.0
