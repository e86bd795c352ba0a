"""Videos are written at the rate they were captured (issue 14: captured at 25 Hz on the 10 ms
control period, written at 30 fps, they played 1.2x fast)."""

from __future__ import annotations

import tomllib

import imageio.v2 as imageio
import numpy as np
import pytest

from coexistence.export.video import capture_times
from coexistence.gait.locomotion import VelocityReference
from coexistence.gait.planned_gait import StandingGenerator
from coexistence.plants.mujoco.framework_video import FrameworkVideo
from coexistence.plants.mujoco.render import RenderingUnavailable, VideoRecorder, capture_rate
from coexistence.robots import get_robot
from coexistence.sim.build import build_framework_robot
from coexistence.sim.scenario import parse_scenario

from .loop import make_rig

DT = 0.01


@pytest.mark.parametrize(
    ("fps", "tick", "expected"),
    [(30.0, 0.01, 25.0), (25.0, 0.01, 25.0), (20.0, 0.01, 20.0), (60.0, 0.01, 50.0),
     (200.0, 0.01, 100.0), (30.0, 0.002, 1 / 0.034)],
)  # fmt: skip
def test_capture_rate_is_one_frame_every_whole_number_of_ticks(fps, tick, expected) -> None:
    assert capture_rate(fps, tick) == pytest.approx(expected)


def _written_fps(path) -> float:
    reader = imageio.get_reader(path)
    try:
        return float(reader.get_meta_data()["fps"])
    finally:
        reader.close()


def test_recorder_asked_for_30_fps_on_10_ms_ticks_writes_25(tmp_path) -> None:
    rig = make_rig("nao")
    try:
        recorder = VideoRecorder(rig.sim.model, width=64, height=48, fps=30.0)
    except RenderingUnavailable as error:
        pytest.skip(f"no offscreen GL back end: {error}")
    hold = rig.controller.standing_reference(rig.q)
    times = []
    for _ in range(40):
        rig.run(DT, lambda t: hold)
        if recorder.capture(rig.sim.data):
            times.append(float(rig.sim.data.time))
    video = recorder.save_mp4(tmp_path / "rate.mp4")
    recorder.close()
    period = float(np.median(np.diff(times)))  # the capture period, measured
    assert period == pytest.approx(0.04, abs=1e-6)
    assert _written_fps(video) == pytest.approx(1.0 / period, rel=1e-3)


SCENE = """
[scenario]
name = "video"
robot = "nao"
duration = 1.0
"""


def test_framework_video_asked_for_30_fps_writes_the_capture_rate(tmp_path) -> None:
    scenario = parse_scenario(tomllib.loads(SCENE), source="<test>")
    robot = build_framework_robot(scenario, get_robot("nao"), settle_time=0.05)
    try:
        video = FrameworkVideo(robot, width=64, height=48, fps=30.0)
    except RenderingUnavailable as error:
        pytest.skip(f"no offscreen GL back end (MUJOCO_GL=egl or osmesa): {error}")
    generator = StandingGenerator(robot.standing_feet(), robot.measure().com)
    ticks = np.arange(40) * DT
    captured = []
    for t in ticks:
        robot.apply(generator.step(float(t), robot.measure(), VelocityReference()), float(t), DT)
        if video.capture(robot, float(t), "idle", (0.2,)):
            captured.append(float(t))
    paths = video.save(tmp_path / "out")
    period = float(np.median(np.diff(captured)))
    assert period == pytest.approx(0.04, abs=1e-9)
    written = _written_fps(paths[0])
    assert written == pytest.approx(1.0 / period, rel=1e-3)
    # the replay page maps frames to times from the written rate: the captured ticks
    np.testing.assert_allclose(capture_times(ticks, written), captured)
