"""The framework video's frames (plants/mujoco/video_frame.py, render_process.py,
video_writer.py, framework_video.py): a recorded frame state renders the live scene exactly,
the render process writes the same frames as in-process rendering, the written video has one
frame per capture at the captured rate, and failures in the child reach the caller."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import imageio.v2 as imageio
import mujoco
import numpy as np
import pytest

from coexistence.errors import LifecycleError, ParameterError
from coexistence.export.video import capture_times
from coexistence.gait.locomotion import VelocityReference
from coexistence.gait.planned_gait import StandingGenerator
from coexistence.plants.mujoco.framework_robot import FullBodyRobot
from coexistence.plants.mujoco.framework_video import FrameworkVideo
from coexistence.plants.mujoco.render import RenderingUnavailable, label, make_renderer
from coexistence.plants.mujoco.render_process import (
    InProcessRendering,
    RenderProcess,
    RenderProcessError,
)
from coexistence.plants.mujoco.video_frame import (
    AREA_COLOURS,
    CAMERA_AZIMUTH,
    CAMERA_ELEVATION,
    RING_SAGITTA,
    FrameRenderer,
    FrameState,
    Kinematics,
    camera_inset,
    chord_boxes,
    chord_count,
    inset_scale,
    ring_segments,
)
from coexistence.plants.mujoco.video_writer import VideoWriter
from coexistence.robots import get_robot
from coexistence.sim.build import build_framework_robot
from coexistence.sim.scenario import parse_scenario

DT = 0.01
W, H = 160, 120
AREAS = (0.1, 0.5, 0.5, 1.0)

SCENE = """
[scenario]
name = "video"
robot = "nao"
duration = 1.0

[[humans]]
name = "walker"
motion = "line"
start = [1.5, 0.2]
velocity = [-0.5, 0.0]

