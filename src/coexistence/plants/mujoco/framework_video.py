"""Video of a framework run on the full body: the scene with the concentric safety areas around
the robot (thesis Fig. 4.4) drawn on the floor and the supervisor's state and active behaviors
written on every frame; when the robot has a head camera, its latest image as an inset in the
top-right corner (up to twice its size, clear of the robot in the middle) with the box of the
tracked (closest) detection in red.

:class:`FrameworkVideo` decides which control periods are frames (:func:`capture_rate`) and
records each frame's :class:`~.video_frame.FrameState` (the scene's poses, the CoM, the areas,
the text, the inset); the frames are rendered (:class:`~.video_frame.FrameRenderer`: camera,
rings of radius ``areas[i]`` (m) around the CoM's ground projection coloured inner to outer by
:data:`AREA_COLOURS`, text, inset) and streamed into the MP4
(:class:`~.video_writer.VideoWriter`) by a child process while the run goes on, or in this
process (``process=False``), ``render_process.py``; both write the same frames.
:meth:`FrameworkVideo.save` writes ``video.mp4`` and ``snapshots.png`` (:data:`SNAPSHOTS`
frames evenly spaced over the run, time-labelled).
"""

from __future__ import annotations

import math
import multiprocessing
import shutil
import tempfile
import weakref
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, require_positive
from coexistence.plants.mujoco.render import capture_rate, make_renderer
from coexistence.plants.mujoco.render_process import FrameSink, InProcessRendering, RenderProcess
from coexistence.plants.mujoco.simulation import FullBodySimulation
from coexistence.plants.mujoco.video_frame import (
    AREA_COLOURS,
    FrameState,
    Kinematics,
    camera_inset,
    ring_segments,
)
from coexistence.plants.mujoco.video_writer import SNAPSHOT_PERIOD, SNAPSHOTS

FloatArray = NDArray[np.float64]

__all__ = [
    "AREA_COLOURS",
    "SNAPSHOTS",
    "SNAPSHOT_PERIOD",
    "FrameworkVideo",
    "camera_inset",
    "ring_segments",
]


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


class FrameworkVideo:
    """Records a framework run (module docstring). Mutable; :meth:`close` frees the GL context
    or stops the render process.

    Args:
        robot: the robot (its model is rendered).
        fps: the requested frame rate (Hz). Frames are captured on control periods, every
            ceil(1 / (fps dt)) of them (:func:`~coexistence.plants.mujoco.render.capture_rate`:
            30 Hz on 10 ms periods captures at 25 Hz), and written at the rate captured
            (:attr:`fps` after construction), so the video plays in real time; width, height:
            frame size (pixels).
        ring_width: width of the area rings (m).
        process: render and encode in a child process (default), or in this one, in
            :meth:`capture` (always so in a daemonic process, such as a pool worker, which may
            not start children).
    """

    def __init__(
        self,
        robot: _Robot,
        *,
        fps: float = 25.0,
        width: int = 640,
        height: int = 480,
        ring_width: float = 0.012,
        process: bool = True,
    ) -> None:
        require_positive("fps (Hz)", fps)
        require_positive("ring_width (m)", ring_width)
        self.requested_fps = fps
        self.fps = capture_rate(fps, robot.dt)
        """The rate (Hz) frames are captured and written at."""
        model = robot.simulation.model
        self._dir = Path(tempfile.mkdtemp(prefix="coexistence_video_"))
        # removed also when a run that raised drops the video (or at exit, after the render
        # process is stopped: finalizers run newest first)
        self._remove_dir = weakref.finalize(self, shutil.rmtree, self._dir, ignore_errors=True)
        process = process and not multiprocessing.current_process().daemon
        sink = RenderProcess if process else InProcessRendering
        if process:
            # fail here, as in-process rendering does, when no GL back end works (the child
            # would report it only once the run is under way)
            make_renderer(model, width=16, height=16).close()
        self._sink: FrameSink | None = sink(
            model, self._dir, fps=self.fps, width=width, height=height, ring_width=ring_width
        )
        self._frames = 0
        self._next = -math.inf

    @property
    def frame_count(self) -> int:
        """Frames captured so far (each is written to the video)."""
        return self._frames

    def capture(self, robot: _Robot, t: float, state_text: str, areas: tuple[float, ...]) -> bool:
        """Capture a frame at loop time ``t`` (s) if one is due at :attr:`fps`: the scene, the
        rings of ``areas`` (radii, m, inner to outer) around the robot, ``state_text`` written
        at the bottom. Returns True if captured."""
        if t + 1e-9 < self._next:
            return False
        sink = self._sink
        if sink is None:
            raise ParameterError("the video was saved or closed: no more captures")
        self._next = t + 1.0 / self.fps
        view = robot.camera_view_now
        sink.submit(
            FrameState(
                time=t,
                kinematics=Kinematics.of(robot.simulation.data),
                com=np.array(robot.world_com, dtype=float),
                areas=tuple(float(a) for a in areas),
                text=state_text,
                inset=None if view is None else view.frame.rgb,
                box=view.detections[0].bbox if view is not None and view.detections else None,
            )
        )
        self._frames += 1
        return True

    def save(self, folder: Path) -> list[Path]:
        """Write ``video.mp4`` and ``snapshots.png`` into ``folder``; returns their paths.
        Ends the recording (no capture after it); waits for the render process to finish."""
        if not self._frames:
            raise ParameterError("no frames captured: call capture() at least once")
        sink = self._sink
        if sink is None:
            raise ParameterError("the video was saved or closed already")
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        written = sink.finish()
        paths = []
        for path in written:
            target = folder / path.name
            shutil.move(str(path), target)
            paths.append(target)
        self.close()
        return paths

    def close(self) -> None:
        """Free the GL context or stop the render process, and remove the temporary files."""
        if self._sink is not None:
            self._sink.close()
            self._sink = None
        self._remove_dir()
