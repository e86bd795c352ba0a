"""The robot's head camera in MuJoCo: images, and detections of scene objects in them (the
perception of visual tracking, thesis sec. 6.2).

Perception stand-in: the thesis extracts features from a segmented image. Here the segmentation
is MuJoCo's own (``mjRND_SEGMENT``: each pixel carries the id of the geom it shows), so a
"detection" of an object is the set of pixels of its geom: an ideal detector, no false positives,
exact occlusions, no learning. A real robot would put a person detector in its place; what the
controller consumes (:class:`ImageDetection`: centroid, size, depth) is the same.

Frames: MuJoCo camera frame, x right, y up, looking along -z (``data.cam_xmat`` columns, world).
Pixels: u right, v down, origin at the image's top-left corner, pixel (row i, column j) centred
at (u, v) = (j + 0.5, i + 0.5). Pinhole model with the principal point at the image centre and
square pixels: f = (H / 2) / tan(fovy / 2) px, u = W/2 + f x / (-z), v = H/2 - f y / (-z).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import TracebackType

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.errors import LifecycleError, ParameterError, UnknownChoiceError, require_finite
from coexistence.plants.mujoco.render import make_renderer
from coexistence.plants.mujoco.scene import FullBodyScene
from coexistence.plants.mujoco.simulation import FullBodySimulation

FloatArray = NDArray[np.float64]

DEPTH_PERCENTILE = 10.0
"""An object's depth is this percentile of its pixels' depths (robust nearest depth)."""


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of a rendered camera.

    Attributes:
        width, height: image size (px).
        fovy: vertical field of view (rad), MuJoCo's ``cam_fovy``.
    """

    width: int
    height: int
    fovy: float

    def __post_init__(self) -> None:
        for name, value in (("width", self.width), ("height", self.height)):
            if not isinstance(value, int) or value <= 0:
                raise ParameterError(f"image {name} must be a positive int (px), got {value!r}")
        if not 0.0 < self.fovy < math.pi:
            raise ParameterError(f"fovy must be in (0, pi) rad, got {self.fovy!r}")

    @classmethod
    def of(
        cls, model: mujoco.MjModel, camera_name: str, width: int, height: int
    ) -> CameraIntrinsics:
        """The intrinsics of camera ``camera_name`` of ``model`` rendered at ``width`` x
        ``height`` px (perspective cameras given by ``fovy``)."""
        cam = find_camera(model, camera_name)
        if model.cam_projection[cam] != mujoco.mjtProjection.mjPROJ_PERSPECTIVE:
            raise ParameterError(f"camera {camera_name!r} is orthographic; expected perspective")
        if np.any(model.cam_sensorsize[cam] > 0.0):
            raise ParameterError(
                f"camera {camera_name!r} is given by sensorsize/focal; expected fovy"
            )
        return cls(width, height, math.radians(float(model.cam_fovy[cam])))

    @property
    def focal(self) -> float:
        """Focal length (px), the same on both axes."""
        return 0.5 * self.height / math.tan(0.5 * self.fovy)

    def project(self, point_camera: FloatArray) -> FloatArray:
        """Pixel coordinates (..., 2) (u, v) of points (..., 3) (m, MuJoCo camera frame), which
        must be in front of the camera (z < 0)."""
        p = np.asarray(point_camera, dtype=float)
        if p.shape[-1:] != (3,):
            raise ParameterError(f"points must have shape (..., 3), got {p.shape}")
        require_finite("point (m, camera frame)", p)
        if np.any(p[..., 2] >= 0.0):
            raise ParameterError("points must be in front of the camera (z < 0, camera frame)")
        f, depth = self.focal, -p[..., 2]
        u = 0.5 * self.width + f * p[..., 0] / depth
        v = 0.5 * self.height - f * p[..., 1] / depth
        return np.stack([u, v], axis=-1)


@dataclass(frozen=True)
class CameraFrame:
    """One rendered frame (arrays read-only).

    Attributes:
        time: simulated time of the rendered state (s).
        rgb: colour image (H, W, 3) uint8.
        segmentation: geom id per pixel (H, W) int32; -1: background or a non-geom object.
        depth: z-depth per pixel (H, W) (m, along the optical axis); the far clipping
            distance on the background.
        position: camera position (3,) (m, world).
        rotation: camera rotation (3, 3), columns = MuJoCo camera axes in world.
        intrinsics: the camera's intrinsics.
    """

    time: float
    rgb: NDArray[np.uint8]
    segmentation: NDArray[np.int32]
    depth: NDArray[np.float32]
    position: FloatArray
    rotation: FloatArray
    intrinsics: CameraIntrinsics


@dataclass(frozen=True)
class ImageDetection:
    """The pixels of one geom in a frame.

    Attributes:
        geom: MuJoCo geom id; name: the candidate's name.
        centroid: mean pixel centre (u, v) (px; u right, v down, origin top-left).
        pixels: number of pixels.
        depth: the 10th percentile of the pixels' z-depths (m): a nearest depth robust to
            edge pixels; for a convex object facing the camera close to its nearest surface
            point's depth.
        bbox: (u_min, v_min, u_max, v_max) (px, pixel edges: the blob covers
            u_min <= u < u_max, v_min <= v < v_max).
    """

    geom: int
    name: str
    centroid: tuple[float, float]
    pixels: int
    depth: float
    bbox: tuple[int, int, int, int]


def find_camera(model: mujoco.MjModel, name: str) -> int:
    """Id of camera ``name``; :class:`UnknownChoiceError` lists the cameras otherwise."""
    cam = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name))
    if cam < 0:
        raise UnknownChoiceError("camera", name, (model.camera(i).name for i in range(model.ncam)))
    return cam


