"""Per-cycle timing record of the IS-MPC generator (cycle_timing.py, IsMpc.cycle_stats)."""

from __future__ import annotations

import json

import pytest

from coexistence.gait.ismpc import IsMpc
from coexistence.gait.ismpc.cycle_timing import CycleRecorder
from coexistence.gait.ismpc.solver import SolvePath
from coexistence.robots.nao import NAO_MPC
from tests.gait.ismpc.walking import constant, walk


def test_summary_of_known_times():
    rec = CycleRecorder(build_time_s=0.5)
    for t, path in ((0.001, "affine"), (0.003, "daqp"), (0.002, "affine")):
        rec.record(t, path)
    s = rec.summary()
    assert s.n_cycles == 3
    assert s.cycle_time_median_s == pytest.approx(0.002)
    assert s.cycle_time_max_s == pytest.approx(0.003)
    assert s.first_cycle_time_s == pytest.approx(0.001)
    # linear interpolation between the order statistics: 2 ms + 0.98 * 1 ms
    assert s.cycle_time_p99_s == pytest.approx(0.00298)
    assert s.share("affine") == pytest.approx(2 / 3) and s.share("daqp") == pytest.approx(1 / 3)
    assert s.share("shifted") == 0.0
    out = s.to_json()
    assert out["build_time_s"] == 0.5 and out["solve_path_share_daqp"] == pytest.approx(1 / 3)
    json.dumps(out)


def test_cpu_times_are_summarised_only_when_every_cycle_gives_one():
    rec = CycleRecorder(build_time_s=0.0)
    for wall, cpu in ((0.004, 0.001), (0.002, 0.002), (0.009, 0.003)):
        rec.record(wall, "shifted", cpu)
    s = rec.summary()
    assert s.cpu_time_median_s == pytest.approx(0.002) and s.cpu_time_max_s == pytest.approx(0.003)
    assert s.cycle_time_max_s == pytest.approx(0.009)  # the wall clock apart
    assert s.cpu_time_first_s == pytest.approx(0.001)
    assert s.to_json()["cycle_cpu_time_p99_s"] == pytest.approx(0.00298)
    rec.record(0.001, "shifted")  # one cycle without a CPU time: no CPU figures
    assert rec.summary().cpu_time_median_s is None


def test_no_cycle_gives_no_figures():
    s = CycleRecorder(0.1).summary()
    assert s.n_cycles == 0 and s.cycle_time_max_s is None and s.path_shares == ()
    assert json.loads(json.dumps(s.to_json()))["cycle_time_median_s"] is None


def test_generator_records_every_cycle_and_its_path():
    rec = walk(NAO_MPC, constant(vx=0.1, omega=0.1), 4.0, check=False)
    gen: IsMpc = rec.generator
    stats = gen.cycle_stats
    times = gen.cycle_times
    assert stats.n_cycles == len(rec.times) == len(times)
    assert stats.first_cycle_time_s == times[0]
    assert 0.0 < stats.cycle_time_median_s <= stats.cycle_time_p99_s <= stats.cycle_time_max_s
    assert stats.cycle_time_max_s == times.max()
    cpu = gen.cycle_cpu_times
    assert len(cpu) == len(times) and stats.cpu_time_max_s == cpu.max()
    assert 0.0 <= stats.cpu_time_median_s <= stats.cpu_time_max_s
    assert stats.build_time_s > 0.0
    assert sum(share for _, share in stats.path_shares) == pytest.approx(1.0)
    names = {p.value for p in SolvePath}
    assert {path for path, _ in stats.path_shares} <= names
    # the steady walk reuses its active sets (the first periods converge from rest)
    reused = stats.share(SolvePath.AFFINE.value) + stats.share(SolvePath.CACHED.value)
    assert reused > 0.3
