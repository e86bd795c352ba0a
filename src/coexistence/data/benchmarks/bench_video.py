"""Framework video cost per frame (``make demo``'s 640 x 480 video of ``framework_demo``, issue
17): the frame states of the first seconds of the demo, rendered

- as before issue 17's fix: the area rings as translucent capsules (64 per ring, every ring),
  skybox and haze on (the same renderer otherwise: no multisampling, shadows or reflections);
- by :class:`~coexistence.plants.mujoco.video_frame.FrameRenderer` (opaque flat boxes, a ring
  as large as an inner one drawn once, no skybox or haze), with the text and the head-camera
  inset;

(wall time per frame, and CPU time per frame of this process with llvmpipe's threads), then
encoded (:class:`~coexistence.plants.mujoco.video_writer.VideoWriter`: this process's time per
frame and the ffmpeg child's CPU time per frame), the cost of capturing a state in the
simulation's process (:meth:`Kinematics.of`), and the render process end to end (frames per
second of wall time from the first submit to the written files). Median, p99 and max in ms,
the old / new ratios; wall times grow with the machine's load (printed before and after).
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

from coexistence.plants.mujoco.render_process import RenderProcess
from coexistence.plants.mujoco.video_frame import (
    AREA_COLOURS,
    CAMERA_AZIMUTH,
    CAMERA_ELEVATION,
    FrameRenderer,
    FrameState,
    Kinematics,
    ring_segments,
)
from coexistence.plants.mujoco.video_writer import VideoWriter
from coexistence.sim.build import build_run
from coexistence.sim.scenario import SCENARIO_DIR, Scenario, load_scenario_file, robot_of
from timing import print_results  # benchmarks/ is on sys.path

WIDTH, HEIGHT = 640, 480


def _states(scenario: Scenario, count: int) -> tuple[mujoco.MjModel, list[FrameState]]:
    """The demo's model and the frame states of its first ``count`` frames (every 4th tick)."""
    setup = build_run(scenario, robot_of(scenario), video=False)
    full = setup.full
    assert full is not None
    states = []
    for k in range(4 * count):
        t = k * scenario.scenario.control_period
        setup.loop.tick(t)
        if k % 4 == 0:
            view = full.camera_view_now
            states.append(
                FrameState(
                    t, Kinematics.of(full.simulation.data), full.world_com.copy(), setup.areas,
                    "idle: visual_tracking", None if view is None else view.frame.rgb,
                    view.detections[0].bbox if view is not None and view.detections else None,
                )
            )  # fmt: skip
    return full.simulation.model, states


def _old_render(model: mujoco.MjModel, states: list[FrameState]) -> np.ndarray:
    """Per-frame wall times (s) of the rendering before issue 17 (module docstring)."""
    quality = model.vis.quality
    samples, quality.offsamples = quality.offsamples, 0
    renderer = mujoco.Renderer(model, height=HEIGHT, width=WIDTH)
    quality.offsamples = samples
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.azimuth, camera.elevation = CAMERA_AZIMUTH, CAMERA_ELEVATION
    data = mujoco.MjData(model)
    identity = np.eye(3).ravel()
    times = np.empty(len(states))
    for i, state in enumerate(states):
        started = time.perf_counter()
        state.kinematics.restore(data)
        camera.lookat[:] = [state.com[0], state.com[1], 0.5 * state.com[2]]
        camera.distance = 1.7 * max((*state.areas, 0.5)) + 0.6
        renderer.update_scene(data, camera=camera)
        scene = renderer.scene
        for j, radius in enumerate(state.areas):
            rgba = np.array((*AREA_COLOURS[min(j, 3)][:3], 0.9), dtype=np.float32)
            for a, b in ring_segments(state.com[:2], radius, 64):
                geom = scene.geoms[scene.ngeom]
                mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3),
                                    np.zeros(3), identity, rgba)  # fmt: skip
                mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.006, a, b)
                scene.ngeom += 1
        renderer.render()
        times[i] = time.perf_counter() - started
    renderer.close()
    return times


def _stats(prefix: str, seconds: np.ndarray) -> dict[str, float]:
    ms = 1e3 * seconds
    return {
        f"{prefix}_median_ms": float(np.median(ms)),
        f"{prefix}_p99_ms": float(np.percentile(ms, 99)),
        f"{prefix}_max_ms": float(ms.max()),
    }


def run_benchmark(frames: int = 100) -> dict[str, float]:
    """The figures of the module docstring over ``frames`` frames."""
    results = {"load_average_before": os.getloadavg()[0]}
    model, states = _states(load_scenario_file(SCENARIO_DIR / "framework_demo.toml"), frames)
    cpu = time.process_time()
    old = _old_render(model, states)
    results["render_before_issue17_cpu_per_frame_ms"] = 1e3 * (time.process_time() - cpu) / frames
    renderer = FrameRenderer(model, width=WIDTH, height=HEIGHT)
    rendered, new = [], np.empty(len(states))
    cpu = time.process_time()
    for i, state in enumerate(states):
        started = time.perf_counter()
        rendered.append(renderer.render(state))
        new[i] = time.perf_counter() - started
    results["render_cpu_per_frame_ms"] = 1e3 * (time.process_time() - cpu) / frames
    renderer.close()
    results |= _stats("render_before_issue17", old) | _stats("render", new)
    results["render_ratio_old_over_new"] = float(np.median(old) / np.median(new))
    results["render_cpu_ratio_old_over_new"] = (
        results["render_before_issue17_cpu_per_frame_ms"] / results["render_cpu_per_frame_ms"]
    )
    with tempfile.TemporaryDirectory() as folder:
        children = resource.getrusage(resource.RUSAGE_CHILDREN)
        writer = VideoWriter(Path(folder), fps=25.0)
        write = np.empty(len(rendered))
        for i, (state, frame) in enumerate(zip(states, rendered, strict=True)):
            started = time.perf_counter()
            writer.write(state.time, frame)
            write[i] = time.perf_counter() - started
        writer.finish()
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        ffmpeg = (after.ru_utime + after.ru_stime) - (children.ru_utime + children.ru_stime)
    results |= _stats("encode_write", write)
    results["encode_ffmpeg_cpu_per_frame_ms"] = 1e3 * ffmpeg / len(rendered)
    data = mujoco.MjData(model)
    capture = np.empty(len(states))
    for i in range(len(states)):
        started = time.perf_counter()
        Kinematics.of(data)
        capture[i] = time.perf_counter() - started
    results |= _stats("capture_state", capture)
    with tempfile.TemporaryDirectory() as folder:
        started = time.perf_counter()
        sink = RenderProcess(model, Path(folder), fps=25.0, width=WIDTH, height=HEIGHT,
                             ring_width=0.012)  # fmt: skip
        for state in states:
            sink.submit(state)
        sink.finish()
        results["render_process_frames_per_s"] = len(states) / (time.perf_counter() - started)
    results["load_average_after"] = os.getloadavg()[0]
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=100, help="frames timed per case")
    parser.add_argument("--json", action="store_true", help="print a JSON object")
    args = parser.parse_args()
    print_results(run_benchmark(args.frames), as_json=args.json)


if __name__ == "__main__":
    main()
