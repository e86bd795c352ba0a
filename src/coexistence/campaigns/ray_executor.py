"""The Ray executor: episodes as Ray tasks, on a local Ray instance or a cluster.

Install with ``pip install -e '.[ray]'``. Without ``address`` a local instance is started with
``workers`` CPUs (default: the core count) and shut down at the end; with ``address``
(``"auto"``, or ``"ray://head:10001"``) the tasks go to that cluster, whose nodes must have
this package installed (the same version). Ray keeps its worker processes alive between
tasks (the package is imported once per worker); each episode runs in memory and returns its
record, and the driver writes every file, so no shared file system is needed. A task that
raises inside Ray (a dead worker) is recorded with the error.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

from coexistence.campaigns.episode_run import EpisodeTask, run_episode
from coexistence.campaigns.local_executor import default_workers
from coexistence.campaigns.records import EpisodeRecord
from coexistence.errors import CoexistenceError, ParameterError


class RayNotInstalledError(CoexistenceError):
    """Ray is not importable."""


def import_ray() -> Any:
    """The ``ray`` module, or :class:`RayNotInstalledError` saying how to install it."""
    try:
        import ray
    except ImportError as error:
        raise RayNotInstalledError(
            "the ray executor needs Ray: pip install -e '.[ray]' (or pip install ray)"
        ) from error
    return ray


class RayExecutor:
    """Runs episode tasks as Ray tasks (one CPU each)."""

    name = "ray"

    def __init__(self, workers: int | None = None, address: str | None = None) -> None:
        if workers is not None and workers < 1:
            raise ParameterError(f"workers must be >= 1, got {workers}")
        self.workers = workers
        self.address = address

    def run(self, tasks: Sequence[EpisodeTask]) -> Iterator[EpisodeRecord]:
        """Yield one record per task, in the order they finish."""
        ray = import_ray()
        started = False
        if not ray.is_initialized():
            if self.address is None:
                ray.init(
                    num_cpus=self.workers or default_workers(),
                    include_dashboard=False,
                    log_to_driver=False,
                    configure_logging=False,
                )
            else:
                ray.init(address=self.address, log_to_driver=False, configure_logging=False)
            started = True
        try:
            remote = ray.remote(num_cpus=1, max_retries=0)(run_episode)
            refs = {remote.remote(task): task for task in tasks}
            while refs:
                done, _ = ray.wait(list(refs), num_returns=1)
                for ref in done:
                    task = refs.pop(ref)
                    try:
                        yield ray.get(ref)
                    except Exception as error:  # a dead worker or a lost object
                        yield EpisodeRecord(
                            task.index,
                            task.seed,
                            dict(task.params),
                            False,
                            f"{type(error).__name__}: {error}",
                        )
        finally:
            if started:
                ray.shutdown()
