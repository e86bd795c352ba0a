"""A run as a ROS 2 bag of standard messages, written by ``rosbags`` (no ROS installation).

The bag is a directory (``metadata.yaml`` and one SQLite3 file), format version 9 with the
ROS 2 Jazzy message definitions. Time stamps (header and bag) = the run's time ``t`` (s) in ns
from 0. Frames: ``world``, ``base``, ``base_footprint`` (its ground point and heading),
``left_foot``, ``right_foot``. The topics are listed in :data:`TOPICS` and ``docs/export.md``.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from coexistence.export import scene
from coexistence.export.derived import base_pose, capture_point, footprint, support_feet
from coexistence.export.mcap_writer import ns
from coexistence.export.run_data import RunData
from coexistence.export.video import run_video

#: topic -> (message type, what is written).
TOPICS: dict[str, tuple[str, str]] = {
    "/tf": ("tf2_msgs/msg/TFMessage", "one per sample: world -> base, base_footprint, feet"),
    "/footsteps": ("nav_msgs/msg/Path", "one per touch-down: every footstep so far"),
    "/com_path": ("nav_msgs/msg/Path", "one at t = 0: the whole CoM path"),
    "/com": ("geometry_msgs/msg/PointStamped", "one per sample (m, world)"),
    "/zmp": ("geometry_msgs/msg/PointStamped", "one per sample (m, world, z = 0)"),
    "/capture_point": ("geometry_msgs/msg/PointStamped", "one per sample, eq. 5.15"),
    "/people": ("geometry_msgs/msg/PoseArray", "one per sample with people: those present"),
    "/obstacles": ("visualization_msgs/msg/MarkerArray", "one at t = 0 when obstacles known"),
    "/safety_areas": (
        "visualization_msgs/msg/MarkerArray",
        "at t = 0 and each state change: circles in base_footprint, coloured by the state",
    ),
    "/supervisor/state": ("std_msgs/msg/String", "one per sample: the robot state"),
    "/supervisor/behaviors": ("std_msgs/msg/String", "one per sample: active, comma-separated"),
    "/joint_states": ("sensor_msgs/msg/JointState", "one per sample, full body (rad)"),
    "/scalars/<name>": ("std_msgs/msg/Float64", "one per sample where the series is finite"),
    "/video/compressed": ("sensor_msgs/msg/CompressedImage", "one per frame of video.mp4 (JPEG)"),
}


def scalar_topic(name: str) -> str:
    """The topic of scalar series ``name`` (``a.b`` becomes ``/scalars/a/b``)."""
    return "/scalars/" + name.replace(".", "/")


def write_rosbag2(run: RunData, path: str | Path) -> Path:
    """Write ``run`` to the bag directory ``path`` (replaced if it exists); returns it."""
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    out = Path(path)
    if out.exists():
        shutil.rmtree(out) if out.is_dir() else out.unlink()
    out.parent.mkdir(parents=True, exist_ok=True)
    ts = get_typestore(Stores.ROS2_JAZZY)
    m = _Messages(ts)
    feet = support_feet(run.t, run.footsteps)
    base = base_pose(run.com, feet, run.q)
    ground = footprint(base)
    xi = capture_point(run.com, run.com_vel)
    with Writer(out, version=9) as writer:
        connections: dict[str, Any] = {}

        def write(topic: str, msgtype: str, t: float, msg: Any) -> None:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=ts)
            writer.write(connections[topic], ns(t), ts.serialize_cdr(msg, msgtype))

        for i, t in enumerate(run.t):
            write("/tf", "tf2_msgs/msg/TFMessage", t, m.tf(t, base[i], ground[i], feet[i]))
        _footsteps(run, m, write)
        write("/com_path", "nav_msgs/msg/Path", run.t[0], m.path(run.t[0], _com_poses(run)))
        for topic, points in (
            ("/com", run.com),
            ("/zmp", np.hstack([run.zmp, np.zeros((run.n, 1))])),
            ("/capture_point", np.hstack([xi, np.zeros((run.n, 1))])),
        ):
            for i, t in enumerate(run.t):
                write(topic, "geometry_msgs/msg/PointStamped", t, m.point_stamped(t, points[i]))
        if run.people:
            for i, t in enumerate(run.t):
                write("/people", "geometry_msgs/msg/PoseArray", t, m.people(t, run, i))
        if run.obstacles:
            write("/obstacles", "visualization_msgs/msg/MarkerArray", run.t[0], m.obstacles(run))
        areas = scene.safety_areas(run.thresholds)
        if areas:
            changes = [0]
            if run.supervisor is not None:
                s = run.supervisor.state
                changes += (np.flatnonzero(s[1:] != s[:-1]) + 1).tolist()
            for i in changes:
                state = run.supervisor.state_name(i) if run.supervisor is not None else ""
                msg = m.areas(run.t[i], areas, scene.state_color(state))
                write("/safety_areas", "visualization_msgs/msg/MarkerArray", run.t[i], msg)
        if run.supervisor is not None:
            for i, t in enumerate(run.t):
                write(
                    "/supervisor/state",
                    "std_msgs/msg/String",
                    t,
                    m.string(run.supervisor.state_name(i)),
                )
                write(
                    "/supervisor/behaviors",
                    "std_msgs/msg/String",
                    t,
                    m.string(",".join(run.supervisor.active_behaviors(i))),
                )
        if run.q is not None:
            from coexistence.export.skeleton import hinge_joint_names

            names = hinge_joint_names(run.robot, run.q.shape[1])
            for i, t in enumerate(run.t):
                write(
                    "/joint_states", "sensor_msgs/msg/JointState", t, m.joints(t, names, run.q[i])
                )
        video = run_video(run)
        if video is not None:
            for t, jpeg in video.jpeg_frames():
                msg = m.image(t, jpeg)
                write("/video/compressed", "sensor_msgs/msg/CompressedImage", t, msg)
        for name, series in run.scalars.items():
            for j in np.flatnonzero(np.isfinite(series)):
                write(
                    scalar_topic(name),
                    "std_msgs/msg/Float64",
                    float(run.t[j]),
                    m.float64(series[j]),
                )
    return out


def _com_poses(run: RunData) -> np.ndarray:
    step = max(1, run.n // 2000)
    idx = np.arange(0, run.n, step)
    return np.column_stack([run.t[idx], run.com[idx, 0], run.com[idx, 1], np.zeros(len(idx))])


def _footsteps(run: RunData, m: _Messages, write: Callable[[str, str, float, Any], None]) -> None:
    order = np.argsort(run.footsteps[:, 0], kind="stable")
    steps = run.footsteps[order]
    for j in range(len(steps)):
        t = max(float(steps[j, 0]), float(run.t[0]))
        poses = steps[: j + 1][:, [0, 1, 2, 3]]
        write("/footsteps", "nav_msgs/msg/Path", t, m.path(t, poses))


class _Messages:
    """Builds the messages of one typestore (poses (x, y, yaw) on the ground)."""

    def __init__(self, ts: Any) -> None:
        self.ts = ts
        self.T = ts.types

    def stamp(self, t: float) -> Any:
        sec = math.floor(t)
        return self.T["builtin_interfaces/msg/Time"](
            sec=int(sec), nanosec=round((t - sec) * 1e9) % 1_000_000_000
        )

    def header(self, t: float, frame: str = "world") -> Any:
        return self.T["std_msgs/msg/Header"](stamp=self.stamp(t), frame_id=frame)

    def quat(self, w: float, x: float, y: float, z: float) -> Any:
        return self.T["geometry_msgs/msg/Quaternion"](
            x=float(x), y=float(y), z=float(z), w=float(w)
        )

    def yaw_quat(self, yaw: float) -> Any:
        return self.quat(math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))

    def point(self, x: float, y: float, z: float) -> Any:
        return self.T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=float(z))

    def vector(self, x: float, y: float, z: float) -> Any:
        return self.T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))

    def pose(self, x: float, y: float, z: float, yaw: float = 0.0) -> Any:
        return self.T["geometry_msgs/msg/Pose"](
            position=self.point(x, y, z), orientation=self.yaw_quat(yaw)
        )

    def transform(self, t: float, child: str, xyz: Any, q: Any) -> Any:
        return self.T["geometry_msgs/msg/TransformStamped"](
            header=self.header(t),
            child_frame_id=child,
            transform=self.T["geometry_msgs/msg/Transform"](
                translation=self.vector(*xyz), rotation=q
            ),
        )

    def tf(self, t: float, base: np.ndarray, ground: np.ndarray, feet: np.ndarray) -> Any:
        items = [self.transform(t, "base", base[:3], self.quat(*base[3:7]))]
        for name, pose in (
            ("base_footprint", ground),
            ("left_foot", feet[0]),
            ("right_foot", feet[1]),
        ):
            if np.isfinite(pose).all():
                items.append(
                    self.transform(t, name, (pose[0], pose[1], 0.0), self.yaw_quat(pose[2]))
                )
        return self.T["tf2_msgs/msg/TFMessage"](transforms=items)

    def path(self, t: float, poses: np.ndarray) -> Any:
        """A Path of ``poses`` (m, 4): time (s), x, y (m), yaw (rad)."""
        stamped = [
            self.T["geometry_msgs/msg/PoseStamped"](
                header=self.header(max(p[0], 0.0)), pose=self.pose(p[1], p[2], 0.0, p[3])
            )
            for p in poses
        ]
        return self.T["nav_msgs/msg/Path"](header=self.header(t), poses=stamped)

    def point_stamped(self, t: float, p: np.ndarray) -> Any:
        return self.T["geometry_msgs/msg/PointStamped"](header=self.header(t), point=self.point(*p))

    def people(self, t: float, run: RunData, i: int) -> Any:
        poses = [
            self.pose(p.positions[i, 0], p.positions[i, 1], 0.0)
            for p in run.people
            if np.isfinite(p.positions[i]).all()
        ]
        return self.T["geometry_msgs/msg/PoseArray"](header=self.header(t), poses=poses)

    def string(self, text: str) -> Any:
        return self.T["std_msgs/msg/String"](data=text)

    def image(self, t: float, jpeg: bytes) -> Any:
        return self.T["sensor_msgs/msg/CompressedImage"](
            header=self.header(t, "video"),
            format="jpeg",
            data=np.frombuffer(jpeg, dtype=np.uint8),
        )

    def float64(self, value: float) -> Any:
        return self.T["std_msgs/msg/Float64"](data=float(value))

    def joints(self, t: float, names: tuple[str, ...], q: np.ndarray) -> Any:
        empty = np.zeros(0, dtype=np.float64)
        return self.T["sensor_msgs/msg/JointState"](
            header=self.header(t),
            name=list(names),
            position=np.asarray(q[7:], dtype=np.float64),
            velocity=empty,
            effort=empty,
        )

    def marker(
        self,
        t: float,
        ns_: str,
        ident: int,
        kind: int,
        pose: Any,
        scale: tuple[float, float, float],
        rgb: scene.Rgb,
        alpha: float = 0.8,
        points: list[Any] | None = None,
        frame: str = "world",
    ) -> Any:
        M = self.T["visualization_msgs/msg/Marker"]
        return M(
            header=self.header(t, frame),
            ns=ns_,
            id=ident,
            type=kind,
            action=M.ADD,
            pose=pose,
            scale=self.vector(*scale),
            color=self.T["std_msgs/msg/ColorRGBA"](r=rgb[0], g=rgb[1], b=rgb[2], a=alpha),
            lifetime=self.T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0),
            frame_locked=frame != "world",
            points=points or [],
            colors=[],
            texture_resource="",
            texture=self.T["sensor_msgs/msg/CompressedImage"](
                header=self.header(t), format="", data=np.zeros(0, dtype=np.uint8)
            ),
            uv_coordinates=[],
            text="",
            mesh_resource="",
            mesh_file=self.T["visualization_msgs/msg/MeshFile"](
                filename="", data=np.zeros(0, dtype=np.uint8)
            ),
            mesh_use_embedded_materials=False,
        )

    def obstacles(self, run: RunData) -> Any:
        M = self.T["visualization_msgs/msg/Marker"]
        t = float(run.t[0])
        markers: list[Any] = []
        for obstacle in run.obstacles:
            for solid in scene.obstacle_solids(obstacle):
                ident = len(markers)
                if isinstance(solid, scene.Cylinder):
                    d = 2.0 * solid.radius
                    pose = self.pose(solid.center[0], solid.center[1], solid.height / 2)
                    markers.append(
                        self.marker(
                            t,
                            obstacle.name,
                            ident,
                            M.CYLINDER,
                            pose,
                            (d, d, solid.height),
                            scene.OBSTACLE_COLOR,
                        )
                    )
                elif isinstance(solid, scene.Box):
                    pose = self.pose(solid.center[0], solid.center[1], solid.height / 2, solid.yaw)
                    markers.append(
                        self.marker(
                            t,
                            obstacle.name,
                            ident,
                            M.CUBE,
                            pose,
                            (solid.length, solid.width, solid.height),
                            scene.OBSTACLE_COLOR,
                        )
                    )
                else:
                    points = [self.point(*p) for p in solid.edges().reshape(-1, 3)]
                    markers.append(
                        self.marker(
                            t,
                            obstacle.name,
                            ident,
                            M.LINE_LIST,
                            self.pose(0, 0, 0),
                            (0.02, 0.0, 0.0),
                            scene.OBSTACLE_COLOR,
                            points=points,
                        )
                    )
        return self.T["visualization_msgs/msg/MarkerArray"](markers=markers)

    def areas(self, t: float, areas: tuple[scene.SafetyArea, ...], rgb: scene.Rgb) -> Any:
        M = self.T["visualization_msgs/msg/Marker"]
        markers = []
        for k, area in enumerate(areas):
            ring = scene.circle(area.radius)
            points = [self.point(p[0], p[1], 0.003) for p in np.vstack([ring, ring[:1]])]
            markers.append(
                self.marker(
                    t,
                    area.name,
                    k,
                    M.LINE_STRIP,
                    self.pose(0, 0, 0),
                    (0.015, 0.0, 0.0),
                    rgb,
                    0.9 if k == 0 else 0.5,
                    points=points,
                    frame="base_footprint",
                )
            )
        return self.T["visualization_msgs/msg/MarkerArray"](markers=markers)
