"""Offscreen rendering of a full-body run: an MP4 (imageio-ffmpeg) and a PNG strip of
snapshots, from the scene's ``tracking`` camera (follows the robot's CoM) or any camera.

The OpenGL back end is chosen by the ``MUJOCO_GL`` environment variable: ``egl`` (Mesa
llvmpipe on the CPU here) or ``osmesa``; unset, ``egl`` is tried then ``osmesa``. MuJoCo binds
its back end when it is first imported, so :func:`make_renderer` selects the context class
explicitly (it works whatever was imported first). :class:`RenderingUnavailable` says what to
install when no back end works.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import imageio.v2 as imageio
import mujoco
import numpy as np
from mujoco.rendering.classic import gl_context
from numpy.typing import NDArray

from coexistence.errors import CoexistenceError, ParameterError, require_positive

SUPPORTED_BACKENDS = ("egl", "osmesa")


class RenderingUnavailable(CoexistenceError, RuntimeError):
    """No offscreen OpenGL context could be created."""


def capture_rate(fps: float, tick: float) -> float:
    """The rate (Hz) at which a recorder asked for ``fps`` (Hz) captures when it is called every
    ``tick`` (s) and renders the first call at least ``1 / fps`` after its last frame: one frame
    every ceil(1 / (fps tick)) ticks (30 fps on a 10 ms tick captures at 25 Hz). A video is
    written at this rate, so it plays in real time (issue 14: captured at 25 Hz, written at 30
    fps, videos played 1.2x fast)."""
    require_positive("fps (Hz)", fps)
    require_positive("tick (s)", tick)
    ticks = max(1, math.ceil(1.0 / (fps * tick) - 1e-6))
    return 1.0 / (ticks * tick)


def make_renderer(
    model: mujoco.MjModel, *, width: int = 640, height: int = 480, multisample: bool = True
) -> mujoco.Renderer:
    """A :class:`mujoco.Renderer` on the ``MUJOCO_GL`` back end (egl then osmesa if unset);
    raises :class:`RenderingUnavailable` with the fix if none works. ``multisample = False``
    builds its offscreen buffer without multisampling (``model.vis.quality.offsamples`` 0
    while it is made; the model is left as it was): software rendering costs much less."""
    if not multisample:
        quality = model.vis.quality
        samples, quality.offsamples = quality.offsamples, 0
        try:
            return make_renderer(model, width=width, height=height)
        finally:
            quality.offsamples = samples
    backend = os.environ.get("MUJOCO_GL", "").lower().strip()
    if backend and backend not in SUPPORTED_BACKENDS:
        raise RenderingUnavailable(
            f"MUJOCO_GL={backend!r}; offscreen rendering needs one of {SUPPORTED_BACKENDS}"
        )
    errors = []
    for name in (backend,) if backend else SUPPORTED_BACKENDS:
        try:
            if name == "egl":
                from mujoco.egl import GLContext
            else:
                from mujoco.osmesa import GLContext
            # MuJoCo picked its context class from MUJOCO_GL at import; select it explicitly.
            gl_context.GLContext = GLContext
            return mujoco.Renderer(model, height=height, width=width)
        except Exception as error:  # the GL back ends raise several unrelated types
            errors.append(f"{name}: {error}")
    raise RenderingUnavailable(
        f"cannot create an offscreen OpenGL context ({'; '.join(errors)}); set MUJOCO_GL=egl "
        "or MUJOCO_GL=osmesa and install the Debian packages libegl1 / libosmesa6 "
        "(scripts/install_system_deps.sh)"
    )


class VideoRecorder:
    """Renders frames of ``data`` at ``fps`` into memory; :meth:`save_mp4` and
    :meth:`save_strip` write them. The MP4 is written at the rate the frames were captured
    (:attr:`written_fps`), which is below ``fps`` when the calls of :meth:`capture` do not come
    every 1 / ``fps`` s (:func:`capture_rate`).

    Args:
        model: the scene model; camera: camera name (default ``tracking``).
        width, height: frame size (pixels); fps: the requested frame rate (Hz).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        *,
        camera: str = "tracking",
        width: int = 640,
        height: int = 480,
        fps: float = 25.0,
    ) -> None:
        require_positive("fps (Hz)", fps)
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera) < 0:
            cams = [model.camera(i).name for i in range(model.ncam)]
            raise ParameterError(f"unknown camera {camera!r}; cameras: {cams}")
        self.camera = camera
        self.fps = fps
        self._renderer = make_renderer(model, width=width, height=height)
        self._frames: list[NDArray[np.uint8]] = []
        self._times: list[float] = []
        self._next = 0.0

    @property
    def frames(self) -> Sequence[NDArray[np.uint8]]:
        """The frames so far, each (height, width, 3) RGB."""
        return self._frames

    def capture(self, data: mujoco.MjData, *, force: bool = False) -> bool:
        """Render a frame if one is due at ``data.time`` (or ``force``); True if rendered."""
        if not force and data.time + 1e-9 < self._next:
            return False
        self._renderer.update_scene(data, camera=self.camera)
        self._frames.append(self._renderer.render().copy())
        self._times.append(float(data.time))
        self._next = float(data.time) + 1.0 / self.fps
        return True

    @property
    def written_fps(self) -> float:
        """The rate (Hz) the MP4 is written at: the frames' mean capture rate, (n - 1) / (t_n -
        t_1) over their simulated times (``fps`` with fewer than two frames)."""
        if len(self._times) < 2 or not self._times[-1] > self._times[0]:
            return self.fps
        return round((len(self._times) - 1) / (self._times[-1] - self._times[0]), 6)

    def save_mp4(self, path: Path) -> Path:
        """Write the frames as an H.264 MP4 at :attr:`written_fps`; returns ``path``."""
        if not self._frames:
            raise ParameterError("no frames captured")
        path.parent.mkdir(parents=True, exist_ok=True)
        with imageio.get_writer(path, fps=self.written_fps, codec="libx264", quality=7,
                                macro_block_size=8) as writer:  # fmt: skip
            for frame in self._frames:
                writer.append_data(frame)  # type: ignore[attr-defined]
        return path

    def save_strip(
        self, path: Path, *, count: int = 6, labels: bool = False, time_offset: float = 0.0
    ) -> Path:
        """Write ``count`` evenly spaced frames side by side as one PNG; returns ``path``.
        ``labels`` writes each frame's time (simulated time minus ``time_offset``, s) in its
        corner."""
        if not self._frames:
            raise ParameterError("no frames captured")
        idx = np.linspace(0, len(self._frames) - 1, min(count, len(self._frames))).round()
        frames = [self._frames[int(i)] for i in idx]
        if labels:
            times = [self._times[int(i)] - time_offset for i in idx]
            frames = [label(f, f"t = {t:.1f} s") for f, t in zip(frames, times, strict=True)]
        strip = np.concatenate(frames, axis=1)
        path.parent.mkdir(parents=True, exist_ok=True)
        imageio.imwrite(path, strip)
        return path

    def close(self) -> None:
        """Free the GL context."""
        self._renderer.close()


def label(frame: NDArray[np.uint8], text: str, *, corner: str = "top") -> NDArray[np.uint8]:
    """``frame`` with ``text`` (may hold newlines) on a white box in its top-left or
    bottom-left ``corner`` (Pillow's default font)."""
    from PIL import Image, ImageDraw, ImageFont

    if corner not in ("top", "bottom"):
        raise ParameterError(f"corner must be 'top' or 'bottom', got {corner!r}")
    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    font = ImageFont.load_default(size=max(12, frame.shape[0] // 20))
    box = draw.multiline_textbbox((0, 0), text, font=font)
    y = 6 if corner == "top" else frame.shape[0] - (box[3] - box[1]) - 10 - box[1]
    box = draw.multiline_textbbox((8, y), text, font=font)
    draw.rectangle((box[0] - 4, box[1] - 3, box[2] + 4, box[3] + 3), fill=(255, 255, 255))
    draw.multiline_text((8, y), text, fill=(20, 20, 20), font=font)
    return np.asarray(image)
