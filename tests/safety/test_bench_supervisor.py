"""The supervisor benchmark runs and reports its statistics (timing itself is not asserted)."""

import importlib.util
import json
import subprocess
import sys

from coexistence.data import data_dir

BENCH = data_dir("benchmarks") / "bench_supervisor.py"


def test_run_benchmark_returns_the_statistics() -> None:
    spec = importlib.util.spec_from_file_location("bench_supervisor", BENCH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    result = module.run_benchmark(5000)
    assert result["ticks"] == 5000
    assert 0.0 < result["median_us"] <= result["p99_us"] <= result["max_us"]


def test_cli_prints_json() -> None:
    proc = subprocess.run(
        [sys.executable, str(BENCH), "--json", "--ticks", "500"],
        capture_output=True,
        text=True,
        check=True,
    )
    data = json.loads(proc.stdout)
    assert set(data) == {"ticks", "median_us", "p99_us", "mean_us", "max_us"}
