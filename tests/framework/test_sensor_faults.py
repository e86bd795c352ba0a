"""Sensor faults in the closed loop (``[[sensor_faults]]``, reduced model, NAO-class): a state
the robot cannot measure, a perception that reports NaN or nothing at all. Each leads to the
supervisor's input-fault stop, logged once, never to an exception; the robot comes to rest on
its feet, and the operator's release resumes the task.

Found by probing (2026-12-18): a state estimate the robot could not give (NaN) raised out of
``FrameworkLoop.tick``, a perception that stopped sampling left its last d_uo in force for good,
and a NaN person position reached the behaviors without a stop."""

from __future__ import annotations

import copy
import logging
import math
from typing import Any

import numpy as np
import pytest

from coexistence.errors import ParameterError, ScenarioError
from coexistence.robots import get_robot
from coexistence.safety import RobotState
from coexistence.safety.input_monitor import FaultKind, InputChannel
from coexistence.safety.requests import StopRequest
from coexistence.safety.states import StopEvent
from coexistence.sim.build import PERCEPTION_TIMEOUT_PERIODS, build_run
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import parse_scenario
from coexistence.sim.sensor_faults import SensorFaultSpec

NAO = get_robot("nao")
DT = 0.01

BASE: dict[str, Any] = {
    "scenario": {"name": "sensor_fault", "robot": "nao", "duration": 12.0},
    "thresholds": {"d_stop": 0.2, "d_evasion": 1.0, "d_footstep": 1.0, "d_track": 2.5},
    "goal_reaching": {"v_max": 0.1},
    "events": [{"time": 0.5, "task": "walking_goal", "goal": [3.0, 0.0]}],
}


def _table(*faults: dict[str, Any], release: float | None = None) -> dict[str, Any]:
    table = copy.deepcopy(BASE)
    table["sensor_faults"] = list(faults)
    if release is not None:
        table["events"].append({"time": release, "release": "locomotion"})
    return table


def _ticks(table: dict[str, Any]) -> tuple[list, list[np.ndarray]]:
    """Step the loop of ``table`` by hand: its ticks and the plant's true CoM after each."""
    scenario = parse_scenario(table, source="sensor fault test")
    setup = build_run(scenario, NAO)
    ticks, truth = [], []
    for k in range(setup.ticks):
        t = setup.start_time + k * DT
        truth.append(setup.plant.measure().com.copy())  # the plant itself, never faulty
        ticks.append(setup.loop.tick(t))
        setup.crowd.step(t, DT, setup.plant.world_com[:2])
    return ticks, truth


def _first_stop(ticks: list) -> Any:
    return next(k for k in ticks if k.supervisor.state is RobotState.STOPPING)


def _input_fault(tick: Any, channel: InputChannel, kind: FaultKind) -> bool:
    """The tick's stop is an input-fault stop with a fault of ``kind`` on ``channel``."""
    stop = tick.supervisor.request(StopRequest)
    faults = {(f.channel, f.kind) for f in tick.supervisor.faults}
    return stop is not None and StopEvent.INPUT_FAULT in stop.events and (channel, kind) in faults


@pytest.mark.parametrize("start", [4.0, 4.13, 4.27, 4.41])  # single and double support
def test_a_state_fault_stops_the_walk_on_the_predicted_state_which_is_exact_here(
    start: float, caplog: pytest.LogCaptureFixture
) -> None:
    ticks, truth = _ticks(_table({"sensor": "state", "start": start, "end": start + 0.8}))
    stop = _first_stop(ticks)
    assert stop.t == pytest.approx(start, abs=1e-9)  # the first faulty tick
    assert _input_fault(stop, InputChannel.ROBOT_SPEED, FaultKind.NOT_FINITE)
    faulty = [i for i, k in enumerate(ticks) if start <= k.t < start + 0.8]
    # the reduced model is the LIP: the state carried forward is the true one, to rounding
    err = max(float(np.abs(ticks[i].state.com - truth[i]).max()) for i in faulty)
    assert err < 1e-9
    final = ticks[-1]
    assert final.supervisor.state is RobotState.STOPPING  # latched: the operator releases
    assert np.linalg.norm(final.state.com_velocity) < 1e-3  # at rest
    warnings = [r for r in caplog.records if "state measurement rejected" in r.message]
    assert len(warnings) == 1 and warnings[0].levelno == logging.WARNING


def test_after_a_state_fault_the_release_resumes_the_goal() -> None:
    table = _table({"sensor": "state", "start": 4.0, "end": 4.5}, release=6.0)
    table["scenario"]["duration"] = 45.0
    metrics = run_scenario(parse_scenario(table, source="t")).metrics_json()
    assert metrics["fell"] is False
    assert metrics["goals_reached_s"] and metrics["goals_reached_s"][0] > 31.9  # 2 s stopped
    assert metrics["final_state"] == "idle"
    causes = [(t["time"], t["cause"]) for t in metrics["transitions"]]
    assert (4.0, "emergency stop event") in causes and (6.0, "operator release") in causes
    (reaction,) = metrics["sensor_faults"]
    assert reaction["stop_s"] == pytest.approx(4.0) and reaction["reaction_s"] == 0.0
    assert 0.0 < reaction["standstill_s"] < 1.0  # the capture-point stop: about one step
    assert metrics["fault_stops_missed"] == 0
    assert metrics["max_fault_standstill_s"] == reaction["standstill_s"]


def test_a_state_fault_from_the_first_tick_stops_the_standing_robot() -> None:
    ticks, truth = _ticks(_table({"sensor": "state", "start": 0.0, "end": 1.0}))
    assert ticks[0].supervisor.state is RobotState.STOPPING
    assert all(np.abs(k.state.com - c).max() < 1e-9 for k, c in zip(ticks, truth, strict=True))


