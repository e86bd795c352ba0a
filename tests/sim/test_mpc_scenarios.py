"""The shipped IS-MPC scenarios (issue 3): invariants at every sample, and what each shows."""

import numpy as np
import pytest

from coexistence.sim.scenario import Scenario, load_scenario_file, shipped_scenarios

from .shipped import run_shipped

MPC_SCENARIOS = [
    p.stem
    for p in shipped_scenarios()
    if isinstance(s := load_scenario_file(p), Scenario)
    and s.scenario.model == "lipm"
    and not s.is_framework
    and s.gait.generator == "ismpc"
    and s.ismpc is not None
    and s.ismpc.formulation != "standard"
    and s.emergency_stop is None  # a stop uses the whole sole, not the walking ZMP box
]
TOL = 1e-6


run = run_shipped


@pytest.mark.parametrize("name", MPC_SCENARIOS)
def test_invariants_hold_at_every_sample(name: str) -> None:
    result = run(name)
    m = result.metrics_json()
    assert np.min(result.recording.zmp_margin) >= -TOL  # ZMP in the support polygon
    assert m["max_zmp_constraint_violation_m"] <= TOL  # eq. 3.13
    assert m["max_kinematic_violation_m"] <= TOL  # eq. 3.14
    assert m["max_yaw_step_violation_rad"] <= 1e-9  # theta_max of eq. 3.11
    assert m["diverged"] is False and m["com_bounded"] is True
    assert m["solver_failures"] == 0 and m["solver_fallbacks"] == 0
    assert np.all(np.isfinite(result.recording.com))


def test_straight_walk_tracks_the_reference() -> None:
    m = run("ismpc_straight").metrics_json()
    vx, vy = m["mean_velocity_m_s"]  # type: ignore[misc]
    assert vx == pytest.approx(0.1, rel=0.15)  # includes the start from rest
    assert abs(vy) < 0.005


def test_turning_rate_matches_omega() -> None:
    m = run("ismpc_turn").metrics_json()
    assert m["mean_turn_rate_rad_s"] == pytest.approx(0.2, rel=0.03)


def test_velocity_steps_are_followed() -> None:
    """Sideways left then right, backwards, turning on the spot, then stepping in place (with
    a zero reference and fixed step timing the IS-MPC steps in place; stopping is the
    emergency stop's job)."""
    rec = run("ismpc_velocity_steps").recording

    def mean_velocity(t0: float, t1: float) -> np.ndarray:
        window = (rec.t > t0) & (rec.t < t1)
        return np.mean(rec.com_vel[window, :2], axis=0)

    assert mean_velocity(1.0, 4.0)[0] > 0.05
    assert mean_velocity(9.0, 12.0)[1] < -0.02  # sideways, right
    assert mean_velocity(13.0, 16.0)[0] < -0.03  # backwards
    turned = rec.footsteps[rec.footsteps[:, 0] > 16.0, 3]
    assert turned[-1] - turned[0] == pytest.approx(0.3 * 4.0, rel=0.1)  # on the spot
    stepping = rec.t > 21.0
    assert np.ptp(rec.com[stepping, 0]) < 0.03  # no drift while stepping in place


def test_push_is_recovered_by_replanned_footsteps() -> None:
    """The pushed walk stays balanced, and the first step after the push lands farther
    forward than in the same walk unpushed (the MPC re-planned the footstep, Fig. 7.11)."""
    pushed, free = run("ismpc_push").recording, run("ismpc_straight").recording
    after = pushed.footsteps[:, 0] > 6.05
    first = pushed.footsteps[after][0]
    same = free.footsteps[np.isclose(free.footsteps[:, 0], first[0])][0]
    assert first[1] > same[1] + 0.005


def test_standard_mpc_diverges_at_short_horizon_where_ismpc_stays_bounded() -> None:
    """Fig. 3.4/3.5: at T_h = 0.6 s (k = 0.1) the standard MPC diverges, IS-MPC does not; at
    T_h = 0.9 s both stay bounded."""
    short_std = run("horizon_short_standard").metrics_json()
    assert short_std["diverged"] is True and short_std["com_bounded"] is False
    assert 0.5 < short_std["diverged_at_s"] < 3.0  # type: ignore[operator]
    for name in ("horizon_short_ismpc", "horizon_long_ismpc", "horizon_long_standard"):
        assert run(name).metrics_json()["diverged"] is False, name
