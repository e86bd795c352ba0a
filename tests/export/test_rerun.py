"""coexistence.export.rerun_writer, read back with Rerun's own RRD reader (optional extra)."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

from coexistence.export.rerun_writer import write_rerun
from coexistence.export.run_data import load_run
from tests.export.conftest import trajectory

rr_chunk = pytest.importorskip(
    "rerun.chunk", reason="rerun-sdk is not installed (pip install 'coexistence[rerun]')"
)


def read(path: Path) -> dict[str, dict[str, list]]:
    """Entity path -> {"time": [s], component: [values]} of every non-static row, time order."""
    columns: dict[str, dict[str, list]] = defaultdict(lambda: defaultdict(list))
    for chunk in rr_chunk.RrdReader(str(path)).stream():
        if chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        if "time" not in batch.schema.names:
            continue
        cols = columns[chunk.entity_path]
        cols["time"].extend(v * 1e-9 for v in batch.column("time").cast("int64").to_pylist())
        for field in batch.schema:
            if (field.metadata or {}).get(b"rerun:kind") == b"data":
                cols[field.name].extend(batch.column(field.name).to_pylist())
    out: dict[str, dict[str, list]] = {}
    for entity, cols in columns.items():
        order = np.argsort(cols["time"], kind="stable")
        out[entity] = {k: [v[i] for i in order] for k, v in cols.items() if len(v) == len(order)}
    return out


def test_entities_rows_and_values(framework_run: Path, tmp_path: Path) -> None:
    z = trajectory(framework_run)
    n = z["t"].size
    data = read(write_rerun(load_run(framework_run), tmp_path / "run.rrd"))
    for entity in (
        "/world/base",
        "/world/com",
        "/world/zmp",
        "/world/capture_point",
        "/scalars/d_uo",
        "/supervisor/state_index",
        "/world/people/visitor",
    ):
        assert len(data[entity]["time"]) == n, entity
    assert len(data["/world/footsteps"]["time"]) == z["footsteps"].shape[0]
    times = np.array(data["/world/com"]["time"])
    np.testing.assert_allclose(times, z["t"], atol=1e-9)
    com = np.array([p[0] for p in data["/world/com"]["Points3D:positions"]])
    np.testing.assert_allclose(com, z["com"], atol=1e-6)  # float32 in Rerun
    d_uo = np.array([v[0] for v in data["/scalars/d_uo"]["Scalars:scalars"]])
    np.testing.assert_allclose(d_uo, z["d_uo"])
    person = np.array([p[0] for p in data["/world/people/visitor"]["Points3D:positions"]])
    np.testing.assert_allclose(person[:, :2], z["humans"][:, 0], atol=1e-6)
    last = data["/world/footsteps"]["Boxes3D:centers"][-1]
    assert len(last) == z["footsteps"].shape[0]


def test_fullbody_joints(fullbody_run: Path, tmp_path: Path) -> None:
    z = trajectory(fullbody_run)
    data = read(write_rerun(load_run(fullbody_run), tmp_path / "fb.rrd"))
    knee = np.array([v[0] for v in data["/joints/LKneePitch"]["Scalars:scalars"]])
    # LKneePitch is the 6th hinge of the NAO model: column 7 + 5 of q
    np.testing.assert_allclose(knee, z["q"][:, 12])
