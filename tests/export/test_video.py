"""coexistence.export.video: the run's video.mp4 as time-stamped JPEG frames in each format."""

from __future__ import annotations

import io
import json
import shutil
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
from PIL import Image

from coexistence.export.mcap_writer import LAYOUT, write_mcap
from coexistence.export.rosbag2_writer import write_rosbag2
from coexistence.export.run_data import load_run
from coexistence.export.video import capture_times, run_video
from tests.export.test_mcap import read as read_mcap
from tests.export.test_rosbag2 import read as read_bag


def grey(k: int) -> int:
    return 20 + 8 * k


def with_video(run_dir: Path, folder: Path, frames: int) -> Path:
    """A copy of ``run_dir`` with a 30 fps video of ``frames`` solid grey frames (64 x 48)."""
    out = folder / "run"
    shutil.copytree(run_dir, out)
    writer = imageio.get_writer(
        out / "video.mp4", fps=30, codec="libx264", quality=9, macro_block_size=8
    )
    for k in range(frames):
        writer.append_data(np.full((48, 64, 3), grey(k), dtype=np.uint8))
    writer.close()
    return out


def test_capture_times_at_30_fps_on_a_10_ms_tick() -> None:
    t = np.round(np.arange(0, 101) * 0.01, 10)
    # 1/30 s is 3.3 ticks: a frame every 4th tick
    np.testing.assert_allclose(capture_times(t, 30.0), np.arange(0, 26) * 0.04)


def test_video_frames_in_mcap_and_bag(fullbody_run: Path, tmp_path: Path) -> None:
    run = load_run(fullbody_run)
    expected_times = capture_times(run.t, 30.0)
    assert np.allclose(np.diff(expected_times), 0.04)
    run_dir = with_video(fullbody_run, tmp_path, len(expected_times))
    run = load_run(run_dir)
    video = run_video(run)
    assert video is not None and video.times.shape == expected_times.shape
    topics, messages = read_mcap(write_mcap(run, tmp_path / "v.mcap"))
    assert topics["/video"] == ("foxglove.CompressedImage", len(expected_times))
    layout = json.loads(LAYOUT.read_text())
    assert layout["configById"]["Image!video"]["imageMode"]["imageTopic"] in topics
    for k, (log_time, image) in enumerate(messages["/video"]):
        assert log_time == round(expected_times[k] * 1e9)
        assert image.format == "jpeg"
        pixels = np.asarray(Image.open(io.BytesIO(image.data)))
        assert abs(float(pixels.mean()) - grey(k)) < 4  # h264 + JPEG keep a flat grey
    topics, messages = read_bag(write_rosbag2(run, tmp_path / "bag"))
    assert topics["/video/compressed"] == ("sensor_msgs/msg/CompressedImage", len(expected_times))
    last = messages["/video/compressed"][-1][1]
    pixels = np.asarray(Image.open(io.BytesIO(last.data.tobytes())))
    assert abs(float(pixels.mean()) - grey(len(expected_times) - 1)) < 4


def test_a_video_of_another_length_is_left_out(fullbody_run: Path, tmp_path: Path) -> None:
    run_dir = with_video(fullbody_run, tmp_path, 7)
    run = load_run(run_dir)
    assert run_video(run) is None
    topics, _ = read_mcap(write_mcap(run, tmp_path / "v.mcap"))
    assert "/video" not in topics


def test_no_video_no_topic(fullbody_run: Path) -> None:
    assert run_video(load_run(fullbody_run)) is None


def test_replay_page_links_the_video_with_its_frame_times(
    fullbody_run: Path, tmp_path: Path
) -> None:
    from coexistence.export.replay_page import page_data

    run = load_run(fullbody_run)
    expected_times = capture_times(run.t, 30.0)
    data = page_data(load_run(with_video(fullbody_run, tmp_path, len(expected_times))))
    assert data["video"]["src"] == "video.mp4" and data["video"]["fps"] == 30.0
    np.testing.assert_allclose(data["video"]["times"], expected_times)
    assert page_data(run)["video"] is None
