"""Each shipped robot scenario run once per test session (the runs are shared by the tests)."""

import functools

from coexistence.sim.runner import RunResult, run_scenario
from coexistence.sim.scenario import Scenario, load_scenario_file, resolve_scenario_path


@functools.cache
def run_shipped(name: str) -> RunResult:
    """The run of shipped scenario ``name`` (cached)."""
    scenario = load_scenario_file(resolve_scenario_path(name))
    assert isinstance(scenario, Scenario)
    return run_scenario(scenario)
