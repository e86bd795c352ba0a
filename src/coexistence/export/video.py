"""The run's video (``video.mp4``, ``coexistence run --video``) as time-stamped JPEG frames.

The video of a full-body run is the scene with the safety areas, the state and, when the robot
has a head camera, the camera's image as an inset (``plants/mujoco/framework_video.py``). The run
does not record the frame times; they are the video writer's rule replayed over the run's ticks
``t``: a frame at a tick once ``1 / fps`` has passed since the last frame (the first at
``t[0]``). When that rule does not give the video's frame count, the times are unknown and the
video is left out (None).
"""

from __future__ import annotations

import io
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from coexistence.export.run_data import RunData

VIDEO = "video.mp4"
JPEG_QUALITY = 85


@dataclass(frozen=True)
class Video:
    """``path`` with the time (s) of each of its frames, ``times`` (m,), and its ``fps`` (Hz)."""

    path: Path
    times: NDArray[np.float64]
    fps: float

    def jpeg_frames(self) -> Iterator[tuple[float, bytes]]:
        """(time s, JPEG bytes) of each frame, in order."""
        import imageio.v2 as imageio
        from PIL import Image

        reader: Any = imageio.get_reader(self.path, "ffmpeg")  # the ffmpeg plugin's reader
        try:
            for t, frame in zip(self.times, reader, strict=False):
                buffer = io.BytesIO()
                Image.fromarray(np.asarray(frame)).save(buffer, format="JPEG", quality=JPEG_QUALITY)
                yield float(t), buffer.getvalue()
        finally:
            reader.close()


def capture_times(t: NDArray[np.float64], fps: float) -> NDArray[np.float64]:
    """The ticks of ``t`` (s) at which a writer at ``fps`` (Hz) renders: the first, then each
    tick at least ``1 / fps`` after the last rendered one (1 ns tolerance)."""
    times = []
    due = -np.inf
    for tick in t:
        if tick + 1e-9 >= due:
            times.append(float(tick))
            due = tick + 1.0 / fps
    return np.array(times)


def run_video(run: RunData) -> Video | None:
    """The video of ``run`` with its frame times, None without one (or with unknown times)."""
    path = run.run_dir / VIDEO
    if not path.is_file():
        return None
    import imageio.v2 as imageio

    reader: Any = imageio.get_reader(path, "ffmpeg")  # the ffmpeg plugin's reader
    try:
        fps = float(reader.get_meta_data().get("fps", 0.0))
        count = int(reader.count_frames())
    finally:
        reader.close()
    if fps <= 0.0:
        return None
    times = capture_times(run.t, fps)
    return Video(path, times, fps) if times.shape[0] == count else None
