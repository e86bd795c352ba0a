"""Run a campaign: expand its episodes, run the unfinished ones on an executor, write the
records as they finish, then the Parquet table, the summary, the plots and the failure
replay files.

Files in the output folder ``DIR``: ``campaign.json`` (name, source, episode count and a
fingerprint of the expanded episodes, checked on resume), ``episodes.jsonl`` (appended as
episodes finish, rewritten in index order at the end), ``episodes.parquet``,
``summary.json``, ``plots/*.png`` and ``failures/episode_NNNNN.toml``.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Protocol

from coexistence.campaigns.campaign_file import Campaign
from coexistence.campaigns.episode_run import EpisodeTask
from coexistence.campaigns.episodes import Episode, expand
from coexistence.campaigns.failures import write_failure
from coexistence.campaigns.progress import CampaignProgress
from coexistence.campaigns.records import (
    EpisodeRecord,
    append_record,
    read_records,
    write_parquet,
    write_records,
)
from coexistence.campaigns.statistics import CampaignSummary, summarize
from coexistence.errors import ParameterError, ScenarioError, UnknownChoiceError


class Executor(Protocol):
    name: str
    workers: int | None

    def run(self, tasks: Sequence[EpisodeTask]) -> Iterator[EpisodeRecord]: ...


def make_executor(
    kind: Literal["local", "ray"] | str, workers: int | None = None, address: str | None = None
) -> Executor:
    """The executor named ``kind``: ``"local"`` (process pool) or ``"ray"``."""
    if kind == "local":
        from coexistence.campaigns.local_executor import LocalExecutor

        return LocalExecutor(workers)
    if kind == "ray":
        from coexistence.campaigns.ray_executor import RayExecutor

        return RayExecutor(workers, address)
    raise UnknownChoiceError("executor", kind, ["local", "ray"])


@dataclass(frozen=True)
class CampaignResult:
    """A finished campaign: its summary, records (index order) and written files."""

    summary: CampaignSummary
    records: tuple[EpisodeRecord, ...]
    files: tuple[Path, ...]


def fingerprint(episodes: Sequence[Episode]) -> str:
    """SHA-256 of the expanded episodes (index, seed, params, scenario table)."""
    h = hashlib.sha256()
    for e in episodes:
        h.update(json.dumps([e.index, e.seed, e.params, e.table], sort_keys=True).encode())
    return h.hexdigest()


def _tasks(campaign: Campaign, episodes: Sequence[Episode], out: Path) -> list[EpisodeTask]:
    return [
        EpisodeTask(
            index=e.index,
            seed=e.seed,
            params=e.params,
            table=e.table,
            criteria=campaign.criteria,
            expectations=campaign.expectations,
            keep_dir=str(out / "episodes" / f"{e.index:05d}") if campaign.keep_outputs else None,
        )
        for e in episodes
    ]


def run_campaign(
    campaign: Campaign,
    out: str | Path,
    *,
    executor: Executor | None = None,
    resume: bool = False,
    progress: bool = True,
) -> CampaignResult:
    """Run ``campaign`` into folder ``out`` (see the module docstring).

    Without ``resume`` earlier records, failures and plots in ``out`` are removed; with it the
    episodes already in ``episodes.jsonl`` are skipped (the campaign must expand to the same
    episodes: :class:`ScenarioError` otherwise).
    """
    folder = Path(out)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ParameterError(
            f"--out {folder}: cannot make the output folder ({error.strerror}); expected a new "
            f"or existing folder"
        ) from error
    episodes = expand(campaign)
    by_index = {e.index: e for e in episodes}
    stamp = {
        "campaign": campaign.name,
        "source": str(campaign.source),
        "scenario": str(campaign.scenario_path),
        "n_episodes": len(episodes),
        "fingerprint": fingerprint(episodes),
    }
    meta = folder / "campaign.json"
    jsonl = folder / "episodes.jsonl"
    failures = folder / "failures"
    done: list[EpisodeRecord] = []
    if resume and meta.exists():
        previous = json.loads(meta.read_text(encoding="utf-8"))
        if previous.get("fingerprint") != stamp["fingerprint"]:
            raise ScenarioError(
                str(campaign.source),
                "",
                f"--resume: {folder} holds another campaign (or one expanded differently: "
                f"{previous.get('n_episodes')} episodes of {previous.get('campaign')!r}); use "
                f"a new --out folder",
            )
        done = [r for r in read_records(jsonl) if r.index in by_index]
        seen: set[int] = set()
        done = [r for r in done if not (r.index in seen or seen.add(r.index))]  # type: ignore[func-returns-value]
    else:
        for stale in (jsonl, folder / "episodes.parquet", folder / "summary.json"):
            stale.unlink(missing_ok=True)
        for stale_dir in (failures, folder / "plots"):
            shutil.rmtree(stale_dir, ignore_errors=True)
    meta.write_text(json.dumps(stamp, indent=2) + "\n", encoding="utf-8")
    write_records(jsonl, done)  # drops a torn last line
    finished = {r.index for r in done}
    pending = [e for e in episodes if e.index not in finished]
    runner = executor if executor is not None else make_executor("local")
    bar = CampaignProgress(campaign.name, len(episodes), len(done), enabled=progress)
    bar.failures = sum(not r.passed for r in done)
    records = list(done)
    start = time.perf_counter()
    try:
        for record in runner.run(_tasks(campaign, pending, folder)):
            append_record(jsonl, record)
            records.append(record)
            if not record.passed:
                write_failure(failures, campaign.name, by_index[record.index], record)
            bar.update(record.passed)
    finally:
        bar.close()
    wall = time.perf_counter() - start
    records.sort(key=lambda r: r.index)
    write_records(jsonl, records)
    write_parquet(folder / "episodes.parquet", records)
    summary = summarize(
        records,
        campaign=campaign.name,
        description=campaign.description,
        scenario=str(campaign.scenario_path),
        metrics=campaign.metrics,
        executor=runner.name,
        workers=int(runner.workers or 1),
        wall_time_s=wall,
        n_run=len(records) - len(done),
    )
    (folder / "summary.json").write_text(
        json.dumps(summary.to_json(), indent=2, allow_nan=False) + "\n", encoding="utf-8"
    )
    from coexistence.campaigns.plots import campaign_plots

    plots = campaign_plots(campaign, records, folder / "plots")
    files = [meta, jsonl, folder / "episodes.parquet", folder / "summary.json", *plots]
    files.extend(sorted(failures.glob("*.toml")) if failures.exists() else [])
    return CampaignResult(summary, tuple(records), tuple(files))
