"""One frame of the framework video (``framework_video.py``): what the simulation hands over
(:class:`FrameState`) and how it becomes an image (:class:`FrameRenderer`).

The state is what :func:`mujoco.mjv_updateScene` reads of ``MjData`` for this scene: the poses
MuJoCo last computed (:class:`Kinematics`: bodies, geoms, sites, cameras, lights, world frame),
not ``qpos``: after a physics step the poses are those of the step's start, so ``qpos`` run
through the kinematics again would draw the robot one physics step later. Restoring the poses
into any ``MjData`` of the same model draws the same image, in this process or in another
(``render_process.py``); about 10 kB per frame for the NAO-class scene, plus the head camera's
inset image.

The image: the scene from a free camera looking at the robot's CoM (world) from
:data:`CAMERA_AZIMUTH` / :data:`CAMERA_ELEVATION` deg, backed off to keep the largest safety area
in view; the areas (thesis Fig. 4.4) as rings of radius ``areas[i]`` (m) around the CoM's ground
projection, coloured inner to outer by :data:`AREA_COLOURS`; the state text at the bottom; the
head camera's image as an inset in the top-right corner, clear of the robot in the middle
(:func:`inset_scale`), with the tracked detection's box.

The rings are opaque flat boxes (visual only: user geoms added to the rendered scene, not to
the model), one per chord of a polygon whose chords stay within :data:`RING_SAGITTA` of the
circle (65 chords at 2.5 m, as fine as the 64 drawn before); a ring of the same radius as an
inner one (d_evasion = d_footstep) is drawn once, in the inner one's colour. In software
rendering (llvmpipe) each user geom is a draw call: the 4 rings of 64 translucent capsules
(tessellated tubes) made a 640 x 480 frame 6x dearer (53 ms, 9 ms without rings); the frame
now costs 19.8 ms of CPU instead of 75.6 (``coexistence bench video``, at load average 4);
capsules and boxes look the same on the floor.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.errors import LifecycleError, ParameterError, require_positive
from coexistence.plants.mujoco.render import label, make_renderer

FloatArray = NDArray[np.float64]

AREA_COLOURS = (
    (0.85, 0.1, 0.1, 1.0),
    (0.95, 0.55, 0.1, 1.0),
    (0.95, 0.85, 0.1, 1.0),
    (0.2, 0.7, 0.3, 1.0),
)
"""RGBA of the safety-area rings, inner to outer (the last repeats for more areas). Opaque:
translucent geoms are drawn in a second, sorted pass (alpha 0.9 cost 20 % more per frame)."""

RING_SAGITTA = 0.003
"""Largest distance (m) between a ring's chords and its circle."""

RING_HEIGHT = 0.002
"""Height (m) of the rings' centre line above the floor; they are 1 mm thick."""

INSET_SCALE = 2.0
INSET_MARGIN = 8
"""The head camera's image is drawn at most this many times its size, this many px from the
frame's top and right edges."""

INSET_CENTRE_CLEARANCE = 0.12
"""The inset's left edge stays this fraction of the frame's width right of its centre, where
the camera draws the robot (it looks at the CoM): at twice its size the head camera's 160 x
120 image covered the robot in the 640 x 480 frames (now 1.45 times, 233 x 175 px)."""

CAMERA_AZIMUTH = -60.0
CAMERA_ELEVATION = -40.0
"""The video camera's direction (deg, MuJoCo free camera)."""


@dataclass(frozen=True)
class Kinematics:
    """The poses :func:`mujoco.mjv_updateScene` draws, copied from ``MjData`` (world frame, m;
    rotation matrices row-major (n, 9), quaternions w-first (n, 4)). Field names are
    ``MjData``'s."""

    xpos: FloatArray
    xquat: FloatArray
    xmat: FloatArray
    xipos: FloatArray
    ximat: FloatArray
    geom_xpos: FloatArray
    geom_xmat: FloatArray
    site_xpos: FloatArray
    site_xmat: FloatArray
    cam_xpos: FloatArray
    cam_xmat: FloatArray
    light_xpos: FloatArray
    light_xdir: FloatArray
    subtree_com: FloatArray

    @classmethod
    def of(cls, data: mujoco.MjData) -> Kinematics:
        """A copy of the poses of ``data``."""
        return cls(**{f.name: getattr(data, f.name).copy() for f in dataclasses.fields(cls)})

    def restore(self, data: mujoco.MjData) -> None:
        """Write the poses into ``data`` (of a model with the same bodies, geoms, sites,
        cameras and lights)."""
        for f in dataclasses.fields(self):
            target, value = getattr(data, f.name), getattr(self, f.name)
            if target.shape != value.shape:
                raise ParameterError(
                    f"Kinematics.{f.name} has shape {value.shape}, the model's data "
                    f"{target.shape}: not the model the state was recorded from"
                )
            target[:] = value


