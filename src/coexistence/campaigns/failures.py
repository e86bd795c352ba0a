"""Failure replay files: every failing episode as a standalone scenario file.

``DIR/failures/episode_NNNNN.toml`` is the exact scenario table the episode ran, under a
comment header (campaign, index, seed, parameters, the failed verdicts or the error), so
``coexistence run DIR/failures/episode_NNNNN.toml --out ...`` replays it.
"""

from __future__ import annotations

import json
from pathlib import Path

from coexistence.campaigns.episodes import Episode
from coexistence.campaigns.records import EpisodeRecord
from coexistence.campaigns.toml_out import write_scenario_toml


def failure_path(folder: Path, index: int) -> Path:
    """The replay file of episode ``index``."""
    return folder / f"episode_{index:05d}.toml"


def write_failure(folder: Path, campaign: str, episode: Episode, record: EpisodeRecord) -> Path:
    """Write the replay file of a failing episode; returns its path."""
    folder.mkdir(parents=True, exist_ok=True)
    header = [
        f"Failing episode {episode.index} of campaign {campaign!r}: replay with",
        f"  coexistence run {failure_path(folder, episode.index).name} --out OUT",
        f"seed = {episode.seed}",
        f"params = {json.dumps(episode.params)}",
    ]
    if record.error is not None:
        header.append(f"error: {record.error.splitlines()[0]}")
    header.extend(f"failed {v.name} ({v.detail})" for v in record.verdicts if not v.passed)
    path = failure_path(folder, episode.index)
    write_scenario_toml(path, episode.table, tuple(header))
    return path
