"""The predicted evasion and its stop outcome in the encounter scenario (issue #15)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from coexistence.campaigns.dotted import set_path
from coexistence.data import data_dir
from coexistence.errors import ScenarioError
from coexistence.sim.runner import RunResult, check_metric_keys, run_scenario
from coexistence.sim.scenario import parse_scenario, read_toml

BASE = data_dir("campaigns") / "bases" / "encounter.toml"


def encounter(angle_deg: float, speed: float, *, people: int = 1, **extra: Any) -> dict:
    """The base table with ``people`` line walkers from ``angle_deg`` (+-50 deg) at ``speed``."""
    table = read_toml(BASE)
    table["humans"] = table["humans"][:people]
    for i, offset in enumerate((0.0, 50.0, -50.0)[:people]):
        a = math.radians(angle_deg + offset)
        u = (math.cos(a), math.sin(a))
        set_path(table, f"humans.{i}.start", [4.0 * u[0], 4.0 * u[1]])
        set_path(table, f"humans.{i}.velocity", [-speed * u[0], -speed * u[1]])
    for key, value in extra.items():
        set_path(table, key, value)
    return table


def run(table: dict) -> RunResult:
    return run_scenario(parse_scenario(table, source="encounter test"))


def test_a_fast_head_on_walker_meets_a_robot_that_stopped_at_once() -> None:
    result = run(encounter(0.0, 1.4, **{"scenario.duration": 6.0}))
    m = result.metrics_json()
    assert m["evasion_choices"] == {"infeasible": 1}
    assert m["evasions"] == 0 and m["infeasible_evasions"] == 1
    assert m["contact_at_standstill"] is True  # the line walker walks into it...
    assert m["contact_while_moving"] is False  # ...but never while it moves
    assert m["moving_at_closest_approach"] is False
    assert m["trigger_to_standstill_s"] == 0.0  # it stood when evasion became infeasible
    assert "E2" in m["final_stop_events"]  # the contact is an E2: the operator releases it
    assert m["ended_stopped_clear"] is False


def test_the_recorded_separation_is_the_disc_clearance_at_every_tick() -> None:
    result = run(encounter(90.0, 0.6, people=2, **{"scenario.duration": 8.0}))
    rec = result.recording
    sep = rec.extra["separation"]
    humans, com = rec.extra["humans"], rec.com[:, :2]
    assert sep.shape == humans.shape[:2]
    expected = np.hypot(*(humans - com[:, None, :]).transpose(2, 0, 1)) - 0.25 - 0.15
    np.testing.assert_allclose(sep, expected, atol=1e-12)
    m = result.metrics_json()
    assert m["min_separation_overall_m"] == pytest.approx(float(np.nanmin(sep)))
    assert min(m["min_separation_m"].values()) == pytest.approx(float(np.nanmin(sep)))


def test_a_slow_walker_at_it_is_infeasible_at_d_evasion_1_m() -> None:
    """With the thesis trigger (d_uo < d_evasion): from 1.4 m (centre) a 0.3 m/s walker
    passes a sidestepping NAO at 0.21 m: below S_p = 0.38 m (docs/evasion.md), so the robot
    stands and the walker walks into it."""
    table = encounter(90.0, 0.3, **{"scenario.duration": 20.0, "evasion.trigger": "distance"})
    m = run(table).metrics_json()
    assert m["evasions"] == 0 and m["evasion_choices"] == {"infeasible": 1}
    assert m["contact_at_standstill"] and not m["contact_while_moving"]


@pytest.mark.parametrize("angle", [0.0, 90.0, 180.0])
def test_a_slow_walker_at_it_is_evaded_on_the_predicted_trigger(angle: float) -> None:
    """The base's early trigger: the same walker, predicted from d_track (2.5 m) to come
    within 0.5 m, is evaded before it reaches d_evasion and never comes within its S_p of
    0.38 m (0.3 m/s; docs/evasion.md), the robot moving or not."""
    m = run(encounter(angle, 0.3, **{"scenario.duration": 22.0})).metrics_json()
    start = m["transitions"][0]
    assert start["behavior"] == "evasion" and "approach predicted" in start["cause"]
    # at the trigger the walker was still outside d_evasion = 1 m: 4 m - 0.3 m/s * t - 0.4 m
    assert 4.0 - 0.3 * start["time"] - 0.4 > 1.0
    assert m["evasions"] >= 1 and m["infeasible_evasions"] == 0
    assert m["contact_while_moving"] is False and m["contact_at_standstill"] is False
    assert m["min_separation_overall_m"] > 0.38
    assert m["final_state"] == "idle" and m["ended_stopped_clear"] is False


@pytest.mark.parametrize("angle", [0.0, 90.0, 180.0])
def test_a_slow_walker_at_it_is_evaded_from_d_evasion_2_m(angle: float) -> None:
    table = encounter(
        angle,
        0.3,
        **{
            "scenario.duration": 22.0,
            "thresholds.d_evasion": 2.0,
            "thresholds.d_footstep": 2.0,
            "thresholds.d_track": 3.0,
            "evasion.trigger": "distance",
        },
    )
    m = run(table).metrics_json()
    assert m["evasions"] >= 1
    assert m["contact_while_moving"] is False and m["contact_at_standstill"] is False
    assert m["min_separation_overall_m"] > 0.2


def test_the_new_metrics_are_known_to_expectations() -> None:
    table = encounter(0.0, 0.3)
    table["expect"] = [{"kind": "metric", "key": "min_separation_overall_m", "min": 0.0}]
    check_metric_keys(parse_scenario(table, source="t"))  # accepted
    table["expect"] = [{"kind": "metric", "key": "min_separation_overal_m", "min": 0.0}]
    with pytest.raises(ScenarioError):
        check_metric_keys(parse_scenario(table, source="t"))


@pytest.mark.parametrize(
    ("extra", "named"),
    [
        ({"evasion.choice": "thesis"}, "trigger"),
        ({"evasion.trigger_clearance": 0.2}, "trigger_clearance"),  # at d_stop
        ({"evasion.trigger_clearance": -1.0}, "trigger_clearance"),
    ],
)
def test_a_predicted_trigger_it_cannot_use_is_refused(extra: dict, named: str) -> None:
    with pytest.raises(ScenarioError, match=named):
        run(encounter(0.0, 0.3, **{"scenario.duration": 1.0, **extra}))


def test_a_planner_error_in_the_early_trigger_is_no_early_start_and_no_crash(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A refused plan (a CoexistenceError) in the early trigger's choice starts no evasion;
    at d_evasion the thesis trigger meets the same error and stops the robot."""
    import coexistence.framework.loop as loop_module
    from coexistence.errors import CoexistenceError

    def refuse(*args: object, **kwargs: object) -> None:
        raise CoexistenceError("planner refused")

    monkeypatch.setattr(loop_module, "choose_maneuver", refuse)
    m = run(encounter(0.0, 0.3, **{"scenario.duration": 12.0})).metrics_json()
    assert m["evasions"] == 0 and m["infeasible_evasions"] == 0
    assert all("approach predicted" not in x["cause"] for x in m["transitions"])
    assert "evasion_infeasible" in m["final_stop_events"]
    assert m["contact_while_moving"] is False


