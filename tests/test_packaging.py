"""The wheel is self-contained: built from a copy of the tree, installed into a fresh virtual
environment without the source tree, its ``coexistence`` command lists the shipped scenarios,
runs one and runs a benchmark from a folder outside the repository (issue 13, packaging).

The fresh environment gets the project's dependencies from the running interpreter's
site-packages through a ``.pth`` line (no network, no second install of MuJoCo); a ``.pth``
line adds a folder without processing the ``.pth`` files inside it, so the editable install of
the checkout (``__editable__.coexistence-*.pth`` pointing at ``src/``) stays invisible.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import venv
import zipfile
from importlib.metadata import version
from pathlib import Path

import pytest

from coexistence.data import data_dir

REPO = Path(__file__).resolve().parents[1]
#: Never copied into the build tree (caches, results, the environment, git).
SKIP = {
    ".venv",
    ".git",
    "results",
    "build",
    "dist",
    ".hypothesis",
    ".pytest_cache",
    ".mypy_cache",
    ".ruff_cache",
    "__pycache__",
}


def _ignore(folder: str, names: list[str]) -> set[str]:
    return {n for n in names if n in SKIP or n.endswith(".egg-info")}


def _run(args: list[str | Path], cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    proc = subprocess.run(
        [str(a) for a in args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, f"{args} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    return proc


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str], Path]:
    """(the fresh environment's ``coexistence`` script, its environment, the wheel)."""
    root = tmp_path_factory.mktemp("packaging")
    tree = root / "tree"
    shutil.copytree(REPO, tree, symlinks=True, ignore=_ignore)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env.update(OPENBLAS_NUM_THREADS="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    # The environment's setuptools when it can build the project (no network), else pip's
    # isolated build (fetches setuptools from PyPI).
    recent = int(version("setuptools").split(".")[0]) >= 77
    no_isolation = ["--no-build-isolation"] if recent else []
    dist = root / "dist"
    _run(
        [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", *no_isolation, "-w", dist, tree],
        cwd=root,
        env=env,
    )
    (wheel,) = dist.glob("coexistence-*.whl")
    fresh = root / "fresh"
    venv.EnvBuilder(with_pip=False).create(fresh)
    python = fresh / "bin" / "python"
    _run(
        [sys.executable, "-m", "pip", "--python", python, "install", "-q", "--no-deps", wheel],
        cwd=root,
        env=env,
    )
    site = Path(
        _run(
            [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            cwd=root,
            env=env,
        ).stdout.strip()
    )
    deps = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    (site / "project_deps.pth").write_text("\n".join(sorted(deps)) + "\n")
    shutil.rmtree(tree)  # nothing of the source tree is left to fall back on
    return fresh / "bin" / "coexistence", env, wheel


def test_wheel_ships_the_scenarios_and_benchmarks(installed: tuple[Path, dict, Path]) -> None:
    _, _, wheel = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    for folder, pattern in (("scenarios", "*.toml"), ("benchmarks", "*.py")):
        shipped = {p.name for p in data_dir(folder).glob(pattern)}
        assert shipped, folder
        assert {f"coexistence/data/{folder}/{n}" for n in shipped} <= names
    assert not any("__pycache__" in n or n.startswith("tests/") for n in names)


def test_installed_wheel_runs_without_the_source_tree(
    installed: tuple[Path, dict, Path], tmp_path: Path
) -> None:
    script, env, _ = installed
    python = script.parent / "python"
    where = _run([python, "-c", "import coexistence; print(coexistence.__file__)"], tmp_path, env)
    assert Path(where.stdout.strip()).is_relative_to(script.parents[1])
    assert not Path(where.stdout.strip()).is_relative_to(REPO)

    listed = _run([script, "scenarios"], tmp_path, env).stdout.splitlines()
    assert sorted(line.split()[0] for line in listed) == sorted(
        p.stem for p in data_dir("scenarios").glob("*.toml")
    )

    out = tmp_path / "zmp_walk"
    _run([script, "run", "zmp_walk", "--out", out, "--quiet"], tmp_path, env)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["scenario"] == "zmp_walk"
    assert metrics["com_bounded"] is True
    assert (out / "trajectory.npz").stat().st_size > 0

    bench = _run([script, "bench", "closed_form", "--json"], tmp_path, env)
    results = json.loads(bench.stdout)
    assert 0.0 < results["build_20_steps_median_us"] <= results["build_20_steps_p99_us"]
