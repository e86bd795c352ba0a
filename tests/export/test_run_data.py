"""coexistence.export.run_data: a run directory read into typed values."""

from __future__ import annotations

import json
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest

from coexistence.errors import ScenarioError
from coexistence.export.run_data import STATE_NAMES, load_run
from coexistence.safety import Behavior
from coexistence.sim.scenario import resolve_scenario_path
from coexistence.world.shapes import Disc, Polygon
from tests.export.conftest import trajectory


def test_framework_run_read_as_written(framework_run: Path) -> None:
    run = load_run(framework_run)
    z = trajectory(framework_run)
    toml = tomllib.loads(resolve_scenario_path("framework_demo_lipm").read_text())
    assert run.scenario == "framework_demo_lipm" and run.robot == "nao" and run.model == "lipm"
    np.testing.assert_array_equal(run.t, z["t"])
    np.testing.assert_array_equal(run.com, z["com"])
    np.testing.assert_array_equal(run.footsteps, z["footsteps"])
    # people: names and radii of the scenario file, positions of the npz
    assert [(p.name, p.radius) for p in run.people] == [
        (h["name"], h["radius"]) for h in toml["humans"]
    ]
    np.testing.assert_array_equal(run.people[0].positions, z["humans"][:, 0])
    # obstacles and thresholds from the scenario file
    (obstacle,) = run.obstacles
    assert obstacle.name == toml["obstacles"][0]["name"] and isinstance(obstacle.shape, Disc)
    np.testing.assert_allclose(obstacle.shape.center, toml["obstacles"][0]["center"])
    assert obstacle.shape.radius == toml["obstacles"][0]["radius"]
    assert run.thresholds is not None
    for key, value in toml["thresholds"].items():
        assert getattr(run.thresholds, key) == value
    # supervisor: the state indices, the transitions of metrics.json
    assert run.supervisor is not None
    np.testing.assert_array_equal(run.supervisor.state, z["state"].astype(int))
    metrics = json.loads((framework_run / "metrics.json").read_text())
    assert [(e.time, e.to_state) for e in run.supervisor.transitions] == [
        (e["time"], e["to"]) for e in metrics["transitions"]
    ]
    assert run.supervisor.state_name(run.n - 1) == STATE_NAMES[int(z["state"][-1])]
    # the active behaviors as recorded (trajectory.npz ``behaviors``)
    assert run.supervisor.behaviors is not None
    np.testing.assert_array_equal(run.supervisor.behaviors, z["behaviors"] > 0)
    names = [b.value for b in Behavior]
    first = tuple(n for n, on in zip(names, z["behaviors"][0] > 0, strict=True) if on)
    assert run.supervisor.active_behaviors(0) == first
    # every (n,) array is a scalar series, columns of the (n, m) ones too
    for key in ("d_uo", "scale_factor", "zmp_margin", "r_fall"):
        np.testing.assert_array_equal(run.scalars[key], z[key])
    np.testing.assert_array_equal(run.scalars["reference.omega"], z["reference"][:, 2])
    assert "state" not in run.scalars and "t" not in run.scalars
    assert run.q is None


def test_index_at_is_the_last_sample_at_or_before(framework_run: Path) -> None:
    run = load_run(framework_run)
    assert run.index_at(-1.0) == 0
    assert run.index_at(run.t[10]) == 10
    assert run.index_at((run.t[10] + run.t[11]) / 2) == 10
    assert run.index_at(1e9) == run.n - 1


def test_behaviors_read_in_behavior_order(behaviors_run: Path) -> None:
    run = load_run(behaviors_run)
    z = trajectory(behaviors_run)
    assert run.supervisor is not None and run.supervisor.behaviors is not None
    i = int(np.flatnonzero(z["behaviors"][:, 2] > 0)[0])  # evasion is the third behavior
    assert "evasion" in run.supervisor.active_behaviors(i)


def test_fullbody_run_has_q(fullbody_run: Path) -> None:
    run = load_run(fullbody_run)
    z = trajectory(fullbody_run)
    assert run.q is not None and run.q.shape == z["q"].shape
    # a walk runs the loop with the supervisor off: always in locomotion, no behavior
    assert run.supervisor is not None and set(run.supervisor.state) == {2}
    assert run.people == () and run.obstacles == ()


def _copy(run_dir: Path, tmp_path: Path) -> Path:
    out = tmp_path / "run"
    shutil.copytree(run_dir, out)
    return out


def _rewrite(run_dir: Path, **changes: np.ndarray | None) -> None:
    arrays = trajectory(run_dir)
    for key, value in changes.items():
        if value is None:
            arrays.pop(key)
        else:
            arrays[key] = value
    np.savez_compressed(run_dir / "trajectory.npz", **arrays)


def test_missing_files_and_keys_are_named(framework_run: Path, tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="run directory"):
        load_run(tmp_path / "nowhere")
    run_dir = _copy(framework_run, tmp_path)
    _rewrite(run_dir, com=None)
    with pytest.raises(ScenarioError, match=r"trajectory.npz: \[com\] missing"):
        load_run(run_dir)
    (run_dir / "trajectory.npz").unlink()
    with pytest.raises(ScenarioError, match=r"trajectory\.npz"):
        load_run(run_dir)
    (run_dir / "metrics.json").unlink()
    with pytest.raises(ScenarioError, match=r"metrics\.json"):
        load_run(run_dir)