@dataclass(frozen=True)
class FrameState:
    """Everything one video frame shows.

    Attributes:
        time: loop time (s) of the frame.
        kinematics: the scene's poses.
        com: the robot's CoM (3,) (m, world), which the camera looks at.
        areas: safety-area radii (m), inner to outer; a radius <= 0 is not drawn.
        text: the state line written at the bottom (may hold newlines).
        inset: the head camera's image (h, w, 3) uint8, None without one.
        box: the tracked detection's box (u0, v0, u1, v1) (px of ``inset``), None if none.
    """

    time: float
    kinematics: Kinematics
    com: FloatArray
    areas: tuple[float, ...]
    text: str
    inset: NDArray[np.uint8] | None = None
    box: tuple[int, int, int, int] | None = None

    def __post_init__(self) -> None:
        if np.shape(self.com) != (3,) or not np.isfinite(self.com).all():
            raise ParameterError(f"com must be a finite (3,) position (m), got {self.com!r}")
        if not all(math.isfinite(a) for a in self.areas):
            raise ParameterError(f"areas must be finite radii (m), got {self.areas!r}")


def chord_count(radius: float, sagitta: float = RING_SAGITTA) -> int:
    """The fewest chords (at least 8) of a circle of ``radius`` (m) that stay within
    ``sagitta`` (m) of it: n >= pi / acos(1 - sagitta / radius)."""
    require_positive("radius (m)", radius)
    require_positive("sagitta (m)", sagitta)
    if sagitta >= radius:
        return 8
    return max(8, math.ceil(math.pi / math.acos(1.0 - sagitta / radius) - 1e-9))


def ring_segments(centre: FloatArray, radius: float, n: int | None = None) -> FloatArray:
    """End points (n, 2, 3) (m, world) of the ``n`` chords (default :func:`chord_count`) of a
    floor circle of ``radius`` (m) around ``centre`` (2,), lifted :data:`RING_HEIGHT` above the
    floor."""
    n = chord_count(radius) if n is None else n
    angles = np.linspace(0.0, 2.0 * math.pi, n + 1)
    points = np.column_stack(
        [centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles),
         np.full(n + 1, RING_HEIGHT)]
    )  # fmt: skip
    return np.stack([points[:-1], points[1:]], axis=1)


def chord_boxes(segments: FloatArray, width: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Flat boxes covering floor chords ``segments`` (n, 2, 3) (m, world): centres (n, 3),
    half sizes (n, 3) (half the chord's length plus half ``width`` so that neighbours meet,
    half ``width``, 0.5 mm) and row-major rotations (n, 9) (box x along the chord, z up)."""
    a, b = segments[:, 0], segments[:, 1]
    d = b[:, :2] - a[:, :2]
    length = np.linalg.norm(d, axis=1)
    c, s = d[:, 0] / length, d[:, 1] / length
    zero, one = np.zeros_like(c), np.ones_like(c)
    mats = np.column_stack([c, -s, zero, s, c, zero, zero, zero, one])
    sizes = np.column_stack([0.5 * (length + width), np.full_like(c, 0.5 * width),
                             np.full_like(c, 0.0005)])  # fmt: skip
    return 0.5 * (a + b), sizes, mats


def inset_scale(frame_width: int, image_width: int, *, margin: int = INSET_MARGIN) -> float:
    """The inset's enlargement: :data:`INSET_SCALE`, or less so that its left edge (white
    border included) stays :data:`INSET_CENTRE_CLEARANCE` of ``frame_width`` (px) right of the
    frame's centre."""
    room = (0.5 - INSET_CENTRE_CLEARANCE) * frame_width - margin - 2
    return max(min(INSET_SCALE, room / image_width), 1.0 / image_width)


