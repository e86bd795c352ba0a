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
    }


if __name__ == "__main__":
    for key, value in run_benchmark().items():
        print(f"{key:40s} {value}")