[[obstacles]]
name = "pillar"
shape = "disc"
center = [1.2, -0.4]
radius = 0.1
height = 1.0
mapped = false
"""


def _gl_or_skip(model: mujoco.MjModel) -> None:
    try:
        make_renderer(model, width=16, height=16).close()
    except RenderingUnavailable as error:
        pytest.skip(f"no offscreen GL back end (MUJOCO_GL=egl or osmesa): {error}")


@pytest.fixture(scope="module")
def robot() -> FullBodyRobot:
    scenario = parse_scenario(tomllib.loads(SCENE), source="<test>")
    robot = build_framework_robot(scenario, get_robot("nao"), settle_time=0.05)
    _gl_or_skip(robot.simulation.model)
    return robot


def _step(robot: FullBodyRobot, generator: StandingGenerator, t: float) -> None:
    robot.apply(generator.step(t, robot.measure(), VelocityReference()), t, DT)
    robot.camera_view(t)  # the head camera's image at its rate, as the loop reads it


def _state(robot: FullBodyRobot, t: float, text: str = "idle: visual_tracking") -> FrameState:
    view = robot.camera_view_now
    return FrameState(
        time=t,
        kinematics=Kinematics.of(robot.simulation.data),
        com=robot.world_com.copy(),
        areas=AREAS,
        text=text,
        inset=None if view is None else view.frame.rgb,
        box=view.detections[0].bbox if view is not None and view.detections else None,
    )


@pytest.fixture(scope="module")
def states(robot: FullBodyRobot) -> list[FrameState]:
    """A frame state every 4 ticks over 0.6 s of standing while a person walks by."""
    generator = StandingGenerator(robot.standing_feet(), robot.measure().com)
    out = []
    start = robot.time
    for k in range(60):
        t = start + k * DT
        _step(robot, generator, t)
        if k % 4 == 0:
            out.append(_state(robot, t, f"t = {t:.2f}"))
    return out


def _frames(path: Path) -> list[np.ndarray]:
    reader = imageio.get_reader(path, "ffmpeg")
    try:
        return [np.asarray(f) for f in reader]
    finally:
        reader.close()


def test_chord_count_keeps_the_chords_within_the_sagitta() -> None:
    for radius in (0.05, 0.1, 0.5, 1.0, 2.5, 7.0):
        n = chord_count(radius)
        sagitta = radius * (1.0 - math.cos(math.pi / n))  # a chord's distance to its arc
        assert sagitta <= RING_SAGITTA + 1e-12
        if n > 8:  # one chord fewer would leave the circle by more
            assert radius * (1.0 - math.cos(math.pi / (n - 1))) > RING_SAGITTA
    assert chord_count(2.5) == 65  # as fine as the 64 chords drawn before at d_track
    with pytest.raises(ParameterError):
        chord_count(0.0)


def test_chord_boxes_cover_the_chords_end_to_end() -> None:
    segments = ring_segments(np.array([0.3, -0.2]), 1.0)
    ends = np.linalg.norm(segments[..., :2] - [0.3, -0.2], axis=-1)
    np.testing.assert_allclose(ends, 1.0, atol=1e-12)
    np.testing.assert_array_equal(segments[1:, 0], segments[:-1, 1])  # a closed polygon
    width = 0.012
    centres, sizes, mats = chord_boxes(segments, width)
    for (a, b), c, s, m in zip(segments, centres, sizes, mats, strict=True):
        rotation = m.reshape(3, 3)
        np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
        # the box's ends, along its x axis, lie half a width beyond the chord's ends
        x_axis = rotation[:, 0]
        for end, sign in ((b, 1.0), (a, -1.0)):
            tip = c + sign * s[0] * x_axis
            np.testing.assert_allclose(tip, end + sign * 0.5 * width * x_axis, atol=1e-12)
        assert s[1] == pytest.approx(0.5 * width) and rotation[2, 2] == 1.0


def test_the_inset_stays_clear_of_the_robot_in_the_middle_of_the_frame() -> None:
    scale = inset_scale(640, 160)
    assert scale == pytest.approx((0.38 * 640 - 10) / 160)  # below twice, the former size
    rng = np.random.default_rng(3)
    image = rng.integers(0, 256, (120, 160, 3), dtype=np.uint8)
    out = camera_inset(np.zeros((480, 640, 3), np.uint8), image, (10, 20, 50, 60), scale=scale)
    drawn = np.nonzero(out.any(axis=(0, 2)))[0]
    assert drawn.min() >= 320 + 0.12 * 640 - 1  # border included
    w = round(160 * scale)
    x0 = 640 - 8 - w
    assert out[8 + round(20 * scale) + 1, x0 + round(30 * scale)].tolist() == [230, 30, 30]
    # a whole scale enlarges by repeating pixels (reference: numpy's repeat)
    big = camera_inset(np.zeros((480, 640, 3), np.uint8), image, None, scale=2)
    np.testing.assert_array_equal(big[8:248, 312:632], image.repeat(2, 0).repeat(2, 1))


def test_a_recorded_state_renders_the_live_scene(robot: FullBodyRobot, states) -> None:
    """Reference: MuJoCo's renderer on the live data with the same settings and camera."""
    model, data = robot.simulation.model, robot.simulation.data
    quality = model.vis.quality
    samples, quality.offsamples = quality.offsamples, 0
    reference = mujoco.Renderer(model, height=H, width=W)
    quality.offsamples = samples
    reference.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
    reference.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.azimuth, camera.elevation = CAMERA_AZIMUTH, CAMERA_ELEVATION
    com = robot.world_com
    camera.lookat[:] = [com[0], com[1], 0.5 * com[2]]
    camera.distance = 1.7 * 0.5 + 0.6  # no areas: the camera keeps 0.5 m in view
    reference.update_scene(data, camera=camera)
    expected = label(reference.render(), "live", corner="bottom")
    reference.close()
    # the skybox and the haze, which the video leaves out, are not in view from its camera
    renderer = FrameRenderer(model, width=W, height=H)
    try:
        now = FrameState(1.0, Kinematics.of(data), com.copy(), (), "live")
        np.testing.assert_array_equal(renderer.render(now), expected)
        earlier = FrameState(1.0, states[0].kinematics, com.copy(), (), "live")
        assert not np.array_equal(renderer.render(earlier), expected)  # the poses matter
    finally:
        renderer.close()


def test_a_ring_as_large_as_an_inner_one_is_drawn_once_in_its_colour(
    robot: FullBodyRobot, states
) -> None:
    renderer = FrameRenderer(robot.simulation.model, width=W, height=H)
    try:
        base = states[0]
        twice = FrameState(base.time, base.kinematics, base.com, (0.5, 0.5), "x")
        once = FrameState(base.time, base.kinematics, base.com, (0.5,), "x")
        np.testing.assert_array_equal(renderer.render(twice), renderer.render(once))
        none = renderer.render(FrameState(base.time, base.kinematics, base.com, (0.0, 0.5), "x"))
        ring = np.abs(none.astype(int) - renderer.render(once)).sum(axis=2) > 0
        assert ring.sum() > 50  # the 0.5 m ring, now drawn in the second colour
        red = np.array(AREA_COLOURS[0][:3]) * 255
        assert np.abs(renderer.render(once)[ring] - red).sum(axis=1).min() < 60
    finally:
        renderer.close()


