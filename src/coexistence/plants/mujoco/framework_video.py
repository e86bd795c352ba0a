"""Video of a framework run on the full body: the scene with the concentric safety areas around
the robot (thesis Fig. 4.4) drawn on the floor and the supervisor's state and active behaviors
written on every frame.

:class:`FrameworkVideo` renders from a free camera that follows the robot's CoM (world) and
backs off to keep the largest area in view; the areas are rings of capsules (visual only: MuJoCo
user geoms added to the rendered scene, not to the model) of radius ``areas[i]`` (m) around the
CoM's ground projection, coloured inner to outer by :data:`AREA_COLOURS` (d_stop red, then
d_evasion / d_footstep orange and yellow, d_track green). Frames are streamed into the MP4 as
they are rendered (a long run does not hold them in memory); every :data:`SNAPSHOT_PERIOD` one
is kept, at half size, for the snapshot strip. :meth:`FrameworkVideo.save` writes
``video.mp4`` and ``snapshots.png`` (:data:`SNAPSHOTS` frames evenly spaced over the run,
time-labelled). When the robot has a head camera its latest image is drawn as an inset in the
top-right corner (twice its size), with the box of the tracked (closest) detection in red.
"""

from __future__ import annotations

import math
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol

import imageio.v2 as imageio
import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, require_positive
from coexistence.plants.mujoco.render import capture_rate, label, make_renderer
from coexistence.plants.mujoco.simulation import FullBodySimulation

FloatArray = NDArray[np.float64]

AREA_COLOURS = (
    (0.85, 0.1, 0.1, 0.9),
    (0.95, 0.55, 0.1, 0.9),
    (0.95, 0.85, 0.1, 0.9),
    (0.2, 0.7, 0.3, 0.9),
)
"""RGBA of the safety-area rings, inner to outer (the last repeats for more areas)."""

RING_SEGMENTS = 64
"""Capsules per ring."""

SNAPSHOTS = 6
SNAPSHOT_PERIOD = 0.5
"""Simulated time (s) between the frames kept as snapshot candidates."""


class _Robot(Protocol):
    """What the video needs of the robot (:class:`~.framework_robot.FullBodyRobot`)."""

    @property
    def simulation(self) -> FullBodySimulation: ...

    @property
    def world_com(self) -> FloatArray: ...

    @property
    def dt(self) -> float:
        """The control period (s): :meth:`FrameworkVideo.capture` is called once per period."""
        ...

    @property
    def camera_view_now(self) -> _View | None: ...


class _View(Protocol):
    @property
    def frame(self) -> _Frame: ...

    @property
    def detections(self) -> Sequence[_Detection]: ...


class _Frame(Protocol):
    @property
    def rgb(self) -> NDArray[np.uint8]: ...


class _Detection(Protocol):
    @property
    def bbox(self) -> tuple[int, int, int, int]: ...


def ring_segments(centre: FloatArray, radius: float, n: int = RING_SEGMENTS) -> FloatArray:
    """End points (n, 2, 3) (m, world) of the ``n`` chords of a floor circle of ``radius`` (m)
    around ``centre`` (2,), lifted 2 mm above the floor."""
    angles = np.linspace(0.0, 2.0 * math.pi, n + 1)
    points = np.column_stack(
        [centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles),
         np.full(n + 1, 0.002)]
    )  # fmt: skip
    return np.stack([points[:-1], points[1:]], axis=1)


def camera_inset(
    frame: NDArray[np.uint8],
    image: NDArray[np.uint8],
    box: tuple[int, int, int, int] | None,
    *,
    scale: int = 2,
    margin: int = 8,
) -> NDArray[np.uint8]:
    """``frame`` (H, W, 3) with ``image`` (h, w, 3) enlarged ``scale`` times (nearest pixel) in
    its top-right corner, a white border, and ``box`` (u0, v0, u1, v1) (px of ``image``) drawn
    in red; the image is shrunk to fit if needed."""
    big = np.repeat(np.repeat(np.asarray(image, dtype=np.uint8), scale, axis=0), scale, axis=1)
    big = big.copy()
    if box is not None:
        u0, v0, u1, v1 = (scale * int(b) for b in box)
        u1, v1 = min(u1, big.shape[1]) - 1, min(v1, big.shape[0]) - 1
        red = np.array([230, 30, 30], dtype=np.uint8)
        for w in range(2):
            big[v0 + w, u0 : u1 + 1] = red
            big[max(v1 - w, 0), u0 : u1 + 1] = red
            big[v0 : v1 + 1, u0 + w] = red
            big[v0 : v1 + 1, max(u1 - w, 0)] = red
    h = min(big.shape[0], frame.shape[0] - 2 * margin)
    w = min(big.shape[1], frame.shape[1] - 2 * margin)
    out = frame.copy()
    x0 = frame.shape[1] - margin - w
    out[margin - 2 : margin + h + 2, x0 - 2 : x0 + w + 2] = 255
    out[margin : margin + h, x0 : x0 + w] = big[:h, :w]
    return out


