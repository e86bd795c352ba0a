"""coexistence.export.replay_page and campaign_index: the pages' content (the browser test
loads them in Chromium: test_browser.py)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from coexistence.errors import ScenarioError
from coexistence.export.campaign_index import read_episodes, write_campaign_pages
from coexistence.export.replay_page import frame_indices, page_data, write_replay_page
from coexistence.export.run_data import load_run
from tests.export.conftest import trajectory


def embedded_data(page: str) -> dict:
    match = re.search(r'<script id="run-data" type="application/json">(.*?)</script>', page, re.S)
    assert match is not None
    return json.loads(match.group(1))


def test_page_is_self_contained(framework_run: Path, tmp_path: Path) -> None:
    page = write_replay_page(load_run(framework_run), tmp_path / "replay.html").read_text()
    assert not re.search(r"<script[^>]*\bsrc=", page)
    assert not re.search(r"<link\b", page)
    assert not re.search(r"https?://", page)  # nothing fetched, nothing linked
    assert page.count("<script") == 2  # the data and the inlined script
    data = embedded_data(page)
    z = trajectory(framework_run)
    np.testing.assert_allclose(data["t"], z["t"], atol=1e-6)
    np.testing.assert_allclose(np.reshape(data["com"], (-1, 2)), z["com"][:, :2], atol=1e-4)
    np.testing.assert_allclose(
        np.reshape(data["people"][0]["xy"], (-1, 2)), z["humans"][:, 0], atol=1e-4
    )
    assert data["state"] == z["state"].astype(int).tolist()
    assert [a["r"] for a in data["meta"]["areas"]] == [0.1, 1.0, 2.5]
    assert data["obstacles"] == [{"kind": "disc", "c": [1.7, -0.25], "r": 0.12}]
    assert len(data["footsteps"]) == z["footsteps"].shape[0]
    assert data["skeleton"] is None
    assert len(data["behaviors"]) == z["t"].size  # the active behaviors as recorded


def test_nan_is_null_and_closing_tags_are_escaped(behaviors_run: Path, tmp_path: Path) -> None:
    run = load_run(behaviors_run)
    data = page_data(run)
    assert data["people"][0]["xy"][:2] == [None, None]  # absent: NaN -> null
    page = write_replay_page(run, tmp_path / "p.html").read_text()
    body = re.search(r'<script id="run-data" type="application/json">(.*?)</script>', page, re.S)
    assert body is not None and "</" not in body.group(1)
    z = trajectory(behaviors_run)
    weights = 1 << np.arange(z["behaviors"].shape[1])
    assert data["behaviors"] == (z["behaviors"].astype(int) @ weights).tolist()


def test_frames_are_strided_to_the_cap() -> None:
    idx = frame_indices(10_001, max_frames=1000)
    assert idx[0] == 0 and idx[-1] == 10_000 and len(idx) <= 1001
    assert np.all(np.diff(idx[:-1]) == 11)
    np.testing.assert_array_equal(frame_indices(5, 1000), np.arange(5))


def test_fullbody_page_has_the_side_view(fullbody_run: Path, tmp_path: Path) -> None:
    run = load_run(fullbody_run)
    data = page_data(run)
    sk = data["skeleton"]
    assert sk is not None and sk["bodies"][0] == "torso" and sk["parents"][0] == -1
    assert len(sk["frames"]) == len(sk["pts"]) >= 2
    # the torso (root body) is the base: forward offset 0, height the free joint's z
    z = trajectory(fullbody_run)
    first = np.reshape(sk["pts"][0], (-1, 2))
    assert first[0, 0] == pytest.approx(0.0, abs=1e-4)
    assert first[0, 1] == pytest.approx(z["q"][sk["frames"][0], 2], abs=1e-4)
    # the soles are below the knees, the head above the torso
    names = sk["bodies"]
    assert first[names.index("l_ankle"), 1] < first[names.index("LTibia"), 1]
    assert first[names.index("Head"), 1] > first[0, 1]


def write_campaign(folder: Path, run_dir: Path) -> Path:
    """A hand-made campaign: one passed episode with its run, one failed, one error, and a torn
    last line (an interrupted append)."""
    folder.mkdir(parents=True, exist_ok=True)
    lines = [
        {
            "index": 0,
            "params": {"humans.visitor.speed": 0.25},
            "passed": True,
            "error": None,
            "metrics": {"min_zmp_margin_m": 0.034, "collision": False},
            "run_dir": str(run_dir),
        },
        {
            "index": 1,
            "params": {"humans.visitor.speed": 0.6},
            "passed": False,
            "error": None,
            "metrics": {"min_zmp_margin_m": -0.01, "collision": True},
            "verdicts": [{"name": "no collision", "passed": False, "detail": "collision = True"}],
        },
        {
            "index": 2,
            "params": {"humans.visitor.speed": 9.0},
            "passed": False,
            "error": "ParameterError: speed too high\n  traceback line",
            "metrics": {},
        },
    ]
    text = "\n".join(json.dumps(line) for line in lines) + '\n{"index": 3, "par'
    (folder / "episodes.jsonl").write_text(text)
    return folder


def test_campaign_index(framework_run: Path, tmp_path: Path) -> None:
    folder = write_campaign(tmp_path / "campaign", framework_run)
    episodes = read_episodes(folder)
    assert [e.verdict for e in episodes] == ["passed", "failed", "error"]
    assert episodes[1].failed_checks == ("no collision",)
    index, pages = write_campaign_pages(folder)
    assert pages == [framework_run / "replay.html"]
    html = index.read_text()
    assert "3 episodes: 1 passed, 1 failed, 1 errors" in html
    links = re.findall(r'<a href="([^"]+)">(\d+)</a>', html)
    assert len(links) == 1 and links[0][1] == "0"
    assert (index.parent / links[0][0]).resolve() == (framework_run / "replay.html").resolve()
    assert "ParameterError: speed too high" in html and "traceback line" not in html
    assert html.count("<tr>") == 4  # the header and three episodes


def test_campaign_kept_episode_folders_are_found(framework_run: Path, tmp_path: Path) -> None:
    import shutil

    folder = tmp_path / "campaign"
    shutil.copytree(framework_run, folder / "episodes" / "00001" / "run")
    (folder / "episodes.jsonl").write_text(
        json.dumps({"index": 1, "params": {}, "passed": True, "error": None, "metrics": {}}) + "\n"
    )
    (episode,) = read_episodes(folder)
    assert episode.run_dir == folder / "episodes" / "00001" / "run"


@pytest.mark.parametrize(
    ("line", "key"),
    [
        ('{"params": {}, "passed": true, "error": null, "metrics": {}}', "index"),
        ('{"index": "1", "params": {}, "passed": true, "error": null, "metrics": {}}', "index"),
        ('{"index": 1, "params": {}, "passed": 1, "error": null, "metrics": {}}', "passed"),
        ('{"index": 1, "params": {}, "passed": true, "metrics": {}}', "error"),
        ("[1, 2]", ""),
    ],
)
def test_bad_episode_lines_are_named(tmp_path: Path, line: str, key: str) -> None:
    (tmp_path / "episodes.jsonl").write_text(line + "\n" + line + "\n")
    with pytest.raises(ScenarioError, match=rf"episodes\.jsonl:1: \[{key}\]" if key else "object"):
        read_episodes(tmp_path)


def test_campaign_index_shows_its_summary_and_plots(framework_run: Path, tmp_path: Path) -> None:
    folder = write_campaign(tmp_path / "campaign", framework_run)
    (folder / "summary.json").write_text(json.dumps({"campaign": "speeds", "description": "d <&>"}))
    (folder / "plots").mkdir()
    (folder / "plots" / "pass_rate.png").write_bytes(b"\x89PNG")
    index, _ = write_campaign_pages(folder)
    html = index.read_text()
    assert "<h1>speeds: campaign</h1>" in html and "<p>d &lt;&amp;&gt;</p>" in html
    assert '<img src="plots/pass_rate.png"' in html
