"""Every shipped framework scenario on the reduced model meets the expectations written in it
(issue 8), and the demo's timeline follows the sequence of thesis Fig. 7.15."""

from pathlib import Path

import pytest

from coexistence.sim.expectations import check_expectations
from coexistence.sim.scenario import Scenario, load_scenario_file, shipped_scenarios

from .shipped import run_shipped

FRAMEWORK = [
    p.stem
    for p in shipped_scenarios()
    if isinstance(s := load_scenario_file(p), Scenario)
    and s.is_framework
    and s.scenario.model == "lipm"
]


@pytest.mark.parametrize("name", FRAMEWORK)
def test_framework_scenario_meets_its_expectations(name: str) -> None:
    result = run_shipped(name)
    scenario = result.scenario
    assert scenario.expect, f"{name} ships without expectations"
    verdicts = check_expectations(scenario.expect, result.metrics_json(), result.timeline)
    failed = [f"{v.expectation}: {v.detail}" for v in verdicts if not v.passed]
    assert not failed, failed


def test_demo_timeline_follows_fig_7_15() -> None:
    """idle + tracking -> evasion (locomotion) -> idle + tracking -> locomotion to the goal with
    footstep adaptation -> idle at the goal."""
    result = run_shipped("framework_demo_lipm")
    assert result.timeline is not None
    phases: list[tuple[str, frozenset[str]]] = []
    for sample in result.timeline.samples:
        entry = (sample.state.value, frozenset(b.value for b in sample.behaviors))
        if not phases or phases[-1] != entry:
            phases.append(entry)
    states = [s for s, _ in phases]
    compressed = [s for i, s in enumerate(states) if i == 0 or s != states[i - 1]]
    assert compressed == ["idle", "locomotion", "idle", "locomotion", "idle"]

    def first(state: str, behavior: str, without: str = "") -> int:
        return next(
            i
            for i, (s, b) in enumerate(phases)
            if s == state and behavior in b and without not in b
        )

    assert first("idle", "visual_tracking") < first("locomotion", "evasion")
    walking_adaptation = first("locomotion", "footstep_adaptation", without="evasion")
    assert first("locomotion", "evasion") < walking_adaptation
    m = result.metrics_json()
    assert m["goals_reached_s"] and m["collision"] is False


def test_framework_outputs_include_the_timeline_plot(tmp_path: Path) -> None:
    from coexistence.sim.outputs import write_outputs

    files = write_outputs(run_shipped("evasion_infeasible"), tmp_path)
    assert (tmp_path / "timeline.png") in files


@pytest.mark.slow
def test_full_body_demo_meets_its_expectations() -> None:
    """The demo of Fig. 7.15 on the MuJoCo full body (about a minute without video)."""
    result = run_shipped("framework_demo")
    verdicts = check_expectations(result.scenario.expect, result.metrics_json(), result.timeline)
    failed = [f"{v.expectation}: {v.detail}" for v in verdicts if not v.passed]
    assert not failed, failed
    assert result.metrics_json()["fell"] is False
