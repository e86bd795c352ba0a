"""Per-cycle timing of the IS-MPC generator: how long each :meth:`IsMpc.step` took (wall
clock and thread CPU time, s) and which solve path served it (:class:`.solver.SolvePath`, or
``reference`` / ``recovery`` / ``error``), summarised as a :class:`CycleTiming` for a run's
metrics.

A 100 Hz controller has a deadline in every cycle, so the summary gives the maximum and the
first cycle next to the median and p99; the generator's build time (everything prepared ahead
of the first cycle) is reported apart. The wall clock is what a deadline sees; the thread CPU
time is what the code costs when the process is preempted (on a machine shared with other
jobs the wall p99 and maximum are the scheduler's gaps, not the cycle's work).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

#: Path name of a cycle in which the generator raised (it then fell back).
ERROR_PATH = "error"
#: Path name of a cycle whose QP was infeasible and went down the recovery ladder
#: (:mod:`.recovery`).
RECOVERY_PATH = "recovery"
#: Path name of a cycle solved by the dense reference solver.
REFERENCE_PATH = "reference"


@dataclass(frozen=True)
class CycleTiming:
    """Summary of the cycles run so far (times in s, wall clock; None before any cycle).

    Attributes:
        n_cycles: cycles recorded.
        cycle_time_median_s, cycle_time_p99_s, cycle_time_max_s: of the whole
            :meth:`IsMpc.step` (gait clock, both stages, solve, plan extraction), the first
            cycle included.
        first_cycle_time_s: the first cycle.
        build_time_s: the generator's construction (prepared patterns included).
        path_shares: (path name, share of the cycles) for every path seen, sorted by name.
        cpu_time_median_s, cpu_time_p99_s, cpu_time_max_s, cpu_time_first_s: the same cycles
            in thread CPU time (None when not recorded).
    """

    n_cycles: int
    cycle_time_median_s: float | None
    cycle_time_p99_s: float | None
    cycle_time_max_s: float | None
    first_cycle_time_s: float | None
    build_time_s: float
    path_shares: tuple[tuple[str, float], ...]
    cpu_time_median_s: float | None = None
    cpu_time_p99_s: float | None = None
    cpu_time_max_s: float | None = None
    cpu_time_first_s: float | None = None

    def share(self, path: str) -> float:
        """Share of the cycles (0..1) served by ``path``."""
        return dict(self.path_shares).get(path, 0.0)

    def to_json(self) -> dict[str, float | int | None]:
        """Flat JSON-ready dict: ``cycle_time_median_s``, ``cycle_time_p99_s``,
        ``cycle_time_max_s``, ``cycle_time_first_s``, ``cycle_cpu_time_median_s``,
        ``cycle_cpu_time_p99_s``, ``cycle_cpu_time_max_s``, ``cycle_cpu_time_first_s``,
        ``build_time_s``, ``n_cycles`` and
        ``solve_path_share_<path>`` per path."""
        out: dict[str, float | int | None] = {
            "n_cycles": self.n_cycles,
            "cycle_time_median_s": self.cycle_time_median_s,
            "cycle_time_p99_s": self.cycle_time_p99_s,
            "cycle_time_max_s": self.cycle_time_max_s,
            "cycle_time_first_s": self.first_cycle_time_s,
            "cycle_cpu_time_median_s": self.cpu_time_median_s,
            "cycle_cpu_time_p99_s": self.cpu_time_p99_s,
            "cycle_cpu_time_max_s": self.cpu_time_max_s,
            "cycle_cpu_time_first_s": self.cpu_time_first_s,
            "build_time_s": self.build_time_s,
        }
        for path, share in self.path_shares:
            out[f"solve_path_share_{path}"] = share
        return out


class CycleRecorder:
    """Accumulates cycle times and paths (mutable; one per generator)."""

    def __init__(self, build_time_s: float) -> None:
        self._build = float(build_time_s)
        self._times: list[float] = []
        self._cpu: list[float] = []
        self._paths: Counter[str] = Counter()

    def record(self, seconds: float, path: str, cpu_seconds: float | None = None) -> None:
        """One cycle of ``seconds`` (s, wall) on ``path``, ``cpu_seconds`` of thread CPU time
        (s; recorded only if every cycle gives it)."""
        self._times.append(float(seconds))
        if cpu_seconds is not None:
            self._cpu.append(float(cpu_seconds))
        self._paths[path] += 1

    @property
    def times(self) -> np.ndarray:
        """Every recorded cycle time (s, wall), shape (n,)."""
        return np.array(self._times)

    @property
    def cpu_times(self) -> np.ndarray:
        """Every recorded cycle's thread CPU time (s), shape (n,) (empty if not recorded)."""
        return np.array(self._cpu)

    def summary(self) -> CycleTiming:
        """The :class:`CycleTiming` of the cycles so far."""
        n = len(self._times)
        if n == 0:
            return CycleTiming(0, None, None, None, None, self._build, ())
        t = np.asarray(self._times)
        shares = tuple(sorted((p, c / n) for p, c in self._paths.items()))
        cpu = np.asarray(self._cpu) if len(self._cpu) == n else None
        return CycleTiming(
            n_cycles=n,
            cycle_time_median_s=float(np.median(t)),
            cycle_time_p99_s=float(np.percentile(t, 99)),
            cycle_time_max_s=float(t.max()),
            first_cycle_time_s=float(t[0]),
            build_time_s=self._build,
            path_shares=shares,
            cpu_time_median_s=None if cpu is None else float(np.median(cpu)),
            cpu_time_p99_s=None if cpu is None else float(np.percentile(cpu, 99)),
            cpu_time_max_s=None if cpu is None else float(cpu.max()),
            cpu_time_first_s=None if cpu is None else float(cpu[0]),
        )
