"""The protective separation of a walking robot (ISO/TS 15066; ``StopEvent.
PROTECTIVE_SEPARATION``): the shipped crossing base, a person at 0.6 m/s crossing 1 m ahead of
NAO walking to its goal, with the stop on (default) and off (the thesis: E1 at d_stop)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coexistence.campaigns.shipped import CAMPAIGN_DIR
from coexistence.safety import RobotState, StopEvent
from coexistence.sim.runner import RunResult, run_scenario
from coexistence.sim.scenario import SupervisorSection, load_scenario

BASE = CAMPAIGN_DIR / "bases" / "crossing.toml"


def _run(protective: bool) -> RunResult:
    scenario = load_scenario(BASE)
    section = dataclasses.replace(
        scenario.supervisor or SupervisorSection(), protective_stop=protective
    )
    return run_scenario(dataclasses.replace(scenario, supervisor=section))


@pytest.fixture(scope="module")
def runs() -> dict[bool, RunResult]:
    return {flag: _run(flag) for flag in (True, False)}


def _first_stop(run: RunResult) -> tuple[float, frozenset[StopEvent]]:
    for tick in run.ticks:
        stop = tick.supervisor
        if stop.state is RobotState.STOPPING:
            request = next(r for r in stop.requests if hasattr(r, "events"))
            return tick.t, request.events
    raise AssertionError("the robot never stopped")


def test_without_it_the_person_touches_the_still_stepping_robot(runs) -> None:
    m = runs[False].metrics_json()
    assert m["contact_while_moving"] is True  # the thesis's E1 comes too late at 0.6 m/s
    _, events = _first_stop(runs[False])
    assert StopEvent.E1 in events and StopEvent.PROTECTIVE_SEPARATION not in events


def test_with_it_the_robot_stands_before_the_person_arrives(runs) -> None:
    run = runs[True]
    m = run.metrics_json()
    assert m["contact_while_moving"] is False and m["fell"] is False
    t_protective, events = _first_stop(run)
    assert events == frozenset({StopEvent.PROTECTIVE_SEPARATION})
    t_e1, _ = _first_stop(runs[False])
    assert t_protective < t_e1 - 0.3  # earlier than E1, by more than a step
    margins = [tick.separation_margin for tick in run.ticks]
    k = next(i for i, tick in enumerate(run.ticks) if tick.t >= t_protective - 1e-9)
    assert margins[k] is not None and margins[k] < 0.0  # the tick that stopped it
    assert all(m is None or m >= 0.0 for m in margins[:k])


def test_the_margin_is_the_clearance_less_the_iso_separation(runs) -> None:
    """An independent S_p from the scenario's true motion (the person at 0.6 m/s straight at
    the robot's path, the robot's CoM velocity, no estimate): the loop's margin, from the
    tracked estimate with one standard deviation added to the person's speed, is at most 3.5 cm
    less conservative (3.2 cm measured at the window's first ticks since the perception samples
    on its own 30 Hz clock, 3.0 cm when it sampled every 40 ms) and at most 12 cm more."""
    run = runs[True]
    t_r = 1.0 / 30.0 + 0.01  # no latency; the 30 Hz perception period and the tick
    t_s = 2 * (0.2 + 0.1) + 0.2  # NAO's IS-MPC gait: two steps and one more single support
    z = 3 * 0.01 + 0.01  # 3 sigma of the 1 cm perception noise, 1 cm for the robot
    person = np.array([1.0, 6.3])
    velocity = np.array([0.0, -0.6])
    errors = []
    for tick in run.ticks:
        if tick.separation_margin is None or not 6.0 <= tick.t <= 8.5:
            continue
        robot = tick.state.com
        where = person + velocity * tick.t
        d = robot - where
        u = d / np.linalg.norm(d)
        v_h = max(0.0, float(u @ velocity))
        v_r = max(0.0, -float(tick.state.com_velocity @ u))
        s_p = v_h * (t_r + t_s) + v_r * t_r + v_r * t_s + z
        clearance = float(np.linalg.norm(d)) - 0.25 - 0.15
        errors.append(tick.separation_margin - (clearance - s_p))
    assert len(errors) > 100
    assert -0.12 <= min(errors) and max(errors) <= 0.035
