"""Campaign throughput: reduced-model encounter episodes (20 s) per minute on the local pool,
the per-episode overhead apart from the simulation, and where a tick's time goes.

Three parts:

- the pool: ``COEXISTENCE_BENCH_EPISODES`` (default 16) encounter episodes (one person on a
  line at 0.6 m/s from angles over the circle, reduced model, the whole framework at 100 Hz,
  plots, video and files off) on the local pool with one worker per core: episodes per
  minute, the episode wall time (median, p99, max), the simulation inside it (the run's own
  ``wall_time_s``), the per-episode overhead (episode minus simulation: metrics, verdicts)
  and the pool's (task transfer, ``episodes.jsonl``), the campaign's fixed cost (pool start,
  Parquet, summary, plots);
- the CPU time of the early trigger's maneuver choices in those episodes (``early_choice_*``:
  the first of a run, on candidates planned a few per tick ahead of it, and the later ones)
  and of every loop tick (``loop_tick_*``: median, p99, max against the 10 ms period);
- the CPU time per episode of the pool (its workers' and this process's user + system time):
  ``episodes_per_minute_on_free_cores`` is what the cores would give if nothing else ran;
- the per-tick CPU cost of one such episode in this process, unprofiled (us per tick), and split
  by cProfile into perception, supervisor, behaviors (evasion planning), the early trigger
  (its standing forecast, maneuver choice and the candidates planned ahead of it), locomotion
  (standing, planned maneuver, IS-MPC), head and body commands, the rest of the loop's tick,
  the people, the plant and the recording; cProfile inflates Python-heavy parts, so the
  shares are scaled to the unprofiled total (CPU time, so a loaded machine changes little);
- the same split for a goal walk (``obstacle_course``, 10 s, IS-MPC solving every tick) and
  the IS-MPC cycle time the run records (median, p99; wall time, so the load inflates it).

The target of issue 16 (2000 episodes of 20 s per minute on 2 cores) is 60 ms per episode
per core, 30 us per 10 ms tick: ``target_us_per_tick``. The machine's 1-minute load average
before and after is reported: on a shared machine every figure scales with it.
"""

from __future__ import annotations

import cProfile
import os
import pstats
import resource
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from coexistence.behaviors.evasion.choice import EvasionChoice
from coexistence.campaigns.campaign_file import load_campaign
from coexistence.campaigns.episode_run import EpisodeTask, parsed_scenario, run_episode
from coexistence.campaigns.episodes import build_episode
from coexistence.campaigns.local_executor import default_workers
from coexistence.campaigns.runner import make_executor, run_campaign
from coexistence.campaigns.shipped import CAMPAIGN_DIR
from coexistence.framework.loop import FrameworkLoop, LoopTick
from coexistence.gait.lipm import LipState
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import Scenario, read_toml, with_duration

N_EPISODES = int(os.environ.get("COEXISTENCE_BENCH_EPISODES", "16"))
TARGET_PER_MINUTE = 2000
EPISODE_S = 20.0

