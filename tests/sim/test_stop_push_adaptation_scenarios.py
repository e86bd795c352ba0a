"""The shipped scenarios of issue 5: emergency stops, push recovery, pursuit-evasion among
obstacles with footstep adaptation (thesis sec. 5.2, 5.3, 7.2, 7.3)."""

import functools
from pathlib import Path

import pytest

from coexistence.sim.run_file import RunSummary, run_scenario_file
from coexistence.sim.scenario import resolve_scenario_path

from .shipped import run_shipped

LAMBDA = 0.05  # safety distance of eq. 5.14 (m)


@functools.cache
def run(name: str, tmp: str, duration: float | None = None) -> RunSummary:
    return run_scenario_file(resolve_scenario_path(name), Path(tmp) / name, duration=duration)


@pytest.fixture(scope="module")
def out(tmp_path_factory: pytest.TempPathFactory) -> str:
    return str(tmp_path_factory.mktemp("runs"))


@pytest.mark.parametrize(
    ("name", "steps", "single_support"),
    [
        ("estop_double_support", 0, False),
        ("estop_single_support", 0, True),
        ("estop_fast", 1, False),
    ],
)
def test_emergency_stops_give_the_thesis_outcomes(
    name: str, steps: int, single_support: bool
) -> None:
    """Fig. 7.12-7.14: no step in double support; a stop on one foot in single support; one
    more step at 0.3 m/s. Every stop ends in static balance with the ZMP inside."""
    m = run_shipped(name).metrics_json()
    stop = m["stop"]
    assert isinstance(stop, dict)
    assert stop["reached_static_balance"] is True
    assert stop["steps_to_stop"] == steps
    assert stop["stopped_in_single_support"] is single_support
    assert stop["capture_point_margin_m"] > 0.0  # type: ignore[operator]
    assert m["zmp_left_support_polygon"] is False and m["final_at_rest"] is True


def test_pushed_robot_stepping_in_place_recovers() -> None:
    m = run_shipped("push_stepping_in_place").metrics_json()
    assert m["push_recovered"] is True
    assert m["zmp_left_support_polygon"] is False and m["diverged"] is False


@pytest.mark.parametrize("name", ["pe_cylinder", "pe_wall", "pe_complex"])
def test_footsteps_keep_lambda_from_obstacles_short(name: str, out: str) -> None:
    """No footstep inside a forbidden half-plane, every sole at least lambda from every
    obstacle (first 12 s of each scenario; the full runs are in the slow suite)."""
    m = run(name, out, 12.0).metrics
    assert m["min_half_plane_margin_m"] >= -1e-9  # type: ignore[operator]
    assert m["min_footstep_clearance_m"] >= LAMBDA - 1e-9  # type: ignore[operator]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["pe_cylinder", "pe_wall", "pe_complex"])
def test_footsteps_keep_lambda_from_obstacles_full(name: str, out: str) -> None:
    m = run(name, out).metrics
    assert m["min_half_plane_margin_m"] >= -1e-9  # type: ignore[operator]
    assert m["min_footstep_clearance_m"] >= LAMBDA - 1e-9  # type: ignore[operator]


@pytest.mark.slow
def test_free_pursuit_evasion_of_humanoids_reaches_the_limit_cycle(out: str) -> None:
    """Fig. 7.5/7.8: without obstacles the humanoids circle at relative orientation pi/2."""
    import math

    m = run("pe_cylinder_free", out).metrics
    assert abs(float(m["final_relative_orientation_rad"]) - math.pi / 2) < 0.05  # type: ignore[arg-type]
    assert float(m["final_radius_m"]) == pytest.approx(0.5, rel=0.05)  # type: ignore[arg-type]
