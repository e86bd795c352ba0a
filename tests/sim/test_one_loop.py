"""The one loop for every run (issue 13), the run kinds and their tables, expectations with
dotted keys and "not evaluated", the summary and the plots of each kind (issue 19)."""

from __future__ import annotations

import json
import math
import tomllib

import numpy as np
import pytest

from coexistence.cli import main
from coexistence.errors import ScenarioError
from coexistence.framework.fixed_task import FixedTask, FixedTaskSupervisor
from coexistence.framework.recording import Recording
from coexistence.gait.timing import FootGeometry
from coexistence.safety import Behavior, RobotState, SafetyInputs, StopAction, StopRequest
from coexistence.sim.expectations import Expectation, check_expectations, metric_value
from coexistence.sim.run_kind import RunKind
from coexistence.sim.runner import check_metric_keys, run_scenario
from coexistence.sim.scenario import (
    FootstepAdaptationSection,
    load_scenario,
    parse_scenario,
    resolve_scenario_path,
)
from coexistence.viz.gait_plots import top_view_figure
from coexistence.world.shapes import Disc

from .shipped import run_shipped

WALK = """
[scenario]
name = "w"
robot = "nao"
duration = 3.0

[[commands]]
time = 0.0
vx = 0.1
"""


def scenario_of(text: str):
    return parse_scenario(tomllib.loads(text), source="w.toml")


@pytest.mark.parametrize(
    ("name", "kind"),
    [
        ("zmp_walk", RunKind.PLANNED_WALK),
        ("ismpc_straight", RunKind.WALK),
        ("fullbody_walk_nao", RunKind.WALK),
        ("framework_demo_lipm", RunKind.FRAMEWORK),
        ("framework_demo", RunKind.FRAMEWORK),
        ("pe_cylinder", RunKind.PURSUIT_EVASION),
    ],
)
def test_the_run_kind_is_derived_in_one_place(name, kind):
    assert load_scenario(resolve_scenario_path(name)).kind is kind


@pytest.mark.parametrize(
    ("extra", "table", "why"),
    [
        ("[evasion]\nspeed = 0.05\n", "evasion", "applies to framework runs"),
        ("[zmp_plan]\nsteps = 2\nstep_length = 0.02\n", "zmp_plan", "generator = 'zmp_plan'"),
        ("[[events]]\ntime = 1.0\nl_battery = 0.1\n", "events", "applies to framework runs"),
        ("[visual_tracking]\ngain = 1.0\n", "visual_tracking", "framework runs"),
    ],
)
def test_a_table_that_does_not_apply_is_an_error_naming_it(extra, table, why):
    with pytest.raises(ScenarioError, match=rf"w\.toml.*\[?{table}\]?.*{why}"):
        scenario_of(WALK + extra)


def test_a_stated_kind_must_agree_with_the_tables():
    with pytest.raises(ScenarioError, match="'walk' run, got kind = 'framework'"):
        scenario_of(WALK.replace("duration = 3.0", 'duration = 3.0\nkind = "framework"'))
    assert scenario_of(WALK.replace("duration = 3.0", 'duration = 3.0\nkind = "walk"')).kind is (
        RunKind.WALK
    )


def test_fixed_task_supervisor_is_locomotion_then_the_scripted_stop():
    sup = FixedTaskSupervisor(FixedTask(stop_time=1.0))
    before = sup.tick(SafetyInputs(timestamp=0.5, d_uo=math.inf, r_fall=0.0, l_battery=1.0))
    assert before.state is RobotState.LOCOMOTION and not before.behaviors
    after = sup.tick(SafetyInputs(timestamp=1.0, d_uo=math.inf, r_fall=0.0, l_battery=1.0))
    assert after.state is RobotState.STOPPING
    assert Behavior.EMERGENCY_STOP in after.behaviors
    request = after.request(StopRequest)
    assert request is not None and request.action is StopAction.A4


def test_every_robot_scenario_runs_through_the_framework_loop():
    """A walk records the loop's ticks: the supervisor's (switched off) output each tick."""
    result = run_scenario(scenario_of(WALK))
    assert len(result.ticks) == 301
    assert {k.supervisor.state for k in result.ticks} == {RobotState.LOCOMOTION}
    assert result.recording.extra["behaviors"].shape == (301, len(Behavior))
    m = result.metrics_json()
    assert m["kind"] == "walk" and m["world"] == {"humans": [], "obstacles": []}


def test_obstacles_in_a_walk_are_in_the_world_and_adapted_to_with_the_table():
    """A plain IS-MPC walk with an unmapped obstacle on its path: without
    [footstep_adaptation] the soles land on it (the metric says so); with it, they keep
    lambda away (eq. 5.14)."""
    text = WALK.replace("duration = 3.0", "duration = 8.0") + (
        '\n[[obstacles]]\nname = "box"\nshape = "disc"\ncenter = [0.45, 0.0]\nradius = 0.05\n'
        "mapped = false\n"
    )
    blind = run_scenario(scenario_of(text)).metrics_json()
    adapted = run_scenario(scenario_of(text + "\n[footstep_adaptation]\n")).metrics_json()
    assert blind["min_footstep_clearance_m"] == 0.0  # a sole on the obstacle
    lam = FootstepAdaptationSection().safety_distance
    assert adapted["min_footstep_clearance_m"] >= lam - 1e-3


