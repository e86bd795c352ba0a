"""The public DIAG-Robotics-Lab/ismpc HRP-4 simulation (IS-MPC + inverse dynamics, MuJoCo),
run headless for the side-by-side real-time factor of ``bench_fullbody_walk.py``.

Nothing is fetched at run time: the benchmark takes the path of a local copy of that
repository (``--diag PATH`` or the environment variable ``DIAG_ISMPC_DIR``) and the Python
interpreter that has its dependencies (``--diag-python`` or ``DIAG_ISMPC_PYTHON``; default the
running one). Its ``pyproject.toml`` asks for Python >= 3.12, ``pin`` (Pinocchio),
``proxsuite``, ``piqp``, ``mujoco`` and ``matplotlib``; on this machine a Python 3.12 venv with
``pip install pin proxsuite piqp mujoco matplotlib`` runs it. Without a path the comparison is
skipped (the result says why).

What runs: ``sim_mujoco.Hrp4Controller`` (its own parameters: HRP-4, delta = 10 ms, N = 100,
single/double support 0.7/0.3 s), exactly its ``__main__`` loop without the viewer: every
10 ms one ``control()`` (Kalman filter, IS-MPC solved every period, i.e. replanning at
100 Hz, foot trajectories, inverse dynamics QP) and one ``mj_step`` (its model's timestep is
the 10 ms control period: no physics sub-steps). Its periodic ``[perf ...]`` prints are
captured; the last one is returned. ``cpu_real_time_factor`` divides the simulated time by the
child's process CPU time of the loop (the construction apart), as for our loop.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

#: Environment variables naming the local copy and its interpreter.
DIR_VARIABLE = "DIAG_ISMPC_DIR"
PYTHON_VARIABLE = "DIAG_ISMPC_PYTHON"

_DRIVER = r"""
import contextlib, io, json, os, sys, time
sys.path.insert(0, os.getcwd())
import mujoco
import sim_mujoco
duration = float(sys.argv[1])
built = time.perf_counter()
with contextlib.redirect_stdout(io.StringIO()):
    node = sim_mujoco.Hrp4Controller()
built = time.perf_counter() - built
steps = round(duration / node.model.opt.timestep)
log = io.StringIO()
wall, cpu = time.perf_counter(), time.process_time()
with contextlib.redirect_stdout(log):
    for _ in range(steps):
        node.control()
        mujoco.mj_step(node.model, node.data)
wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
simulated = steps * node.model.opt.timestep
perf = [line for line in log.getvalue().splitlines() if line.startswith("[perf")]
print(json.dumps({
    "simulated_s": simulated,
    "cpu_real_time_factor": simulated / cpu,
    "real_time_factor": simulated / wall,
    "build_s": built,
    "replan_hz": 1.0 / node.model.opt.timestep,
    "base_height_m": float(node.data.qpos[2]),
    "walked_x_m": float(node.data.qpos[0]),
    "last_perf": perf[-1] if perf else "",
}))
"""


def locate(path: str | None, python: str | None) -> tuple[Path, str] | str:
    """The local copy and its interpreter, or the reason the comparison is skipped."""
    directory = path or os.environ.get(DIR_VARIABLE)
    if not directory:
        return f"no local copy of DIAG-Robotics-Lab/ismpc given (--diag PATH or {DIR_VARIABLE})"
    root = Path(directory)
    if not (root / "sim_mujoco.py").is_file():
        return f"{root} has no sim_mujoco.py: not a copy of DIAG-Robotics-Lab/ismpc"
    return root, python or os.environ.get(PYTHON_VARIABLE) or sys.executable


def run(root: Path, python: str, duration: float, timeout: float = 1800.0) -> dict[str, object]:
    """Run the DIAG simulation headless for ``duration`` s of simulated time in a child
    process (single-threaded BLAS, matplotlib without a display); its figures, or
    ``{"skipped": reason}`` when it fails (e.g. a missing dependency: the child's last error
    line is the reason)."""
    env = dict(os.environ, MPLBACKEND="Agg", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    try:
        done = subprocess.run(
            [python, "-c", _DRIVER, str(duration)],
            cwd=root,
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired) as error:
        return {"skipped": f"{python} could not run the DIAG simulation: {error}"}
    lines = done.stdout.strip().splitlines()
    if done.returncode != 0 or not lines:
        errors = done.stderr.strip().splitlines()
        return {
            "skipped": f"the DIAG simulation failed: {errors[-1] if errors else done.returncode}"
        }
    result: dict[str, object] = json.loads(lines[-1])
    return result
