"""The framework video's files: frames streamed into ``video.mp4`` (H.264, imageio-ffmpeg) as
they arrive, so a long run does not hold them in memory, and ``snapshots.png``.

The encoder runs x264's ``veryfast`` preset (:data:`X264_PRESET`): on the framework demo's
640 x 480 frames it costs 3.9 ms of CPU per frame instead of 5.6 ms with the default
``medium``, and the file is smaller (83 vs 96 kB for 200 frames) at the same fidelity (mean
absolute error of the decoded frames 1.52 vs 1.45 of 255).

Every :data:`SNAPSHOT_PERIOD` (s, frame time) a frame is kept at half size as a snapshot
candidate; the strip shows :data:`SNAPSHOTS` of them evenly spaced over the run, each labelled
with its time.
"""

from __future__ import annotations

import math
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
from numpy.typing import NDArray

from coexistence.errors import LifecycleError, ParameterError, require_positive
from coexistence.plants.mujoco.render import label

VIDEO = "video.mp4"
SNAPSHOT_STRIP = "snapshots.png"

X264_PRESET = "veryfast"
"""x264's speed preset (module docstring)."""

SNAPSHOTS = 6
SNAPSHOT_PERIOD = 0.5
"""Simulated time (s) between the frames kept as snapshot candidates."""


class VideoWriter:
    """Writes frames at ``fps`` (Hz) into ``folder / video.mp4``; :meth:`finish` closes it and
    writes ``folder / snapshots.png``. Mutable.

    Args:
        folder: output folder (created).
        fps: the rate (Hz) the MP4 is written at: the rate the frames were captured at, so it
            plays in real time.
    """

    def __init__(self, folder: Path, *, fps: float) -> None:
        require_positive("fps (Hz)", fps)
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.fps = fps
        self._writer = imageio.get_writer(
            self.folder / VIDEO, fps=fps, codec="libx264", quality=7, macro_block_size=8,
            ffmpeg_params=["-preset", X264_PRESET],
        )  # fmt: skip
        self._open = True
        self._frames = 0
        self._next_snapshot = -math.inf
        self._snapshots: list[tuple[float, NDArray[np.uint8]]] = []

    @property
    def frame_count(self) -> int:
        """Frames written so far."""
        return self._frames

    def write(self, t: float, frame: NDArray[np.uint8]) -> None:
        """Append ``frame`` (H, W, 3) uint8 RGB of time ``t`` (s)."""
        if not self._open:
            raise LifecycleError("VideoWriter.write() called after finish() or close()")
        self._writer.append_data(frame)
        self._frames += 1
        if t + 1e-9 >= self._next_snapshot:
            self._snapshots.append((t, frame[::2, ::2].copy()))
            self._next_snapshot = t + SNAPSHOT_PERIOD

    def finish(self) -> tuple[Path, Path]:
        """Close the MP4, write the snapshot strip; returns (video, snapshots) paths."""
        if not self._frames:
            raise ParameterError("no frames written: the video needs at least one")
        self.close()
        n = min(SNAPSHOTS, len(self._snapshots))
        idx = np.linspace(0, len(self._snapshots) - 1, n).round().astype(int)
        frames = [self._snapshots[i] for i in idx]
        strip = np.concatenate([label(f, f"t = {t:.1f} s") for t, f in frames], axis=1)
        snapshots = self.folder / SNAPSHOT_STRIP
        imageio.imwrite(snapshots, strip)
        return self.folder / VIDEO, snapshots

    def close(self) -> None:
        """Close the MP4 (idempotent); the files stay."""
        if self._open:
            self._open = False
            self._writer.close()