def test_bad_arrays_are_refused(framework_run: Path, tmp_path: Path) -> None:
    run_dir = _copy(framework_run, tmp_path)
    z = trajectory(run_dir)
    bad = z["zmp"].copy()
    bad[5, 0] = np.nan
    _rewrite(run_dir, zmp=bad)
    with pytest.raises(ScenarioError, match=r"\[zmp\] expected finite"):
        load_run(run_dir)
    _rewrite(run_dir, zmp=z["zmp"], com=z["com"][:, :2])
    with pytest.raises(ScenarioError, match=r"\[com\] expected shape"):
        load_run(run_dir)
    _rewrite(run_dir, com=z["com"], state=np.full_like(z["state"], 9.0))
    with pytest.raises(ScenarioError, match=r"\[state\]"):
        load_run(run_dir)
    _rewrite(run_dir, state=z["state"], t=z["t"][::-1].copy())
    with pytest.raises(ScenarioError, match=r"\[t\]"):
        load_run(run_dir)


def test_metrics_json_world_overrides_the_scenario(framework_run: Path, tmp_path: Path) -> None:
    run_dir = _copy(framework_run, tmp_path)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    metrics["obstacles"] = [
        {"name": "table", "shape": "polygon", "vertices": [[0, 0], [1, 0], [1, 1]], "height": 0.7}
    ]
    metrics["thresholds"] = {"d_stop": 0.2, "d_evasion": 0.8, "d_footstep": 0.9, "d_track": 2.0}
    metrics["humans"] = [{"name": "guest", "radius": 0.3}]
    (run_dir / "metrics.json").write_text(json.dumps(metrics))
    run = load_run(run_dir)
    (table,) = run.obstacles
    assert isinstance(table.shape, Polygon) and table.height == 0.7
    assert run.thresholds is not None and run.thresholds.d_stop == 0.2
    assert run.thresholds.scale_distance == 0.9  # d_scale defaults to d_footstep
    assert (run.people[0].name, run.people[0].radius) == ("guest", 0.3)
    metrics["obstacles"] = [{"name": "x", "shape": "disc", "centre": [0, 0], "radius": 1}]
    (run_dir / "metrics.json").write_text(json.dumps(metrics))
    with pytest.raises(ScenarioError, match=r"obstacles\[0\].*unknown keys \['centre'\]"):
        load_run(run_dir)
    metrics["obstacles"] = []
    metrics["thresholds"] = {"d_stop": 2.0}
    (run_dir / "metrics.json").write_text(json.dumps(metrics))
    with pytest.raises(ScenarioError, match=r"\[thresholds\] thresholds must satisfy d_stop"):
        load_run(run_dir)


def test_a_run_of_an_unknown_scenario_has_no_world(framework_run: Path, tmp_path: Path) -> None:
    run_dir = _copy(framework_run, tmp_path)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    metrics["scenario"] = "made_up"
    del metrics["world"]  # as a run written before metrics.json had its world
    (run_dir / "metrics.json").write_text(json.dumps(metrics))
    run = load_run(run_dir)
    assert run.obstacles == () and run.thresholds is None
    assert [p.name for p in run.people] == ["person 0"]


def test_the_world_of_a_campaign_episode_is_its_own_scenario_file(
    framework_run: Path, tmp_path: Path
) -> None:
    """An episode keeps ``episodes/NNNNN/scenario.toml`` beside ``run/``: its obstacles (moved
    by the campaign's parameters) are drawn, not the shipped scenario's."""
    episode = tmp_path / "episodes" / "00003"
    run_dir = episode / "run"
    shutil.copytree(framework_run, run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    del metrics["world"]  # the scenario files are the fallback for a metrics.json without it
    (run_dir / "metrics.json").write_text(json.dumps(metrics))
    text = resolve_scenario_path("framework_demo_lipm").read_text()
    assert "center = [1.7, -0.25]" in text
    (episode / "scenario.toml").write_text(
        text.replace("center = [1.7, -0.25]", "center = [3.0, 1.0]")
    )
    (obstacle,) = load_run(run_dir).obstacles
    np.testing.assert_allclose(obstacle.shape.center, [3.0, 1.0])
    # a file given explicitly wins, and must exist
    (obstacle,) = load_run(run_dir, resolve_scenario_path("framework_demo_lipm")).obstacles
    np.testing.assert_allclose(obstacle.shape.center, [1.7, -0.25])
    with pytest.raises(ScenarioError, match="scenario file"):
        load_run(run_dir, tmp_path / "none.toml")
    # a scenario file that does not load is an error naming it
    (episode / "scenario.toml").write_text("[scenario]\nname = 'x'\nunknown_key = 1\n")
    with pytest.raises(ScenarioError, match=r"scenario\.toml"):
        load_run(run_dir)
