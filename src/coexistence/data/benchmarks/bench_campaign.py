"""Campaign throughput: reduced-model encounter episodes (20 s) per minute on the local pool,
and where the time of an episode goes (simulation against the per-episode overhead)."""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from pathlib import Path

N_EPISODES = int(os.environ.get("COEXISTENCE_BENCH_EPISODES", "8"))

CAMPAIGN = """
[campaign]
name = "bench_encounters"
scenario = "{base}"
seed = 1
[[grid]]
name = "angle"
linspace = [0.0, 5.5, {n}]
[[grid]]
name = "people"
key = "humans"
values = [1]
keep_first = true
[[derived]]
key = "humans.0.start"
value = ["4 * cos(angle)", "4 * sin(angle)"]
[[derived]]
key = "humans.0.velocity"
value = ["-0.6 * cos(angle)", "-0.6 * sin(angle)"]
"""


def _breakdown(campaign: object) -> dict[str, float]:
    """One episode in this process, its wall time split: simulation (the run's own
    ``wall_time_s``), ``write_outputs`` (metrics.json, trajectory.npz and the PNG plots), the
    rest (scenario file, loading and validation, navigation metrics, clean-up)."""
    import coexistence.sim.outputs as outputs
    from coexistence.campaigns.episode_run import EpisodeTask, run_episode
    from coexistence.campaigns.episodes import build_episode

    episode = build_episode(campaign, 0)  # type: ignore[arg-type]
    real = outputs.write_outputs
    spent: dict[str, float] = {}

    def timed(*args: object, **kwargs: object) -> object:
        start = time.perf_counter()
        result = real(*args, **kwargs)  # type: ignore[arg-type]
        spent["outputs"] = time.perf_counter() - start
        return result

    outputs.write_outputs = timed  # type: ignore[assignment]
    try:
        record = run_episode(EpisodeTask(0, episode.seed, episode.params, episode.table))
    finally:
        outputs.write_outputs = real
    simulation = float(record.metrics.get("wall_time_s") or 0.0)
    return {
        "serial_episode_wall_time_s": record.wall_time_s,
        "serial_simulation_s": simulation,
        "serial_write_outputs_and_plots_s": spent.get("outputs", float("nan")),
        "serial_rest_s": record.wall_time_s - simulation - spent.get("outputs", 0.0),
    }


def run_benchmark() -> dict[str, object]:
    from coexistence.campaigns.campaign_file import load_campaign
    from coexistence.campaigns.local_executor import default_workers
    from coexistence.campaigns.runner import make_executor, run_campaign
    from coexistence.campaigns.shipped import CAMPAIGN_DIR

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.toml"
        base = CAMPAIGN_DIR / "bases" / "encounter.toml"
        path.write_text(CAMPAIGN.format(base=base, n=N_EPISODES), encoding="utf-8")
        campaign = load_campaign(path)
        workers = default_workers()
        start = time.perf_counter()
        result = run_campaign(
            campaign, Path(tmp) / "out", executor=make_executor("local", workers), progress=False
        )
        total = time.perf_counter() - start
        serial = _breakdown(campaign)
    episode = [r.wall_time_s for r in result.records]
    simulated = [float(r.metrics.get("wall_time_s") or 0.0) for r in result.records]
    overhead = [e - s for e, s in zip(episode, simulated, strict=True)]
    return {
        "episodes": len(episode),
        "workers": workers,
        "episodes_per_minute": 60.0 * len(episode) / total,
        "campaign_wall_time_s": total,
        "episode_wall_time_median_s": statistics.median(episode),
        "simulation_wall_time_median_s": statistics.median(simulated),
        "per_episode_overhead_median_s": statistics.median(overhead),
        "per_episode_overhead_max_s": max(overhead),
        "campaign_fixed_overhead_s": total - sum(episode) / workers,
        "target_episodes_per_minute": 2000,
        **serial,
    }


if __name__ == "__main__":
    for key, value in run_benchmark().items():
        print(f"{key:40s} {value}")
