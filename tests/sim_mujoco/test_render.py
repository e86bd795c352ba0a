"""Offscreen rendering writes a non-empty MP4 and a PNG strip."""

from __future__ import annotations

import imageio.v2 as imageio
import pytest

from coexistence.plants.mujoco.render import RenderingUnavailable, VideoRecorder

from .loop import make_rig


def test_mp4_and_png_strip(tmp_path):
    rig = make_rig("nao")
    try:
        recorder = VideoRecorder(rig.sim.model, width=160, height=120, fps=20.0)
    except RenderingUnavailable as error:
        pytest.skip(f"no offscreen GL back end: {error}")
    hold = rig.controller.standing_reference(rig.q)
    for _ in range(30):
        rig.run(0.01, lambda t: hold)
        recorder.capture(rig.sim.data)
    assert len(recorder.frames) == 6  # 0.3 s at 20 Hz
    assert recorder.frames[0].std() > 5.0  # not a blank image
    video = recorder.save_mp4(tmp_path / "stand.mp4")
    strip = recorder.save_strip(tmp_path / "stand.png", count=3)
    recorder.close()
    assert video.stat().st_size > 1000
    image = imageio.imread(strip)
    assert image.shape == (120, 3 * 160, 3)


def test_default_video_rate_is_captured_and_written_alike(tmp_path):
    """Regression (issue 14): videos were captured at 25 Hz (the first 10 ms tick 1/30 s after
    the last frame) and written at 30 fps, so they played 1.2x fast. The default rate divides
    the 100 Hz control rate: 1 s of ticks gives 25 frames and the file says 25 fps."""
    rig = make_rig("nao")
    try:
        recorder = VideoRecorder(rig.sim.model, width=64, height=48)
    except RenderingUnavailable as error:
        pytest.skip(f"no offscreen GL back end: {error}")
    hold = rig.controller.standing_reference(rig.q)
    for _ in range(100):
        rig.run(0.01, lambda t: hold)
        recorder.capture(rig.sim.data)
    assert len(recorder.frames) == 25
    video = recorder.save_mp4(tmp_path / "rate.mp4")
    recorder.close()
    reader = imageio.get_reader(video)
    assert reader.get_meta_data()["fps"] == pytest.approx(25.0)
    reader.close()