def test_no_tick_plans_more_than_a_few_evasion_maneuvers(monkeypatch: pytest.MonkeyPatch) -> None:
    """The candidates of the predicted choice are planned a few per control period while the
    robot stands with a person tracked, so the early trigger's first choice plans only the
    thesis maneuver and the chosen one: no tick plans more than CANDIDATES_PER_TICK + 2."""
    import coexistence.behaviors.evasion.choice as choice_module
    import coexistence.framework.loop as loop_module

    counts: list[int] = []
    plan, tick = choice_module.plan_maneuver, loop_module.FrameworkLoop.tick

    def counted_plan(*args: Any, **kwargs: Any) -> Any:
        counts[-1] += 1
        return plan(*args, **kwargs)

    def counted_tick(self: Any, t: float) -> Any:
        counts.append(0)
        return tick(self, t)

    monkeypatch.setattr(choice_module, "plan_maneuver", counted_plan)
    monkeypatch.setattr(loop_module.FrameworkLoop, "tick", counted_tick)
    m = run(encounter(0.0, 0.3, **{"scenario.duration": 8.0})).metrics_json()
    assert m["evasions"] == 1  # the early trigger started it
    assert max(counts) <= loop_module.CANDIDATES_PER_TICK + 2
    # the default 32 candidates (16 headings x 2 straight distances), over 8 ticks
    assert sum(c == loop_module.CANDIDATES_PER_TICK for c in counts) == 8
