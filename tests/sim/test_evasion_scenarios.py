"""The shipped evasion scenarios (issue 4), run through the whole framework loop."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from coexistence.safety import RobotState
from coexistence.sim.run_file import run_scenario_file
from coexistence.sim.scenario import resolve_scenario_path

from .shipped import run_shipped

run = run_shipped


@pytest.mark.parametrize("name", ["evasion_move_aside", "evasion_move_back"])
def test_evasions_keep_balance_and_never_collide(name: str) -> None:
    result = run(name)
    m = result.metrics_json()
    assert m["collision"] is False
    assert m["evasions"] >= 1 and m["infeasible_evasions"] == 0
    assert np.min(result.recording.zmp_margin) >= -1e-9  # ZMP in the support polygon
    assert np.all(np.isfinite(result.recording.com))
    # The closed-form CoM starts every maneuver at rest: no velocity jumps between ticks.
    dv = np.diff(result.recording.com_vel[:, :2], axis=0)
    assert np.max(np.abs(dv)) < 0.05  # m/s per 10 ms tick (the LIP's own accelerations)


def test_move_aside_evades_both_people_and_returns_to_idle() -> None:
    m = run("evasion_move_aside").metrics_json()
    assert m["final_state"] == "idle"
    starts = [t for t in m["transitions"] if t["behavior"] == "evasion" and t["to"] == "locomotion"]  # type: ignore[index, union-attr]
    assert len(starts) >= 2  # the walker, then the crosser
    assert "stopping" not in m["states_visited"]  # never came inside d_stop
    for clearance in m["min_separation_m"].values():  # type: ignore[union-attr]
        assert clearance > 0.2  # d_stop


def test_move_back_from_a_slower_person_ends_with_the_separation_growing() -> None:
    """The person walks at 0.1 m/s, the robot backs away at Delta / T_s = 0.146 m/s: over
    every maneuver the separation grows, and the robot ends beyond d_evasion, idle."""
    result = run("evasion_move_back")
    rec = result.recording
    gap = np.linalg.norm(rec.extra["humans"][:, 0] - rec.com[:, :2], axis=1)
    moving = rec.extra["state"] == list(RobotState).index(RobotState.LOCOMOTION)
    edges = np.flatnonzero(np.diff(moving.astype(int)))
    starts, ends = edges[::2] + 1, edges[1::2] + 1
    assert len(starts) >= 2
    for i, j in zip(starts, ends, strict=False):
        assert gap[j] > gap[i], (rec.t[i], rec.t[j])
    m = result.metrics_json()
    assert m["final_state"] == "idle"
    assert rec.extra["d_uo"][-1] > 1.0  # d_evasion


def test_cli_writes_evasion_plots(tmp_path: Path) -> None:
    summary = run_scenario_file(resolve_scenario_path("evasion_move_aside"), tmp_path)
    names = {f.name for f in summary.files}
    assert {"timeline.png", "evasion_unicycle.png", "evasion_footsteps.png"} <= names
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["response_time_median_ms"] is not None
    assert set(metrics["min_separation_m"]) == {"walker", "crosser"}


def test_pursuit_evasion_unicycles_converge_to_the_limit_cycle(tmp_path: Path) -> None:
    summary = run_scenario_file(resolve_scenario_path("pursuit_evasion_unicycles"), tmp_path)
    m = summary.metrics
    assert abs(float(m["final_relative_orientation_rad"]) - math.pi / 2) < 0.05  # type: ignore[arg-type]
    assert float(m["final_radius_m"]) == pytest.approx(0.5, rel=0.02)  # type: ignore[arg-type]


def test_mpc_based_evasion_feeds_the_unicycle_velocities_to_the_ismpc() -> None:
    """evasion_mpc: the evasion runs through the IS-MPC (a walk, no planned gait) with the
    unicycle's backward speed as reference, and the robot backs away without collision."""
    result = run("evasion_mpc")
    m = result.metrics_json()
    assert m["walks"] >= 1 and m["evasions"] >= 1 and m["collision"] is False
    reference = result.recording.extra["reference"]
    moving = reference[:, 0] != 0.0
    assert np.any(moving)
    # v = -|v_bar| and omega = +-k or 0 (eq. 5.4-5.5), both times the supervisor's velocity
    # scale factor (the person is inside d_scale): their ratio stays k / |v_bar| = 2.
    v, omega = reference[moving, 0], reference[moving, 2]
    assert np.all(v < 0.0) and np.all(-v <= 0.1 + 1e-12)
    turning = omega != 0.0
    assert np.any(turning)
    np.testing.assert_allclose(np.abs(omega[turning] / v[turning]), 0.2 / 0.1)