CAMPAIGN = """
[campaign]
name = "bench_encounters"
scenario = "{base}"
seed = 1
[overrides]
"scenario.duration" = 20.0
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

#: Tick parts: name -> the functions (file suffix, name) whose cumulative time is the part.
PARTS: dict[str, tuple[tuple[str, str], ...]] = {
    "perception": (
        ("sim/perception.py", "observe"),
        ("framework/tracking.py", "update"),
        ("perception/person_velocity.py", "update"),
    ),
    "static_map": (("framework/loop.py", "_map_static"),),
    "contact_sensing": (("plants/reduced.py", "contact"),),
    "supervisor": (("safety/supervisor.py", "tick"),),
    "behaviors": (("framework/loop.py", "_behaviors"),),
    "early_trigger": (
        ("framework/loop.py", "_approach_predicted"),
        ("framework/loop.py", "_prepare_choice"),
    ),
    "ismpc": (("gait/ismpc/generator.py", "step"),),
    "planned_or_standing_gait": (("gait/planned_gait.py", "step"),),
    "walk_step_total": (("framework/loop.py", "_walk_step"),),
    "plant": (("plants/reduced.py", "apply"),),
    "people": (("sim/world_spec.py", "positions"), ("sim/world_spec.py", "step")),
    "recording": (
        ("sim/collect.py", "record"),
        ("sim/walk_recorder.py", "record"),
        ("sim/walk_recorder.py", "recording"),
        ("sim/walk_recorder.py", "metrics"),
        ("sim/collect.py", "fall_risk_arrays"),
    ),
    "metrics_after_run": (
        ("sim/navigation_metrics.py", "run_navigation"),
        ("sim/collect.py", "world_metrics"),
        ("sim/collect.py", "supervision_metrics"),
        ("sim/collect.py", "timeline"),
        ("sim/metrics.py", "gait_metrics"),
    ),
    "head_and_body_commands": (
        ("framework/head.py", "step"),
        ("framework/loop.py", "_body_command"),
    ),
    "loop_tick_total": (("framework/loop.py", "tick"),),
}

#: The parts inside the loop's tick; the rest of it is ``loop_other`` (the safety inputs, the
#: robot's measure / apply, the tick record).
IN_LOOP = ("perception", "static_map", "contact_sensing", "supervisor", "behaviors",
           "early_trigger", "walk_step_total", "planned_or_standing_gait", "plant",
           "head_and_body_commands")  # fmt: skip


def _tick_split(scenario: Scenario, repeats: int = 3) -> dict[str, float]:
    """us per tick of ``scenario``: unprofiled (median of ``repeats`` runs) and per part."""
    run_scenario(scenario)  # warm caches
    walls, ticks = [], 0
    for _ in range(repeats):
        start = time.process_time()
        result = run_scenario(scenario)
        walls.append(time.process_time() - start)
        ticks = len(result.ticks)
    wall = statistics.median(walls)
    profile = cProfile.Profile(time.process_time)
    start = time.process_time()
    profile.enable()
    result = run_scenario(scenario)
    profile.disable()
    profiled = time.process_time() - start
    stats = pstats.Stats(profile).stats  # type: ignore[attr-defined]
    scale = 1e6 * wall / profiled / ticks
    out = {"ticks": float(ticks), "us_per_tick": 1e6 * wall / ticks}
    for part, functions in PARTS.items():
        cumulative = sum(
            v[3]
            for (path, _, name), v in stats.items()
            if any(path.endswith(f) and name == n for f, n in functions)
        )
        out[f"us_per_tick_{part}"] = cumulative * scale
    inside = sum(out[f"us_per_tick_{part}"] for part in IN_LOOP)
    out["us_per_tick_loop_other"] = out["us_per_tick_loop_tick_total"] - inside
    timing = result.metrics_json().get("mpc_cycle_timing")
    if isinstance(timing, list) and timing:
        first = timing[0]
        out["ismpc_cycles"] = float(first.get("n_cycles") or 0)
        for key in ("median", "p99", "max"):
            value = first.get(f"cycle_time_{key}_s")
            if value is not None:
                out[f"ismpc_cycle_{key}_us"] = 1e6 * float(value)
    return out


def _choice_times(scenarios: list[Scenario]) -> dict[str, float]:
    """CPU time (ms) of the early trigger's maneuver choices (``FrameworkLoop._choice``: the
    first of a run, on candidates planned a few per tick ahead of it, and the later ones) and
    of every loop tick (``FrameworkLoop.tick``: median, p99, max, the first included) over
    ``scenarios``."""
    times: list[float] = []
    first: list[float] = []
    later: list[float] = []
    ticks: list[float] = []
    choice, tick = FrameworkLoop._choice, FrameworkLoop.tick

    def timed_choice(loop: FrameworkLoop, t: float, state: LipState) -> EvasionChoice:
        start = time.process_time()
        out = choice(loop, t, state)
        times.append(time.process_time() - start)
        return out

    def timed_tick(loop: FrameworkLoop, t: float) -> LoopTick:
        start = time.process_time()
        out = tick(loop, t)
        ticks.append(time.process_time() - start)
        return out

    FrameworkLoop._choice = timed_choice  # type: ignore[method-assign,assignment]
    FrameworkLoop.tick = timed_tick  # type: ignore[method-assign,assignment]
    try:
        for scenario in scenarios:
            times.clear()
            run_scenario(scenario)
            first += times[:1]
            later += times[1:]
    finally:
        FrameworkLoop._choice = choice  # type: ignore[method-assign]
        FrameworkLoop.tick = tick  # type: ignore[method-assign]
    out = {"early_choices_per_episode": (len(first) + len(later)) / len(scenarios)}
    for name, values in (("first", first), ("later", later)):
        if values:
            out[f"early_choice_{name}_median_ms"] = 1e3 * statistics.median(values)
            out[f"early_choice_{name}_max_ms"] = 1e3 * max(values)
    out["loop_tick_median_ms"] = 1e3 * statistics.median(ticks)
    out["loop_tick_p99_ms"] = 1e3 * float(np.percentile(ticks, 99))
    out["loop_tick_max_ms"] = 1e3 * max(ticks)
    return out


def _cpu_seconds() -> float:
    """User + system CPU time (s) of this process and its joined children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _pool(tmp: Path) -> tuple[dict[str, float], Scenario]:
    path = tmp / "bench.toml"
    base = CAMPAIGN_DIR / "bases" / "encounter.toml"
    path.write_text(CAMPAIGN.format(base=base, n=N_EPISODES), encoding="utf-8")
    campaign = load_campaign(path)
    workers = default_workers()
    cpu = _cpu_seconds()
    start = time.perf_counter()
    result = run_campaign(
        campaign, tmp / "out", executor=make_executor("local", workers), progress=False
    )
    total = time.perf_counter() - start
    cpu = _cpu_seconds() - cpu  # the workers are joined when the pool closes
    errors = [r.error for r in result.records if r.error is not None]
    if errors:
        raise RuntimeError(f"benchmark episodes failed: {errors[0]}")
    episode = np.array([r.wall_time_s for r in result.records])
    simulated = np.array([float(r.metrics.get("wall_time_s") or 0.0) for r in result.records])
    overhead = episode - simulated
    n = len(episode)
    figures = {
        "episodes": float(n),
        "workers": float(workers),
        "episodes_per_minute": 60.0 * n / total,
        "target_episodes_per_minute": float(TARGET_PER_MINUTE),
        "campaign_wall_time_s": total,
        "episode_wall_time_median_s": float(np.median(episode)),
        "episode_wall_time_p99_s": float(np.percentile(episode, 99)),
        "episode_wall_time_max_s": float(episode.max()),
        "simulation_wall_time_median_s": float(np.median(simulated)),
        "simulation_wall_time_p99_s": float(np.percentile(simulated, 99)),
        "per_episode_overhead_median_s": float(np.median(overhead)),
        "per_episode_overhead_p99_s": float(np.percentile(overhead, 99)),
        "pool_overhead_per_episode_s": total * workers / n - float(episode.mean()),
        "cpu_s_per_episode": cpu / n,
        "episodes_per_minute_on_free_cores": 60.0 * workers * n / cpu,
    }
    # the in-process episode, with task building: what a worker pays apart from the pool
    episode0 = build_episode(campaign, 0)
    task = EpisodeTask(0, episode0.seed, episode0.params, episode0.table)
    run_episode(task)
    serial = [run_episode(task) for _ in range(3)]
    figures["serial_episode_wall_time_median_s"] = statistics.median(r.wall_time_s for r in serial)
    figures["serial_simulation_median_s"] = statistics.median(
        float(r.metrics["wall_time_s"]) for r in serial
    )
    scenarios = [parsed_scenario(build_episode(campaign, i).table) for i in range(n)]
    figures.update(_choice_times([s for s in scenarios if isinstance(s, Scenario)]))
    scenario = scenarios[0]
    assert isinstance(scenario, Scenario)
    return figures, scenario


def run_benchmark() -> dict[str, float]:
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        figures, encounter = _pool(Path(tmp))
    split = _tick_split(encounter)
    figures.update({f"encounter_{k}": v for k, v in split.items()})
    course = parsed_scenario(_base_table("obstacle_course"))
    assert isinstance(course, Scenario)
    walk = _tick_split(with_duration(course, 10.0), repeats=1)  # type: ignore[arg-type]
    figures.update({f"goal_walk_{k}": v for k, v in walk.items()})
    cores = figures["workers"]
    figures["target_us_per_tick"] = 1e6 * 60.0 * cores / TARGET_PER_MINUTE / (EPISODE_S / 0.01)
    figures["reachable_episodes_per_minute_at_measured_tick"] = (
        60.0 * cores / (EPISODE_S / 0.01 * split["us_per_tick"] * 1e-6)
    )
    figures["load_average_1min_before"] = load_before
    figures["load_average_1min_after"] = os.getloadavg()[0]
    return figures


def _base_table(name: str) -> dict[str, object]:
    return read_toml(CAMPAIGN_DIR / "bases" / f"{name}.toml")


if __name__ == "__main__":
    for key, value in run_benchmark().items():
        print(f"{key:55s} {value:.6g}")
