"""Where the framework video's frames are rendered and encoded: in this process
(:class:`InProcessRendering`) or in a child process (:class:`RenderProcess`) while the
simulation runs on, so a run with video takes about max(simulation, rendering) of wall time on
two cores instead of their sum.

Both take :class:`~.video_frame.FrameState` values in capture order (:meth:`submit`) and write
``video.mp4`` and ``snapshots.png`` into their folder (:meth:`finish`) with the same
:class:`~.video_frame.FrameRenderer` and :class:`~.video_writer.VideoWriter`, so they write the
same frames. The child is started with ``spawn`` (a forked copy of a process that holds GL
contexts, such as the head camera's, is not safe), loads a copy of the model from an MJB file
(not from its start arguments: ``spawn`` writes those before it lets go of the child's end of
the pipe, so a child that died while starting would block the 2 MB write for ever), and reads
the states from a bounded queue (:data:`QUEUE_FRAMES`): when it falls that far behind, the
simulation waits. A failure in the child is raised in this process at the next :meth:`submit`
or at :meth:`finish` (:class:`RenderingUnavailable` as such, anything else as
:class:`RenderProcessError` with the child's traceback).
"""

from __future__ import annotations

import multiprocessing
import os
import queue
import tempfile
import traceback
import weakref
from multiprocessing.connection import Connection
from pathlib import Path
from typing import NoReturn, Protocol

import mujoco

from coexistence.errors import CoexistenceError, LifecycleError
from coexistence.plants.mujoco.render import RenderingUnavailable
from coexistence.plants.mujoco.video_frame import FrameRenderer, FrameState
from coexistence.plants.mujoco.video_writer import VideoWriter

QUEUE_FRAMES = 500
"""States waiting for the child at most (20 s of video at 25 fps; about 70 kB each with the
head camera's 160 x 120 inset): the child renders at its own pace while the simulation's cost
per tick varies (standing is cheaper than walking), and the memory stays bounded."""

POLL_PERIOD = 0.5
"""How often (s) a blocked :meth:`RenderProcess.submit` or :meth:`RenderProcess.finish`
checks that the child still runs."""


class RenderProcessError(CoexistenceError, RuntimeError):
    """The render process failed or ended early; the message holds the child's traceback."""


class FrameSink(Protocol):
    """Takes the frame states of a run and writes its video files."""

    def submit(self, state: FrameState) -> None:
        """Render and write ``state`` (now or later)."""
        ...

    def finish(self) -> tuple[Path, Path]:
        """Write the remaining frames; returns the (video, snapshots) paths."""
        ...

    def close(self) -> None:
        """Free the resources (idempotent); after :meth:`finish` the files stay."""
        ...


class InProcessRendering:
    """Renders each state when submitted, in this process.

    Args:
        model: the scene model; folder: where the files go; fps: the rate (Hz) the MP4 is
            written at; width, height: frame size (px); ring_width: area ring width (m).
    """

    def __init__(
        self, model: mujoco.MjModel, folder: Path, *, fps: float, width: int, height: int,
        ring_width: float,
    ) -> None:  # fmt: skip
        self._renderer = FrameRenderer(model, width=width, height=height, ring_width=ring_width)
        self._writer = VideoWriter(folder, fps=fps)

    def submit(self, state: FrameState) -> None:
        self._writer.write(state.time, self._renderer.render(state))

    def finish(self) -> tuple[Path, Path]:
        self._renderer.close()
        return self._writer.finish()

    def close(self) -> None:
        self._renderer.close()
        self._writer.close()


