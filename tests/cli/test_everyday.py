"""Everyday use of the command line (issue 19): --version, schema, bench --help, run --help,
an existing --out folder, progress lines in a log, the README's scenario table."""

from __future__ import annotations

import dataclasses
import io
import json
import re
from importlib.metadata import version
from pathlib import Path

import pytest

from coexistence.cli import BENCHMARK_DIR, PlainProgress, build_parser, main
from coexistence.sim.scenario import Scenario, shipped_scenarios

README = Path(__file__).resolve().parents[2] / "README.md"


def help_text(capsys: pytest.CaptureFixture[str], *args: str) -> str:
    with pytest.raises(SystemExit) as stop:
        main([*args, "--help"] if args else ["--help"])
    assert stop.value.code == 0
    return capsys.readouterr().out


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"coexistence {version('coexistence')}"


def test_schema_lists_every_table_of_a_scenario_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema"]) == 0
    out = capsys.readouterr().out
    tables = [f.name for f in dataclasses.fields(Scenario) if f.metadata.get("toml", True)]
    for table in tables:
        assert re.search(rf"^\[\[?{table}\]\]?$", out, re.MULTILINE), table
    assert "[script]" in out
    assert "  speed: a number = 0.04" in out  # [evasion]'s key, type and default


def test_schema_of_one_section_has_its_documentation(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema", "humans"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("[[humans]]\n")
    assert "motion: one of 'line', 'waypoints'" in out
    assert "start = [3.0, 0.0]         # m, world" in out  # the commented example
    assert "[[obstacles]]" not in out
    assert main(["schema", "script"]) == 0
    assert "operator_release" in capsys.readouterr().out
    assert main(["schema", "nonsense"]) == 2
    err = capsys.readouterr().err
    assert "unknown schema section 'nonsense'" in err and "evasion" in err


def test_bench_help_lists_the_shipped_benchmarks(capsys: pytest.CaptureFixture[str]) -> None:
    out = help_text(capsys, "bench")
    names = sorted(p.stem.removeprefix("bench_") for p in BENCHMARK_DIR.glob("bench_*.py"))
    assert len(names) >= 9
    for name in names:
        assert re.search(rf"^  {name} +\S", out, re.MULTILINE), name
    assert main(["bench", "no_such_bench"]) == 2
    assert "valid choices: " + ", ".join(names) in capsys.readouterr().err


def test_bench_passes_its_own_options_after_a_double_dash(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """``coexistence bench NAME --json`` keeps its flag; what follows ``--`` is the
    benchmark's command line (here its --help, which exits before any timing)."""
    with pytest.raises(SystemExit) as done:
        main(["bench", "closed_form", "--json", "--", "--help"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    assert "usage: bench_closed_form.py" in out and "--repeat" in out
    assert main(["bench", "campaign", "--", "--anything"]) == 2  # it takes no options
    assert "benchmark campaign takes no options, got ['--anything']" in capsys.readouterr().err
    with pytest.raises(SystemExit) as refused:  # an option of the benchmark before the --
        main(["bench", "closed_form", "--repeat", "3"])
    assert refused.value.code == 2


def test_run_help_names_outputs_exit_codes_and_the_out_policy(
    capsys: pytest.CaptureFixture[str],
) -> None:
    out = help_text(capsys, "run")
    for text in ("metrics.json", "trajectory.npz", "exit codes:", "130", "--force", "earlier run"):
        assert text in out, text
    assert re.search(r"^\s+2\s+bad input", out, re.MULTILINE)


def test_an_earlier_runs_outputs_are_replaced_and_other_files_kept(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["run", "zmp_walk", "--out", str(out), "--quiet"]) == 0
    first = json.loads((out / "metrics.json").read_text())
    stale = out / "pursuit_evasion.png"  # a plot this scenario does not make
    stale.write_bytes(b"an earlier run's plot")
    notes = out / "notes.txt"
    notes.write_text("mine")
    (out / "rosbag2").mkdir()  # an earlier run's --export rosbag2
    (out / "rosbag2" / "metadata.yaml").write_text("stale")
    (out / "metrics.json").write_text("{}")  # not this run's: must be rewritten
    assert main(["run", "zmp_walk", "--out", str(out), "--quiet"]) == 0
    capsys.readouterr()
    assert not stale.exists()
    assert notes.read_text() == "mine"
    second = json.loads((out / "metrics.json").read_text())
    assert second["scenario"] == first["scenario"] == "zmp_walk"
    assert {p.name for p in out.iterdir()} == {
        "metrics.json",
        "trajectory.npz",
        "top_view.png",
        "com_zmp.png",
        "notes.txt",
    }


def test_plain_progress_lines_with_an_eta() -> None:
    stream = io.StringIO()
    progress = PlainProgress("walk", stream, step=0.1)
    for i in range(201):
        progress(i / 200)
    lines = stream.getvalue().splitlines()
    assert "\r" not in stream.getvalue()
    assert len(lines) == 11  # 0 %, 10 %, ..., 100 %
    assert [int(re.search(r"(\d+)%", line)[1]) for line in lines] == list(range(0, 101, 10))
    assert all("ETA" in line for line in lines)


def test_progress_in_a_log_is_plain_lines(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Under pytest stderr is not a terminal: the run writes lines, not a tqdm bar."""
    assert main(["run", "zmp_walk", "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert "\r" not in err
    lines = [line for line in err.splitlines() if line.startswith("zmp_walk:")]
    assert len(lines) >= 2 and all("ETA" in line for line in lines)
    assert lines[-1].startswith("zmp_walk: 100%")


def test_readme_scenario_table_lists_every_shipped_scenario() -> None:
    text = README.read_text(encoding="utf-8")
    table = text.split("### Shipped scenarios", 1)[1].split("\n## ", 1)[0]
    listed = set(re.findall(r"`([a-z0-9_]+)`", table))
    missing = sorted(p.stem for p in shipped_scenarios() if p.stem not in listed)
    assert not missing, f"README's scenario table misses {missing}"


def test_every_subcommand_has_help() -> None:
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, command in sub.choices.items():  # type: ignore[union-attr]
        assert command.format_help(), name