def test_a_nan_perception_stops_at_its_first_sample() -> None:
    ticks, _ = _ticks(_table({"sensor": "perception", "kind": "nan", "start": 4.0, "end": 4.3}))
    stop = _first_stop(ticks)
    assert 4.0 <= stop.t <= 4.0 + 1.0 / 30.0 + DT  # the first sample in the window
    assert _input_fault(stop, InputChannel.D_UO, FaultKind.NOT_FINITE)
    assert all(k.supervisor.state is not RobotState.LOCOMOTION for k in ticks if k.t >= stop.t)


def test_a_perception_dropout_stops_within_the_perception_and_input_timeouts(caplog) -> None:
    ticks, _ = _ticks(_table({"sensor": "perception", "kind": "dropout", "start": 4.0, "end": 6.0}))
    stop = _first_stop(ticks)
    # the last sample is before 4.0 s: d_uo is missing once it is older than the perception
    # timeout, and stale once held for the supervisor's input timeout (0.1 s)
    perception_timeout = PERCEPTION_TIMEOUT_PERIODS / 30.0 + DT
    assert 4.0 < stop.t <= 4.0 + perception_timeout + 0.1 + 2 * DT
    assert _input_fault(stop, InputChannel.D_UO, FaultKind.STALE)
    assert sum("no perception sample" in r.message for r in caplog.records) == 1


def test_without_a_fault_the_walk_does_not_stop() -> None:
    ticks, _ = _ticks(_table())
    assert all(k.supervisor.state is not RobotState.STOPPING for k in ticks)


def test_bad_fault_tables_are_errors_that_say_what_was_expected() -> None:
    with pytest.raises(ParameterError, match="after its start"):
        SensorFaultSpec("state", 2.0, 2.0)
    with pytest.raises(ParameterError, match="time >= 0"):
        SensorFaultSpec("perception", -1.0, 2.0, kind="dropout")
    with pytest.raises(ParameterError, match="kind = 'nan'"):
        SensorFaultSpec("state", 1.0, 2.0, kind="dropout")
    with pytest.raises(ParameterError, match="after its start"):
        SensorFaultSpec("state", 1.0, math.nan)
    with pytest.raises(ScenarioError, match="sensor"):
        parse_scenario(_table({"sensor": "camera", "start": 1.0, "end": 2.0}), source="t")
    walk = {
        "scenario": {"name": "w", "robot": "nao", "duration": 2.0},
        "sensor_faults": [{"sensor": "state", "start": 1.0, "end": 2.0}],
    }
    with pytest.raises(ScenarioError, match="input-fault stop"):
        parse_scenario(walk, source="t")


def test_the_full_body_takes_a_state_fault_and_a_dropout_without_falling() -> None:
    """NAO full body walking to a goal: the state cannot be measured at 3.0-3.5 s (the
    generators plan from the predicted state while the physics goes on), released at 6 s,
    then perception drops out at 7.0-7.5 s: two input-fault stops, at rest, no fall, the
    measured ZMP inside the support polygon throughout."""
    table = _table(
        {"sensor": "state", "start": 3.0, "end": 3.5},
        {"sensor": "perception", "kind": "dropout", "start": 7.0, "end": 7.5},
        release=6.0,
    )
    table["scenario"].update(model="fullbody", duration=9.0)
    metrics = run_scenario(parse_scenario(table, source="t")).metrics_json()
    assert metrics["fell"] is False and metrics["max_r_fall"] < 0.7
    state, dropout = metrics["sensor_faults"]
    assert state["stop_s"] == pytest.approx(3.0)
    assert 7.0 < dropout["stop_s"] <= 7.0 + PERCEPTION_TIMEOUT_PERIODS / 30.0 + 0.1 + 3 * DT
    assert metrics["max_fault_standstill_s"] < 1.0
    assert metrics["zmp_left_support_polygon"] is False and metrics["min_zmp_margin_m"] > 0.005
    assert metrics["final_state"] == "stopping" and metrics["final_at_rest"] is True


def _resumed_walk_recovery(fault: str, onset: float) -> dict[str, Any]:
    """The IS-MPC recovery figures of a walk stopped by a 0.3 s ``fault`` at ``onset`` (s) and
    resumed 1 s after it (the sensor_faults campaign's episode, cut 2.5 s after the onset)."""
    table = _table(
        {
            "sensor": "state" if fault == "state" else "perception",
            "kind": "nan" if fault == "state" else fault,
            "start": onset,
            "end": onset + 0.3,
        },
        release=onset + 1.3,
    )
    table["events"][0]["goal"] = [2.5, 0.0]
    table["scenario"]["duration"] = onset + 2.5
    metrics = run_scenario(parse_scenario(table, source="t")).metrics_json()
    assert metrics["fell"] is False
    assert metrics["walks"] == 2  # the resumed walk started
    recovery = metrics["mpc_recovery"]
    assert isinstance(recovery, dict)
    return recovery


def test_a_walk_resumed_after_a_fault_stop_needs_no_recovery_ladder() -> None:
    """A stop can leave one foot ahead with the CoM at rest over it: here the right foot, the
    first support, 2.9 cm ahead of the left. The resumed walk starts inside an initial-stance
    box lengthened by the feet's offset; before, its first cycle was infeasible and the
    recovery ladder widened the ZMP box to the sole for 26 cycles."""
    recovery = _resumed_walk_recovery("state", 5.0)
    assert recovery["widened_cycles"] == 0 and recovery["softened_cycles"] == 0
