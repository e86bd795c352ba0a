"""Campaign plots: the heat map's cell values (pass rate, metric median) and the files."""

import math

import numpy as np

from coexistence.campaigns.plots import heat_map_values, plot_heat_map
from coexistence.campaigns.records import EpisodeRecord


def _records():
    """Two cells of (speed, k) with two episodes each, one cell empty; radius = speed / k."""
    out = []
    for index, (speed, k, passed) in enumerate(
        [(0.1, 0.2, True), (0.1, 0.2, False), (0.2, 0.2, True), (0.2, 0.2, True)]
    ):
        radius = speed / k + (0.1 if index == 1 else 0.0)
        out.append(
            EpisodeRecord(
                index, 0, {"speed": speed, "k": k}, passed, None, {"r": {"radius": radius}}
            )
        )
    return out


def test_pass_rate_and_median_per_cell():
    records = _records()
    rate = heat_map_values(records, "speed", [0.1, 0.2], "k", [0.2, 0.4])
    np.testing.assert_allclose(rate[0], [0.5, 1.0])
    assert np.all(np.isnan(rate[1]))  # no episode at k = 0.4
    median = heat_map_values(records, "speed", [0.1, 0.2], "k", [0.2, 0.4], metric="r.radius")
    assert median[0, 0] == np.median([0.5, 0.6]) and median[0, 1] == 1.0
    missing = heat_map_values(records, "speed", [0.1, 0.2], "k", [0.2], metric="r.nothing")
    assert all(math.isnan(v) for v in missing.ravel())


def test_heat_map_file(tmp_path):
    path = plot_heat_map(
        _records(), "speed", [0.1, 0.2], "k", [0.2, 0.4], tmp_path / "h.png", "t", "r.radius"
    )
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 1000
