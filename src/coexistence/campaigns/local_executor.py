"""The local executor: a pool of worker processes on this machine (the default).

Workers are forked after the simulation modules are imported, so an episode pays no import
cost. Results arrive as episodes finish. A worker that dies (a crash in native code) breaks
the pool: the episodes it took down are retried once in a fresh pool, then recorded with the
error, and the campaign goes on.
"""

from __future__ import annotations

import importlib
import multiprocessing
import os
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from coexistence.campaigns.episode_run import EpisodeTask, run_episode
from coexistence.campaigns.records import EpisodeRecord
from coexistence.errors import ParameterError


def default_workers() -> int:
    """The number of cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


#: Modules every episode imports, imported before forking (copy-on-write in the workers).
PRELOAD = (
    "coexistence.sim.run_file",
    "coexistence.sim.runner",
    "coexistence.sim.outputs",
    "coexistence.sim.navigation_metrics",
)


def _preload() -> None:
    """Import :data:`PRELOAD` (a module that moved is skipped: the worker imports it then)."""
    for name in PRELOAD:
        try:
            importlib.import_module(name)
        except ImportError:
            continue


def _crashed(task: EpisodeTask, reason: str) -> EpisodeRecord:
    return EpisodeRecord(task.index, task.seed, dict(task.params), False, reason)


class LocalExecutor:
    """Runs episode tasks on ``workers`` processes (default: the core count)."""

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        if workers is not None and workers < 1:
            raise ParameterError(f"workers must be >= 1, got {workers}")
        self.workers: int | None = workers if workers is not None else default_workers()

    def run(self, tasks: Sequence[EpisodeTask]) -> Iterator[EpisodeRecord]:
        """Yield one record per task, in the order they finish."""
        _preload()
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
        pending = list(tasks)
        retried: set[int] = set()
        while pending:
            broken: list[EpisodeTask] = []
            with ProcessPoolExecutor(max_workers=self.workers or 1, mp_context=context) as pool:
                futures: dict[Future[EpisodeRecord], EpisodeTask] = {
                    pool.submit(run_episode, task): task for task in pending
                }
                waiting = set(futures)
                while waiting:
                    done, waiting = wait(waiting, return_when=FIRST_COMPLETED)
                    for future in done:
                        task = futures[future]
                        try:
                            yield future.result()
                        except BrokenProcessPool:
                            broken.append(task)
                        except Exception as error:  # pickling or similar: record it
                            yield _crashed(task, f"{type(error).__name__}: {error}")
            pending = []
            for task in broken:
                if task.index in retried:
                    yield _crashed(task, "BrokenProcessPool: the worker process died twice")
                else:
                    retried.add(task.index)
                    pending.append(task)