class FrameworkVideo:
    """Records a framework run (module docstring). Mutable; :meth:`close` frees the GL context.

    Args:
        robot: the robot (its model is rendered).
        fps: the requested frame rate (Hz). Frames are captured on control periods, every
            ceil(1 / (fps dt)) of them (:func:`~coexistence.plants.mujoco.render.capture_rate`:
            30 Hz on 10 ms periods captures at 25 Hz), and written at the rate captured
            (:attr:`fps` after construction), so the video plays in real time; width, height:
            frame size (pixels).
        ring_width: width of the area rings (m).
    """

    def __init__(
        self,
        robot: _Robot,
        *,
        fps: float = 25.0,
        width: int = 640,
        height: int = 480,
        ring_width: float = 0.012,
    ) -> None:
        require_positive("fps (Hz)", fps)
        require_positive("ring_width (m)", ring_width)
        self.requested_fps = fps
        self.fps = capture_rate(fps, robot.dt)
        """The rate (Hz) frames are captured and written at."""
        self.ring_width = ring_width
        # no multisampling, shadows or reflections in the video: with software rendering
        # (llvmpipe) they cost 5.6x per frame (640 x 480: 270 -> 48 ms measured on the loaded
        # 2-core machine), which made rendering most of ``make demo``
        quality = robot.simulation.model.vis.quality
        samples, quality.offsamples = quality.offsamples, 0
        try:
            renderer = make_renderer(robot.simulation.model, width=width, height=height)
        finally:
            quality.offsamples = samples
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        self._renderer: mujoco.Renderer | None = renderer
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self._camera.azimuth = -60.0
        self._camera.elevation = -40.0
        self._dir = Path(tempfile.mkdtemp(prefix="coexistence_video_"))
        self._writer = imageio.get_writer(
            self._dir / "video.mp4", fps=self.fps, codec="libx264", quality=7, macro_block_size=8
        )
        self._frames = 0
        self._next = -math.inf
        self._next_snapshot = -math.inf
        self._snapshots: list[tuple[float, NDArray[np.uint8]]] = []

    @property
    def frame_count(self) -> int:
        """Frames written to the video so far."""
        return self._frames

    def capture(self, robot: _Robot, t: float, state_text: str, areas: tuple[float, ...]) -> bool:
        """Render a frame at loop time ``t`` (s) if one is due at ``fps``: the scene, the rings
        of ``areas`` (radii, m, inner to outer) around the robot, ``state_text`` written at the
        bottom. Returns True if rendered."""
        if t + 1e-9 < self._next:
            return False
        self._next = t + 1.0 / self.fps
        com = robot.world_com
        reach = max((*areas, 0.5))
        self._camera.lookat[:] = [com[0], com[1], 0.5 * com[2]]
        self._camera.distance = 1.7 * reach + 0.6
        r = self._renderer
        if r is None:
            raise ParameterError("the video was saved or closed: no more captures")
        r.update_scene(robot.simulation.data, camera=self._camera)
        self._draw_rings(r.scene, com[:2], areas)
        frame = label(r.render(), state_text, corner="bottom")
        view = robot.camera_view_now
        if view is not None:
            frame = camera_inset(frame, view.frame.rgb, view.detections[0].bbox
                                 if view.detections else None)  # fmt: skip
        self._writer.append_data(frame)
        self._frames += 1
        if t + 1e-9 >= self._next_snapshot:
            self._snapshots.append((t, frame[::2, ::2].copy()))
            self._next_snapshot = t + SNAPSHOT_PERIOD
        return True

    def _draw_rings(
        self, scene: mujoco.MjvScene, centre: FloatArray, areas: tuple[float, ...]
    ) -> None:
        identity = np.eye(3).ravel()
        for i, radius in enumerate(areas):
            if not radius > 0.0:
                continue
            rgba = np.array(AREA_COLOURS[min(i, len(AREA_COLOURS) - 1)], dtype=np.float32)
            for a, b in ring_segments(centre, radius):
                if scene.ngeom >= scene.maxgeom:
                    return
                geom = scene.geoms[scene.ngeom]
                mujoco.mjv_initGeom(
                    geom, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), identity, rgba
                )
                mujoco.mjv_connector(
                    geom, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.5 * self.ring_width, a, b
                )
                scene.ngeom += 1

    def save(self, folder: Path) -> list[Path]:
        """Write ``video.mp4`` and ``snapshots.png`` into ``folder``; returns their paths.
        Ends the recording (no capture after it)."""
        if not self._frames:
            raise ParameterError("no frames captured: call capture() at least once")
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        self._writer.close()
        video = folder / "video.mp4"
        shutil.move(str(self._dir / "video.mp4"), video)
        n = min(SNAPSHOTS, len(self._snapshots))
        idx = np.linspace(0, len(self._snapshots) - 1, n).round().astype(int)
        frames = [self._snapshots[i] for i in idx]
        strip = np.concatenate([label(f, f"t = {t:.1f} s") for t, f in frames], axis=1)
        snapshots = folder / "snapshots.png"
        imageio.imwrite(snapshots, strip)
        self.close()
        return [video, snapshots]

    def close(self) -> None:
        """Free the GL context and the temporary files."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        try:
            self._writer.close()
        except Exception:  # already closed by save()
            pass
        shutil.rmtree(self._dir, ignore_errors=True)
