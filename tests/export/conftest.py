"""Runs the export tests work on, made once per session by the library itself:

- ``framework_run``: the shipped framework demo on the reduced model, its first 20 s (a person,
  an obstacle, the supervisor's states with an evasion and its transitions);
- ``fullbody_run``: 1 s of the NAO full-body walk in MuJoCo (joint angles ``q``);
- ``behaviors_run``: ``framework_run`` with a ``behaviors`` array added to its trajectory
  (the loop does not record it yet), active flags derived from its own states, and the person
  absent (NaN) for the first :data:`ABSENT` samples.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from coexistence.safety.states import Behavior, RobotState
from coexistence.sim.run_file import run_scenario_file
from coexistence.sim.scenario import resolve_scenario_path

ABSENT = 50


@pytest.fixture(scope="session")
def framework_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("framework_run")
    run_scenario_file(resolve_scenario_path("framework_demo_lipm"), out, duration=20.0)
    return out


@pytest.fixture(scope="session")
def fullbody_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("fullbody_run")
    run_scenario_file(resolve_scenario_path("fullbody_walk_nao"), out, duration=1.0)
    return out


@pytest.fixture(scope="session")
def behaviors_run(framework_run: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("behaviors_run") / "run"
    shutil.copytree(framework_run, out)
    with np.load(out / "trajectory.npz") as z:
        arrays = {k: z[k] for k in z.files}
    state = arrays["state"].astype(int)
    behaviors = np.zeros((state.size, len(Behavior)))
    locomotion = list(RobotState).index(RobotState.LOCOMOTION)
    behaviors[:, list(Behavior).index(Behavior.EVASION)] = state == locomotion
    behaviors[:, list(Behavior).index(Behavior.VISUAL_TRACKING)] = np.arange(state.size) % 2
    arrays["humans"] = arrays["humans"].copy()
    arrays["humans"][:ABSENT] = np.nan
    arrays["behaviors"] = behaviors  # a known pattern, replacing the run's own
    np.savez_compressed(out / "trajectory.npz", **arrays)
    return out


def trajectory(run_dir: Path) -> dict[str, np.ndarray]:
    """The arrays of ``run_dir/trajectory.npz``, read with numpy only."""
    with np.load(run_dir / "trajectory.npz") as z:
        return {k: z[k] for k in z.files}
