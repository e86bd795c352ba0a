"""The metric names an ``[[expect]]`` may use are known before the run, for every kind of run
and both plants: what a run writes is within :func:`~coexistence.sim.runner.metric_names`
(checked on real short runs), and every shipped scenario's expectations name known keys."""

from __future__ import annotations

import dataclasses

import pytest

from coexistence.errors import ScenarioError
from coexistence.sim.expectations import Expectation
from coexistence.sim.pursuit_run import run_pursuit_evasion
from coexistence.sim.runner import check_metric_keys, metric_names, run_scenario
from coexistence.sim.scenario import (
    Scenario,
    load_scenario,
    load_scenario_file,
    resolve_scenario_path,
    shipped_scenarios,
    with_duration,
)


def _short(name: str, duration: float) -> Scenario:
    scenario = with_duration(load_scenario(resolve_scenario_path(name)), duration)
    assert isinstance(scenario, Scenario)
    return dataclasses.replace(scenario, expect=())


@pytest.mark.parametrize(
    ("name", "duration"),
    [
        ("zmp_walk", 1.0),  # planned walk
        ("estop_fast", 1.0),  # IS-MPC walk with a stop
        ("framework_demo_lipm", 1.0),  # framework, reduced model
        ("fullbody_walk_nao", 0.3),  # full-body walk
        ("safe_fall_push", 0.3),  # full-body framework
    ],
)
def test_a_run_writes_only_names_known_before_it(name: str, duration: float) -> None:
    scenario = _short(name, duration)
    written = set(run_scenario(scenario).metrics_json())
    unknown = written - metric_names(scenario)
    assert not unknown, f"{name} writes keys metric_names does not know: {sorted(unknown)}"


def test_a_pursuit_evasion_writes_only_its_declared_names(tmp_path) -> None:
    scenario = _short("pe_cylinder_free", 2.0)
    metrics, _ = run_pursuit_evasion(scenario, tmp_path)
    assert set(metrics) <= metric_names(scenario)


@pytest.mark.parametrize("name", ["fullbody_walk_nao", "safe_fall_push", "pe_cylinder_free"])
def test_an_unknown_key_is_refused_before_the_run_on_every_plant_and_kind(name: str) -> None:
    scenario = load_scenario(resolve_scenario_path(name))
    bad = Expectation(kind="metric", key="no_such_metric_m", min=0.0)
    with pytest.raises(ScenarioError, match="no_such_metric_m"):
        check_metric_keys(dataclasses.replace(scenario, expect=(bad,)))


def test_every_shipped_expectation_names_a_known_key() -> None:
    for path in shipped_scenarios():
        scenario = load_scenario_file(path)
        if isinstance(scenario, Scenario):
            check_metric_keys(scenario)  # raises on an unknown key


def test_a_pursuit_evasion_reports_the_cycle_timing_of_both_humanoids(tmp_path) -> None:
    """Issue 17: every IS-MPC run's metrics give its cycle times, the pursuer's generator too
    (the robot's walk first); each generator ran once per control period."""
    scenario = _short("pe_cylinder_free", 1.0)
    metrics, _ = run_pursuit_evasion(scenario, tmp_path)
    timings = metrics["mpc_cycle_timing"]
    assert isinstance(timings, list) and len(timings) == 2
    ticks = round(1.0 / scenario.scenario.control_period) + 1
    for timing in timings:
        assert timing["n_cycles"] == ticks
        assert 0.0 < timing["cycle_cpu_time_median_s"] <= timing["cycle_cpu_time_max_s"]
        shares = [v for k, v in timing.items() if k.startswith("solve_path_share_")]
        assert sum(shares) == pytest.approx(1.0)