def camera_pose(
    model: mujoco.MjModel, data: mujoco.MjData, camera_id: int
) -> tuple[FloatArray, FloatArray]:
    """Position (3,) (m, world) and rotation (3, 3) (columns = MuJoCo camera axes x right,
    y up, z back, in world) of camera ``camera_id``, as of the last kinematics pass."""
    if not 0 <= camera_id < model.ncam:
        raise ParameterError(f"camera id must be in [0, {model.ncam}), got {camera_id}")
    return data.cam_xpos[camera_id].copy(), data.cam_xmat[camera_id].reshape(3, 3).copy()


def scene_candidates(scene: FullBodyScene) -> dict[int, str]:
    """Detection candidates of ``scene``: geom id -> name of every person and obstacle (the
    robot's own geoms, which the head camera may see, are not candidates)."""
    return {geom: name for name, geom in {**scene.person_geoms, **scene.obstacle_geoms}.items()}


class HeadCamera:
    """Renders camera ``camera`` of ``simulation`` (RGB, segmentation, depth) and detects
    candidate geoms in the frames. Detection is segmentation by the simulator's geom ids,
    our stand-in for an object detector (see the module docstring).

    Renders the poses MuJoCo last computed: after :meth:`FullBodySimulation.step`, those of
    the start of its last physics step (one physics step old); call ``mujoco.mj_forward``
    first after moving bodies by hand. Sites are hidden.

    Args:
        simulation: the simulation whose model and data are rendered.
        camera: camera name (e.g. ``robot.head_camera``).
        width, height: image size (px), at most the model's offscreen buffer.
        min_pixels: smallest blob reported by :meth:`detect` (px).
        shadows: render shadows in the RGB image (about 3x the rendering time on a CPU
            OpenGL; segmentation and depth do not need them).
    """

    def __init__(
        self,
        simulation: FullBodySimulation,
        camera: str,
        *,
        width: int = 160,
        height: int = 120,
        min_pixels: int = 20,
        shadows: bool = False,
    ) -> None:
        model = simulation.model
        self.camera = camera
        self.camera_id = find_camera(model, camera)
        self.intrinsics = CameraIntrinsics.of(model, camera, width, height)
        buffer = (model.vis.global_.offwidth, model.vis.global_.offheight)
        if width > buffer[0] or height > buffer[1]:
            raise ParameterError(
                f"image {width}x{height} px exceeds the offscreen buffer {buffer[0]}x{buffer[1]}"
            )
        if not isinstance(min_pixels, int) or min_pixels < 1:
            raise ParameterError(f"min_pixels must be an int >= 1, got {min_pixels!r}")
        self.min_pixels = min_pixels
        self.simulation = simulation
        self._option = mujoco.MjvOption()
        self._option.sitegroup[:] = 0
        # no multisampling: the segmentation and depth passes are the same without it, the RGB
        # image differs by anti-aliasing only (0.4 of 255 on average), and the three passes
        # cost 80 -> 52 ms per frame in software rendering (llvmpipe, loaded 2-core machine)
        renderer = make_renderer(model, width=width, height=height, multisample=False)
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = shadows
        self._renderer: mujoco.Renderer | None = renderer

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._renderer is None

    def render(self) -> CameraFrame:
        """The current frame (three passes: RGB, segmentation, depth)."""
        renderer = self._renderer
        if renderer is None:
            raise LifecycleError("HeadCamera.render() called after close()")
        model, data = self.simulation.model, self.simulation.data
        renderer.update_scene(data, camera=self.camera_id, scene_option=self._option)
        rgb = renderer.render()
        renderer.enable_segmentation_rendering()
        seg = renderer.render()
        renderer.enable_depth_rendering()
        depth = renderer.render()
        renderer.disable_depth_rendering()
        ids = np.where(seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seg[..., 0], -1)
        ids = ids.astype(np.int32, copy=False)
        position, rotation = camera_pose(model, data, self.camera_id)
        for array in (rgb, ids, depth, position, rotation):
            array.setflags(write=False)
        return CameraFrame(
            time=float(data.time),
            rgb=rgb,
            segmentation=ids,
            depth=depth,
            position=position,
            rotation=rotation,
            intrinsics=self.intrinsics,
        )

    def detect(
        self, frame: CameraFrame, candidates: Mapping[int, str]
    ) -> tuple[ImageDetection, ...]:
        """The candidates (geom id -> name) seen in ``frame`` with at least ``min_pixels``
        pixels, closest (by :attr:`ImageDetection.depth`) first."""
        seg = frame.segmentation
        present = set(np.unique(seg).tolist())
        out = []
        for geom, name in candidates.items():
            if geom not in present:
                continue
            mask = seg == geom
            rows, cols = np.nonzero(mask)
            if rows.size < self.min_pixels:
                continue
            out.append(
                ImageDetection(
                    geom=int(geom),
                    name=name,
                    centroid=(float(cols.mean()) + 0.5, float(rows.mean()) + 0.5),
                    pixels=int(rows.size),
                    depth=float(np.percentile(frame.depth[mask], DEPTH_PERCENTILE)),
                    bbox=(
                        int(cols.min()),
                        int(rows.min()),
                        int(cols.max()) + 1,
                        int(rows.max()) + 1,
                    ),
                )
            )
        return tuple(sorted(out, key=lambda d: d.depth))

    def close(self) -> None:
        """Free the GL context (idempotent)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> HeadCamera:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()
