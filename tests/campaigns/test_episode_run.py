"""One episode in memory: no outputs unless asked, the parse cached, the same metrics as a
run of the scenario file."""

import json

from coexistence.campaigns import episode_run
from coexistence.campaigns.campaign_file import load_campaign
from coexistence.campaigns.episode_run import EpisodeTask, parsed_scenario, run_episode
from coexistence.campaigns.episodes import build_episode

from .conftest import write_campaign


def _task(tmp_path, keep_dir=None):
    campaign = load_campaign(write_campaign(tmp_path))
    episode = build_episode(campaign, 0)
    return EpisodeTask(0, episode.seed, episode.params, episode.table, campaign.criteria,
                       keep_dir=keep_dir)  # fmt: skip


def test_no_outputs_unless_asked(tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("an episode without keep_dir wrote its outputs")

    monkeypatch.setattr(episode_run, "write_outputs", refuse)
    record = run_episode(_task(tmp_path))
    assert record.error is None
    assert record.metrics["kind"] == "walk" and record.metrics["navigation"]["path_length_m"] > 0


def test_kept_outputs_are_those_of_a_run(tmp_path):
    kept = tmp_path / "kept"
    record = run_episode(_task(tmp_path, keep_dir=str(kept)))
    assert record.error is None
    assert (kept / "scenario.toml").exists() and (kept / "run" / "com_zmp.png").exists()
    written = json.loads((kept / "run" / "metrics.json").read_text())
    assert written["min_zmp_margin_m"] == record.metrics["min_zmp_margin_m"]
    assert written["expectations"] == record.metrics["expectations"]


def test_the_parse_is_cached_per_table(tmp_path):
    table = _task(tmp_path).table
    assert parsed_scenario(table) is parsed_scenario(json.loads(json.dumps(table)))
