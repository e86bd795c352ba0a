"""The reduced-model runner, the outputs it writes and the CLI, end to end."""

import json
from pathlib import Path

import numpy as np
import pytest

from coexistence.cli import main
from coexistence.sim.outputs import write_outputs
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import (
    Scenario,
    load_scenario,
    load_scenario_file,
    resolve_scenario_path,
    shipped_scenarios,
)

from .shipped import run_shipped

LIPM_SCENARIOS = [
    p
    for p in shipped_scenarios()
    if isinstance(s := load_scenario_file(p), Scenario)
    and s.scenario.model == "lipm"
    and s.pursuit_evasion is None
]
OTHER_SCENARIOS = [
    p
    for p in shipped_scenarios()
    if not isinstance(s := load_scenario_file(p), Scenario)
    or (s.pursuit_evasion is not None and s.pursuit_evasion.model == "unicycle")
]


@pytest.mark.parametrize("path", LIPM_SCENARIOS, ids=[p.stem for p in LIPM_SCENARIOS])
def test_every_shipped_reduced_model_scenario_runs_without_nan(path: Path) -> None:
    result = run_shipped(path.stem)
    rec = result.recording
    for array in (rec.t, rec.com, rec.com_vel, rec.zmp, rec.zmp_margin, rec.footsteps):
        assert np.all(np.isfinite(array))
    if not result.metrics_json().get("diverged", False):  # a diverged run stops early
        assert rec.t[-1] == pytest.approx(rec.t[0] + result.scenario.scenario.duration)
    np.testing.assert_allclose(rec.com[:, 2], result.robot.lip.com_height)


def test_zmp_walk_is_balanced_bounded_and_ends_at_rest() -> None:
    result = run_scenario(load_scenario(resolve_scenario_path("zmp_walk")))
    m = result.metrics_json()
    assert m["zmp_left_support_polygon"] is False and m["max_zmp_violation_m"] == 0.0
    assert m["com_bounded"] is True and m["final_at_rest"] is True
    assert m["n_footsteps"] == 22  # f_-1, f_0 and 20 steps
    # 19 forward steps of 0.08 m, then the feet side by side: the CoM rests at x = 1.52 m.
    assert result.recording.com[-1, 0] == pytest.approx(19 * 0.08, abs=1e-4)


def test_outputs_and_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "zmp_walk", "--out", str(tmp_path), "--quiet"]) == 0
    summary = capsys.readouterr().out
    assert "ZMP in support polygon: True" in summary
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    for key in (
        "scenario",
        "robot",
        "duration_s",
        "zmp_left_support_polygon",
        "max_zmp_violation_m",
        "com_bounded",
        "wall_time_s",
    ):
        assert key in metrics
    data = np.load(tmp_path / "trajectory.npz")
    n = data["t"].size
    assert data["com"].shape == (n, 3) and data["com_vel"].shape == (n, 3)
    assert data["zmp"].shape == (n, 2) and data["footsteps"].shape == (22, 5)
    assert set(np.unique(data["footsteps"][:, 4])) == {-1.0, 1.0}
    for png in ("top_view.png", "com_zmp.png"):
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_reports_bad_scenarios_with_exit_code_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(
        '[scenario]\nname = "x"\nrobot = "nao"\nduration = 1.0\n[gait]\n'
        'generator = "zmp_plan"\n[zmp_plan]\nsteps = 0\nstep_length = 0.1\n'
    )
    assert main(["run", str(bad), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "steps must be >= 1" in err
    assert main(["run", "nonexistent", "--out", str(tmp_path / "o")]) == 2
    assert "valid choices" in capsys.readouterr().err


def test_scenarios_lists_each_shipped_one(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == len(shipped_scenarios())
    assert any(line.startswith("zmp_walk") for line in lines)


def test_write_outputs_creates_folder(tmp_path: Path) -> None:
    result = run_scenario(load_scenario(resolve_scenario_path("zmp_walk")))
    files = write_outputs(result, tmp_path / "a" / "b")
    assert all(f.exists() for f in files)


def test_supervisor_script_runs_from_the_cli_and_writes_its_timeline(tmp_path: Path) -> None:
    assert main(["run", "supervisor_script", "--out", str(tmp_path), "--quiet"]) == 0
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    timeline = metrics["timeline"]
    assert metrics["ticks"] == len(timeline["time"]) == len(timeline["state"])
    states = set(timeline["state"])
    assert states == {"idle", "manipulation", "locomotion", "falling", "stopping"}
    assert (tmp_path / "timeline.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("path", OTHER_SCENARIOS, ids=[p.stem for p in OTHER_SCENARIOS])
def test_every_shipped_script_and_unicycle_scenario_runs(path: Path, tmp_path: Path) -> None:
    from coexistence.sim.run_file import run_scenario_file

    summary = run_scenario_file(path, tmp_path, duration=6.0)  # a smoke test
    assert (tmp_path / "metrics.json").exists() and summary.lines
    assert json.loads((tmp_path / "metrics.json").read_text()) == json.loads(
        json.dumps(summary.metrics)
    )


def test_the_summary_prints_each_capture_point_stop_once() -> None:
    """A full-body framework run writes its first walk's stop both in ``stops`` and in
    ``stop``: the summary printed it twice; a walk run has ``stop`` alone."""
    from coexistence.sim.run_file import kind_lines

    report = {"reached_static_balance": True, "trigger_time_s": 3.0, "steps_to_stop": 1,
              "time_to_stop_s": 0.46}  # fmt: skip
    later = dict(report, trigger_time_s=7.14)
    framework = kind_lines({"stops": [report, later], "stop": report})
    assert [line for line in framework if "capture-point stop" in line] == [
        "  capture-point stop (sec. 5.3) at 3.00 s: 1 step(s), at rest after 0.46 s",
        "  capture-point stop (sec. 5.3) at 7.14 s: 1 step(s), at rest after 0.46 s",
    ]
    assert len(kind_lines({"stop": report})) == 1
