"""The replay pages in a real browser: headless Chromium (Debian's ``chromium`` package).

Each load is one Chromium run with ``--virtual-time-budget`` (the page settles in virtual
time), ``--screenshot`` and ``--dump-dom`` (the page reports its state on ``<body>``: ready,
errors caught by its ``error`` handlers, the time drawn and its world-to-pixel transform). The
robot's position is found in the screenshot by the colour of its marker and compared with
``trajectory.npz``.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from coexistence.export.campaign_index import write_campaign_pages
from coexistence.export.replay_page import write_replay_page
from coexistence.export.run_data import load_run
from tests.export.conftest import trajectory
from tests.export.test_replay_page import write_campaign

CHROMIUM = next(
    (p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if p), None
)
pytestmark = pytest.mark.skipif(
    CHROMIUM is None,
    reason="Chromium not found: apt-get install chromium (scripts/install_system_deps.sh)",
)
ROBOT_RGB = np.array([255, 200, 0])  # the marker colour of replay.js
WINDOW = (1140, 1000)


def load(url: str, tmp_path: Path, name: str) -> tuple[dict[str, str], np.ndarray, str]:
    """Open ``url``: the ``<body>`` data attributes, the screenshot (H, W, 3), stderr."""
    shot = tmp_path / f"{name}.png"
    assert CHROMIUM is not None
    done = subprocess.run(
        [
            CHROMIUM,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            f"--window-size={WINDOW[0]},{WINDOW[1]}",
            f"--user-data-dir={tmp_path / f'profile-{name}'}",
            "--virtual-time-budget=3000",
            "--enable-logging=stderr",
            f"--screenshot={shot}",
            "--dump-dom",
            url,
        ],
        capture_output=True,
        text=True,
        timeout=90,
        check=True,
    )
    body = re.search(r"<body([^>]*)>", done.stdout)
    assert body is not None, done.stdout[:500]
    attributes = dict(re.findall(r'data-([a-z-]+)="([^"]*)"', body.group(1)))
    return attributes, iio.imread(shot)[..., :3], done.stderr


def robot_pixel(image: np.ndarray) -> np.ndarray:
    """Centroid (x, y) px of the robot marker's pixels in ``image``."""
    close = np.all(np.abs(image.astype(int) - ROBOT_RGB) <= 25, axis=2)
    ys, xs = np.nonzero(close)
    assert xs.size > 30, "robot marker not found in the screenshot"
    return np.array([xs.mean(), ys.mean()])


def page_errors(attributes: dict[str, str], stderr: str) -> list[str]:
    console = [line for line in stderr.splitlines() if "CONSOLE" in line and "Uncaught" in line]
    return console + ([f"{attributes.get('errors')} errors"] if attributes["errors"] != "0" else [])


def test_scrubbing_moves_the_robot_as_in_the_trajectory(
    framework_run: Path, tmp_path: Path
) -> None:
    page = write_replay_page(load_run(framework_run))
    z = trajectory(framework_run)
    seen = {}
    for i in (100, z["t"].size - 1):  # t = 1 s (idle) and the end (after the evasion)
        time = float(z["t"][i])
        attributes, image, stderr = load(f"{page.as_uri()}#t={time}", tmp_path, f"t{i}")
        assert attributes["ready"] == "1" and page_errors(attributes, stderr) == []
        assert float(attributes["time"]) == pytest.approx(time)
        scale = float(attributes["scale"])
        origin = np.array([float(attributes["origin-x"]), float(attributes["origin-y"])])
        expected = origin + scale * np.array([z["com"][i, 0], -z["com"][i, 1]])
        drawn = robot_pixel(image)
        np.testing.assert_allclose(drawn, expected, atol=1.5)
        seen[i] = drawn
    first, last = seen.values()
    com_moved = z["com"][-1, :2] - z["com"][100, :2]
    assert np.linalg.norm(com_moved) > 0.2  # the evasion moved it (the run's own record)
    np.testing.assert_allclose(last - first, scale * com_moved * [1, -1], atol=2.0)


def test_a_broken_page_is_caught(framework_run: Path, tmp_path: Path) -> None:
    """The error check can fail: a page whose data is not JSON reports its error."""
    page = write_replay_page(load_run(framework_run), tmp_path / "broken.html")
    text = page.read_text()
    page.write_text(text.replace('type="application/json">{', 'type="application/json">{{', 1))
    attributes, _, stderr = load(page.as_uri(), tmp_path, "broken")
    assert attributes.get("ready") != "1"
    assert page_errors(attributes, stderr) != []


def test_fullbody_page_draws_the_side_view(fullbody_run: Path, tmp_path: Path) -> None:
    page = write_replay_page(load_run(fullbody_run))
    attributes, image, stderr = load(f"{page.as_uri()}#t=0.5", tmp_path, "fullbody")
    assert attributes["ready"] == "1" and page_errors(attributes, stderr) == []
    # the stick figure: dark pixels right of the top view (the side-view canvas)
    side = image[100:600, 850:1100]  # below the caption
    assert np.count_nonzero(np.all(side < 80, axis=2)) > 200


def test_campaign_index_and_its_episode_page(framework_run: Path, tmp_path: Path) -> None:
    folder = write_campaign(tmp_path / "campaign", framework_run)
    index, pages = write_campaign_pages(folder)
    assert pages == [framework_run / "replay.html"]  # the page the scrubbing test loads
    _, image, stderr = load(index.as_uri(), tmp_path, "index")
    assert [line for line in stderr.splitlines() if "Uncaught" in line] == []
    # the verdict colours are drawn: green (passed), red (failed)
    assert np.any(np.all(np.abs(image.astype(int) - [26, 127, 55]) < 20, axis=2))
    assert np.any(np.all(np.abs(image.astype(int) - [187, 0, 0]) < 20, axis=2))