def test_render_process_writes_the_in_process_frames(tmp_path: Path, robot, states) -> None:
    model = robot.simulation.model
    assert any(s.inset is not None and s.box is not None for s in states)  # inset drawn
    written = {}
    for name, sink_class in (("process", RenderProcess), ("here", InProcessRendering)):
        sink = sink_class(model, tmp_path / name, fps=25.0, width=W, height=H, ring_width=0.012)
        for state in states:
            sink.submit(state)
        written[name] = sink.finish()
        sink.close()
    (video_p, strip_p), (video_h, strip_h) = written["process"], written["here"]
    # the snapshot strip holds raw (half-size) frames, losslessly: equal pixel for pixel
    np.testing.assert_array_equal(imageio.imread(strip_p), imageio.imread(strip_h))
    # the encoder is deterministic: the same frames give the same decoded video
    frames_p, frames_h = _frames(video_p), _frames(video_h)
    assert len(frames_p) == len(frames_h) == len(states)
    for a, b in zip(frames_p, frames_h, strict=True):
        np.testing.assert_array_equal(a, b)
    # and the decoded frames are the rendered ones, up to the lossy encoding
    renderer = FrameRenderer(model, width=W, height=H)
    try:
        for state, frame in zip(states[::5], frames_p[::5], strict=True):
            error = np.abs(renderer.render(state).astype(float) - frame).mean()
            assert error < 6.0
    finally:
        renderer.close()


def test_the_video_has_one_frame_per_capture_at_the_captured_rate(tmp_path, robot) -> None:
    video = FrameworkVideo(robot, width=W, height=H, fps=30.0)  # renders in a child process
    generator = StandingGenerator(robot.standing_feet(), robot.measure().com)
    ticks = robot.time + np.arange(70) * DT
    captured = []
    for t in ticks:
        _step(robot, generator, float(t))
        if video.capture(robot, float(t), "idle", AREAS):
            captured.append(float(t))
    assert video.frame_count == len(captured) == 18  # every 4th tick: 25 Hz
    mp4, strip = video.save(tmp_path / "out")
    reader = imageio.get_reader(mp4, "ffmpeg")
    try:
        fps = float(reader.get_meta_data()["fps"])
        count = reader.count_frames()
    finally:
        reader.close()
    assert count == len(captured)
    assert fps == pytest.approx(25.0, rel=1e-3)  # written at the captured rate
    np.testing.assert_allclose(capture_times(ticks, fps), captured)  # the replay's times
    # 0.68 s of frames: snapshot candidates at the first and 0.52 s later, both shown
    assert captured[-1] - captured[0] == pytest.approx(0.68)
    assert imageio.imread(strip).shape == (H // 2, 2 * W // 2, 3)
    with pytest.raises(ParameterError):
        video.capture(robot, 9.0, "idle", AREAS)


def test_a_failure_in_the_render_process_is_raised_here(tmp_path, robot, states) -> None:
    sink = RenderProcess(
        robot.simulation.model, tmp_path, fps=25.0, width=W, height=H, ring_width=0.012
    )
    try:
        sink.submit(states[0])
        bad = Kinematics(**{k: v[:1] for k, v in vars(states[0].kinematics).items()})
        sink.submit(FrameState(0.1, bad, states[0].com, AREAS, "x"))
        with pytest.raises(RenderProcessError, match="not the model the state was recorded"):
            sink.finish()
    finally:
        sink.close()
    with pytest.raises(LifecycleError):
        sink.submit(states[0])


def test_a_render_process_that_dies_while_starting_is_reported_not_waited_for(
    tmp_path, robot, states, monkeypatch
) -> None:
    monkeypatch.setenv("MUJOCO_GL", "none-such")  # the child's ``import mujoco`` fails
    sink = RenderProcess(
        robot.simulation.model, tmp_path, fps=25.0, width=W, height=H, ring_width=0.012
    )
    try:
        with pytest.raises(RenderProcessError, match="without a report"):
            sink.submit(states[0])
            sink.finish()
    finally:
        sink.close()


def test_a_render_process_left_without_close_is_stopped_when_collected(
    tmp_path, robot, states
) -> None:
    import gc

    sink = RenderProcess(
        robot.simulation.model, tmp_path, fps=25.0, width=W, height=H, ring_width=0.012
    )
    sink.submit(states[0])
    child = sink._process  # what a run that raised leaves behind
    assert child.is_alive()
    del sink
    gc.collect()
    assert not child.is_alive()


def test_video_writer_counts_frames_and_refuses_writes_after_finish(tmp_path) -> None:
    writer = VideoWriter(tmp_path, fps=10.0)
    frame = np.zeros((48, 64, 3), dtype=np.uint8)
    for k in range(12):
        writer.write(0.1 * k, frame + k)
    assert writer.frame_count == 12
    video, strip = writer.finish()
    assert len(_frames(video)) == 12
    # snapshot candidates every 0.5 s: t = 0, 0.5, 1.0; all three shown
    assert imageio.imread(strip).shape == (24, 3 * 32, 3)
    with pytest.raises(LifecycleError):
        writer.write(2.0, frame)
    with pytest.raises(ParameterError):
        VideoWriter(tmp_path / "empty", fps=10.0).finish()
