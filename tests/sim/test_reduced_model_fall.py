"""A reduced-model framework run whose LIPM diverges has fallen: the run ends and says so; a
push on a standing reduced model is applied (it was ignored) and felled it beyond its limit.

Before, only walk runs (``[[commands]]``) ended at ``[ismpc] divergence_distance``; a framework
run (``[[events]]``) whose IS-MPC lost the CoM kept integrating the diverging LIPM to the end
(a CoM at 1e47 m in a 45 s goal walk) and reported ``fell = false``.
"""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.gait.footsteps import Footstep, Side
from coexistence.gait.support import convex_hull, foot_rectangle
from coexistence.robots.nao import NAO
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


def _pushed_standing(impulse: tuple[float, float]) -> dict[str, object]:
    scenario = {
        "scenario": {"name": "pushed_standing_lipm", "robot": "nao", "duration": 4.0,
                     "description": "an idle reduced-model robot pushed at 0.5 s"},
        "thresholds": SCENARIO["thresholds"],
        "pushes": [{"time": 0.5, "impulse": list(impulse)}],
    }  # fmt: skip
    result = run_scenario(parse_scenario(scenario, source="standing push test"))
    return {"metrics": result.metrics_json(), "com": result.recording.com}


@pytest.mark.parametrize("direction", [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0)])
def test_a_standing_reduced_model_takes_pushes_up_to_its_capture_limit(
    direction: tuple[float, float],
) -> None:
    """Recoverable iff the capture point jump J / (m eta) stays inside the double support
    polygon: J_max = m eta d, d the distance from the CoM to the polygon's edge along the push
    (computed here from the feet and the sole, independently of the plant)."""
    feet = (
        Footstep(0.0, NAO.step.step_width / 2, 0.0, Side.LEFT),
        Footstep(0.0, -NAO.step.step_width / 2, 0.0, Side.RIGHT),
    )
    polygon = convex_hull(np.vstack([foot_rectangle(f, NAO.foot) for f in feet]))
    u = np.array(direction)
    reach = max(float(u @ v) for v in polygon)  # the polygon is symmetric about the CoM axes
    j_max = NAO.mass * NAO.lip.eta * reach
    held = _pushed_standing(tuple(0.9 * j_max * u))
    assert held["metrics"]["fell"] is False
    com = held["com"]
    assert float(np.max(np.abs(com[-1, :2]))) < 1e-3  # back over the stance centre
    assert float(np.max(np.abs(com[:, :2]))) > 0.005  # it did move: the push was applied
    fallen = _pushed_standing(tuple(1.1 * j_max * u))
    assert fallen["metrics"]["fell"] is True


def test_the_recovery_ladders_fall_condition_puts_the_supervisor_in_falling() -> None:
    """A push no plan can take (8 N s sideways on the 5.3 kg NAO set walking): the IS-MPC's
    fall condition (issue 14) is r_fall = 1 for the supervisor, which enters falling (the
    safe fall) before the LIPM has diverged."""
    walking = {**SCENARIO, "ismpc": {}, "pushes": [{"time": 2.0, "impulse": [0.0, 8.0]}]}
    metrics = run_scenario(parse_scenario(walking, source="ladder test")).metrics_json()
    recovery = metrics["mpc_recovery"]
    assert isinstance(recovery, dict) and recovery["fall_requested"] is True
    to_falling = [e for e in metrics["transitions"] if e["to"] == "falling"]
    assert to_falling and metrics["fell"] is True
    assert 2.0 <= to_falling[0]["time"] < metrics["fall_time_s"]
    # a push the ladder takes (1 N s) raises nothing and never reaches falling
    light = {**walking, "pushes": [{"time": 2.0, "impulse": [0.0, 1.0]}]}
    calm = run_scenario(parse_scenario(light, source="ladder test")).metrics_json()
    assert calm["fell"] is False and "falling" not in calm["states_visited"]