def camera_inset(
    frame: NDArray[np.uint8],
    image: NDArray[np.uint8],
    box: tuple[int, int, int, int] | None,
    *,
    scale: float = INSET_SCALE,
    margin: int = INSET_MARGIN,
) -> NDArray[np.uint8]:
    """``frame`` (H, W, 3) with ``image`` (h, w, 3) enlarged ``scale`` times (nearest pixel
    for a whole ``scale``, bilinear otherwise) in its top-right corner, a white border, and
    ``box`` (u0, v0, u1, v1) (px of ``image``) drawn in red; the image is cut to fit if
    needed."""
    from PIL import Image

    image = np.asarray(image, dtype=np.uint8)
    size = (max(1, round(scale * image.shape[1])), max(1, round(scale * image.shape[0])))
    whole = float(scale).is_integer()
    resample = Image.Resampling.NEAREST if whole else Image.Resampling.BILINEAR
    big = np.array(Image.fromarray(image).resize(size, resample))
    if box is not None:
        u0, v0, u1, v1 = (round(scale * b) for b in box)
        u0, v0 = min(u0, big.shape[1] - 2), min(v0, big.shape[0] - 2)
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


class FrameRenderer:
    """Renders :class:`FrameState` values of ``model`` into RGB frames (module docstring).
    Owns a GL context and an ``MjData`` the states are restored into; :meth:`close` frees it.

    Rendered without multisampling, shadows or reflections: with software rendering
    (llvmpipe) they cost 5.6x per frame (640 x 480: 270 -> 48 ms measured on the loaded 2-core
    machine). Without the skybox and the haze either: from the video camera, 40 deg down, the
    floor (40 m wide) fills the frame unless the robot stands near its edge, and the demo's
    frames are the same pixel for pixel; the skybox is a textured full-frame pass (19 -> 17 ms
    per frame).

    Args:
        model: the scene model (not changed: its multisampling setting is restored).
        width, height: frame size (px).
        ring_width: width of the area rings (m).
    """

    def __init__(
        self, model: mujoco.MjModel, *, width: int = 640, height: int = 480,
        ring_width: float = 0.012,
    ) -> None:  # fmt: skip
        require_positive("ring_width (m)", ring_width)
        self.ring_width = ring_width
        renderer = make_renderer(model, width=width, height=height, multisample=False)
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = False
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_HAZE] = False
        self._renderer: mujoco.Renderer | None = renderer
        self._data = mujoco.MjData(model)
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self._camera.azimuth = CAMERA_AZIMUTH
        self._camera.elevation = CAMERA_ELEVATION

    def render(self, state: FrameState) -> NDArray[np.uint8]:
        """The frame (height, width, 3) uint8 RGB of ``state``."""
        r = self._renderer
        if r is None:
            raise LifecycleError("FrameRenderer.render() called after close()")
        state.kinematics.restore(self._data)
        com = state.com
        reach = max((*state.areas, 0.5))
        self._camera.lookat[:] = [com[0], com[1], 0.5 * com[2]]
        self._camera.distance = 1.7 * reach + 0.6
        r.update_scene(self._data, camera=self._camera)
        self._draw_rings(r.scene, com[:2], state.areas)
        frame = label(r.render(), state.text, corner="bottom")
        if state.inset is not None:
            scale = inset_scale(frame.shape[1], state.inset.shape[1])
            frame = camera_inset(frame, state.inset, state.box, scale=scale)
        return frame

    def _draw_rings(
        self, scene: mujoco.MjvScene, centre: FloatArray, areas: tuple[float, ...]
    ) -> None:
        drawn: list[float] = []
        for i, radius in enumerate(areas):
            if not radius > 0.0 or any(abs(radius - r) < 1e-3 for r in drawn):
                continue
            drawn.append(radius)
            rgba = np.array(AREA_COLOURS[min(i, len(AREA_COLOURS) - 1)], dtype=np.float32)
            centres, sizes, mats = chord_boxes(ring_segments(centre, radius), self.ring_width)
            for pos, size, mat in zip(centres, sizes, mats, strict=True):
                if scene.ngeom >= scene.maxgeom:
                    return
                mujoco.mjv_initGeom(
                    scene.geoms[scene.ngeom], mujoco.mjtGeom.mjGEOM_BOX, size, pos, mat, rgba
                )
                scene.ngeom += 1

    def close(self) -> None:
        """Free the GL context (idempotent)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
