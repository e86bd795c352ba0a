"""End to end: a tiny campaign on the local pool; records, resume, failure replay, Parquet,
summary; a crashing episode is recorded; Ray gives the same records."""

import json
import math

import pyarrow.parquet as pq
import pytest

from coexistence.campaigns import episode_run
from coexistence.campaigns.campaign_file import load_campaign
from coexistence.campaigns.episode_run import EpisodeTask, run_episode
from coexistence.campaigns.records import RECORD_KEYS, json_safe, read_records
from coexistence.campaigns.runner import make_executor, run_campaign
from coexistence.sim.run_file import run_scenario_file

from .conftest import write_campaign

TIMING = ("wall_time_s", "mpc_iteration_median_us", "mpc_iteration_p99_us",
          "response_time_median_ms", "response_time_max_ms", "mpc_cycle_timing")  # fmt: skip


def _strip(obj):
    if isinstance(obj, dict):
        return {k: _strip(v) for k, v in obj.items() if k not in TIMING}
    if isinstance(obj, list):
        return [_strip(v) for v in obj]
    return obj


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    folder = tmp_path_factory.mktemp("campaign")
    path = write_campaign(folder, margin=0.02)  # NAO-class margins are below 2 cm: all fail
    result = run_campaign(
        load_campaign(path), folder / "out", executor=make_executor("local", 2), progress=False
    )
    return path, folder / "out", result


def test_records_and_files(finished):
    _, out, result = finished
    lines = (out / "episodes.jsonl").read_text().splitlines()
    assert len(lines) == 2
    for i, line in enumerate(lines):
        record = json.loads(line)
        assert tuple(record) == RECORD_KEYS
        assert record["index"] == i and record["error"] is None
        assert record["passed"] is False
        names = [v["name"] for v in record["verdicts"]]
        assert "criterion: fell = false" in names and "criterion: 0.02 <= min_zmp_margin_m" in names
        assert record["metrics"]["navigation"]["path_length_m"] > 0.0
    table = pq.read_table(out / "episodes.parquet")
    assert table.num_rows == 2
    assert table.column("param.stop_time").to_pylist() == [1.5, 1.8]
    assert table.column("metric.min_zmp_margin_m").to_pylist() == [
        json.loads(line)["metrics"]["min_zmp_margin_m"] for line in lines
    ]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["passed"]["k"] == 0 and summary["passed"]["n"] == 2
    assert summary["passed"]["high"] == pytest.approx(
        1.959963984540054**2 / (2 + 1.959963984540054**2)
    )
    assert (out / "plots" / "hist_min_zmp_margin_m.png").stat().st_size > 1000
    assert "95% CI (Wilson)" in result.summary.table()


def test_failure_replays_exactly(finished, tmp_path):
    _, out, result = finished
    replay = out / "failures" / "episode_00001.toml"
    assert replay.exists()
    summary = run_scenario_file(replay, tmp_path / "replay")
    recorded = result.records[1].metrics
    replayed = json_safe(dict(summary.metrics))
    assert _strip({k: v for k, v in recorded.items() if k != "navigation"}) == _strip(replayed)


def test_resume_runs_only_the_missing_episode(finished, tmp_path):
    path, out, result = finished
    jsonl = out / "episodes.jsonl"
    first = jsonl.read_text().splitlines()[0]
    jsonl.write_text(first + "\n" + '{"index": 1, "se')  # episode 1 torn mid-write
    again = run_campaign(load_campaign(path), out, resume=True, progress=False,
                         executor=make_executor("local", 1))  # fmt: skip
    records = read_records(jsonl)
    assert [r.index for r in records] == [0, 1]
    assert json.dumps(records[0].to_json()) == first  # not re-run: same wall time
    assert _strip(records[1].to_json()) == _strip(result.records[1].to_json())
    assert again.summary.n_episodes == 2


def test_resume_refuses_another_campaign(finished, tmp_path):
    from coexistence.errors import ScenarioError

    _, out, _ = finished
    other = write_campaign(tmp_path, margin=0.5)
    text = other.read_text().replace("seed = 7", "seed = 8")
    other.write_text(text)
    with pytest.raises(ScenarioError, match="another campaign"):
        run_campaign(load_campaign(other), out, resume=True, progress=False)


def test_a_crashing_episode_is_recorded(monkeypatch):
    def boom(task, out):
        raise RuntimeError("solver exploded")

    monkeypatch.setattr(episode_run, "_run", boom)
    record = run_episode(EpisodeTask(3, 11, {"x": 1.0}, {"scenario": {}}))
    assert not record.passed and record.error.startswith("RuntimeError: solver exploded")
    assert record.index == 3 and record.params == {"x": 1.0}


def test_a_crash_does_not_stop_the_campaign(tiny, tmp_path, monkeypatch):
    real = episode_run._run

    def sometimes(task, out):
        if task.params["stop_time"] == 1.8:
            raise RuntimeError("episode 1 crashes")
        return real(task, out)

    monkeypatch.setattr(episode_run, "_run", sometimes)  # inherited by the forked workers
    result = run_campaign(load_campaign(tiny), tmp_path / "out", progress=False,
                          executor=make_executor("local", 2))  # fmt: skip
    errors = [r.error for r in result.records]
    assert errors[0] is None and "episode 1 crashes" in errors[1]
    assert result.summary.n_errors == 1
    assert (tmp_path / "out" / "failures" / "episode_00001.toml").exists()


def test_ray_gives_the_same_records(finished, tmp_path):
    pytest.importorskip("ray", reason="ray is not installed (pip install -e '.[ray]')")
    path, _, local = finished
    result = run_campaign(load_campaign(path), tmp_path / "ray", progress=False,
                          executor=make_executor("ray", 2))  # fmt: skip
    assert [_strip(r.to_json()) for r in result.records] == [
        _strip(r.to_json()) for r in local.records
    ]
    assert result.summary.executor == "ray"
    assert not math.isnan(result.summary.wall_time_s)