class RenderProcess:
    """Renders and writes the states in a child process (module docstring). Same arguments as
    :class:`InProcessRendering`, plus ``queue_frames``, the most states waiting."""

    def __init__(
        self, model: mujoco.MjModel, folder: Path, *, fps: float, width: int, height: int,
        ring_width: float, queue_frames: int = QUEUE_FRAMES,
    ) -> None:  # fmt: skip
        context = multiprocessing.get_context("spawn")
        handle, name = tempfile.mkstemp(prefix="coexistence_video_", suffix=".mjb")
        os.close(handle)
        self._model_file = Path(name)
        mujoco.mj_saveModel(model, str(self._model_file), None)
        self._queue: multiprocessing.Queue[FrameState | None] = context.Queue(queue_frames)
        receive, send = context.Pipe(duplex=False)
        self._process = context.Process(
            target=_serve,
            args=(
                self._model_file,
                Path(folder),
                fps,
                width,
                height,
                ring_width,
                self._queue,
                send,
            ),
            name="coexistence-video",
            daemon=True,  # ends with this process if the run is aborted
        )
        self._process.start()
        send.close()  # the child's end
        self._results = receive
        self._done: tuple[Path, Path] | None = None
        self._closed = False
        # a run that raised never calls close(): the child is stopped when this is collected
        self._stop = weakref.finalize(
            self, _stop, self._process, self._queue, self._results, self._model_file
        )

    def submit(self, state: FrameState) -> None:
        self._put(state)

    def finish(self) -> tuple[Path, Path]:
        if self._done is not None:
            return self._done
        self._put(None)
        while not self._results.poll(POLL_PERIOD):
            self._check_alive()
        self._done = self._report()
        self._process.join()
        self.close()
        return self._done

    def close(self) -> None:
        """Stop the child if it still runs (the files it wrote stay)."""
        self._closed = True
        self._stop()

    def _put(self, state: FrameState | None) -> None:
        if self._closed:
            raise LifecycleError("RenderProcess used after finish() or close()")
        if self._results.poll():  # the child reports only when it stops: here, a failure
            self._report()
        while True:
            try:
                self._queue.put(state, timeout=POLL_PERIOD)
                return
            except queue.Full:
                self._check_alive()

    def _check_alive(self) -> None:
        if self._process.is_alive():
            return
        if self._results.poll():
            self._report()  # raises the child's error
        self._no_report()

    def _report(self) -> tuple[Path, Path]:
        """The child's report: the paths it wrote; raises its failure."""
        try:
            message = self._results.recv()
        except EOFError:  # the child ended without a word
            self._no_report()
        return _paths(message)

    def _no_report(self) -> NoReturn:
        self._process.join(POLL_PERIOD)
        raise RenderProcessError(
            f"the render process ended (exit code {self._process.exitcode}) without a report"
        )


def _stop(
    process: multiprocessing.process.BaseProcess,
    states: multiprocessing.Queue[FrameState | None],
    results: Connection,
    model_file: Path,
) -> None:
    """Stop ``process`` if it still runs and free the channels and the model file."""
    if process.is_alive():
        process.terminate()
    process.join()
    states.close()
    states.cancel_join_thread()  # states not yet sent are dropped
    results.close()
    model_file.unlink(missing_ok=True)


def _paths(message: tuple[str, str, str]) -> tuple[Path, Path]:
    """The paths of the child's ``done`` report; raises its error report."""
    kind, first, second = message
    if kind == "done":
        return Path(first), Path(second)
    if kind == "unavailable":
        raise RenderingUnavailable(first)
    raise RenderProcessError(f"the render process failed:\n{first}")


def _serve(
    model_file: Path,
    folder: Path,
    fps: float,
    width: int,
    height: int,
    ring_width: float,
    states: multiprocessing.Queue[FrameState | None],
    results: Connection,
) -> None:
    """The child: render and write the states until ``None``, then report once on
    ``results``: ("done", video, snapshots), ("unavailable", message) or ("error",
    traceback)."""
    try:
        model = mujoco.MjModel.from_binary_path(str(model_file))
        sink = InProcessRendering(model, folder, fps=fps, width=width, height=height,
                                  ring_width=ring_width)  # fmt: skip
        try:
            while (state := states.get()) is not None:
                sink.submit(state)
            video, snapshots = sink.finish()
        finally:
            sink.close()
        results.send(("done", str(video), str(snapshots)))
    except KeyboardInterrupt:  # Ctrl-C reaches the whole process group; the parent reports
        pass
    except RenderingUnavailable as error:
        results.send(("unavailable", str(error), ""))
    except BaseException:  # every failure goes back to the parent
        results.send(("error", traceback.format_exc(), ""))
    finally:
        results.close()