def test_dotted_metric_keys_reach_nested_values():
    m = {"stop": {"steps_to_stop": 1}, "stops": [{"t": 2.0}], "v": (0.1, 0.2)}
    assert metric_value(m, "stop.steps_to_stop") == 1
    assert metric_value(m, "stops.0.t") == 2.0
    assert metric_value(m, "v.1") == 0.2
    with pytest.raises(KeyError, match="stop has no 'steps'"):
        metric_value(m, "stop.steps")


def test_unknown_metric_and_unknown_person_are_refused_before_the_run():
    bad = WALK + '\n[[expect]]\nkind = "metric"\nkey = "steps_to_stop"\nmax = 1\n'
    with pytest.raises(ScenarioError, match=r"expect\.0\.key.*no metric 'steps_to_stop'"):
        check_metric_keys(scenario_of(bad))


@pytest.mark.parametrize(
    ("expect", "message"),
    [
        ('kind = "metric"\nkey = "n_footsteps"\nmin = 3\nmax = 1\n', "min = 3 is above max = 1"),
        ('kind = "state_at"\ntime = 9.0\nstate = "idle"\n', "past the scenario's duration"),
    ],
)
def test_impossible_expectations_are_refused_when_loaded(expect, message):
    with pytest.raises(ScenarioError, match=message):
        scenario_of(WALK + "\n[[expect]]\n" + expect)


def test_an_expectation_past_a_shortened_run_is_not_evaluated_never_passed():
    e = Expectation(kind="state_at", time=5.0, state="idle")
    (verdict,) = check_expectations([e], {}, None, end_time=2.0)
    assert verdict.status == "not_evaluated" and not verdict.passed


def test_summary_states_people_and_stops(tmp_path, capsys):
    assert main(["run", "stop_person_too_close", "--out", str(tmp_path / "o"), "--quiet"]) == 0
    out = capsys.readouterr().out
    metrics = json.loads((tmp_path / "o" / "metrics.json").read_text())
    (name,) = metrics["min_separation_m"]
    assert f"minimum separation {name} {metrics['min_separation_m'][name]:.3f} m" in out
    stop = metrics["stops"][0]
    stopped = f"stop (sec. 5.3) at {stop['trigger_time_s']:.2f} s: {stop['steps_to_stop']} step"
    assert stopped in out
    assert (tmp_path / "o" / "estop.png").stat().st_size > 0


def test_a_short_pursuit_evasion_does_not_look_converged(tmp_path, capsys):
    code = main(["run", "pursuit_evasion_unicycles", "--out", str(tmp_path / "pe"),
                 "--duration", "1", "--quiet"])  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0
    assert "limit cycle not judged" in out and "limit cycle reached" not in out
    metrics = json.loads((tmp_path / "pe" / "metrics.json").read_text())
    assert metrics["expectations_passed"] is False
    assert metrics["expectations_not_evaluated"] == len(metrics["expectations"]) > 0


def test_top_view_has_its_legend_and_fits_the_run_not_parked_people():
    n = 5
    t = np.linspace(0.0, 10.0, n)
    com = np.column_stack([np.linspace(0, 1, n), np.zeros(n), np.full(n, 0.26)])
    humans = np.full((n, 1, 2), np.nan)
    humans[:3, 0] = [[2.0, 1.0], [2.0, 0.5], [2.0, 0.0]]  # then gone (NaN)
    rec = Recording(
        t=t, com=com, com_vel=np.zeros((n, 3)), zmp=com[:, :2].copy(), zmp_margin=np.zeros(n),
        footsteps=np.array([[0.0, 0.0, 0.05, 0.0, 1.0], [0.5, 0.2, -0.05, 0.0, -1.0]]),
        extra={"humans": humans},
    )  # fmt: skip
    fig = top_view_figure(
        rec, FootGeometry(0.16, 0.088), obstacles=(Disc(np.array([1.5, -0.5]), 0.1),)
    )
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert {"CoM", "ZMP", "people", "left foot", "right foot", "obstacles"} <= set(labels)
    x0, x1 = ax.get_xlim()
    assert -2.0 < x0 < 0.0 and 2.0 < x1 < 5.0  # the run, not 1000 m of parked people
    marks = [t.get_text() for t in ax.texts]
    assert "0 s" in marks and "5 s" in marks


def test_shipped_walk_expectations_state_the_thesis_claims():
    """estop_fast's claim (Fig. 7.14: one more step) is an expectation that can fail."""
    result = run_shipped("estop_fast")
    m = result.metrics_json()
    (claim,) = [e for e in result.scenario.expect if e.key == "stop.steps_to_stop"]
    assert claim.min == claim.max == 1
    (verdict,) = check_expectations([claim], m, None)
    assert verdict.passed
    m["stop"]["steps_to_stop"] = 2  # type: ignore[index]
    (verdict,) = check_expectations([claim], m, None)
    assert not verdict.passed
