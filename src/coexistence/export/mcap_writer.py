"""A run as MCAP with Foxglove schemas (protobuf, written by ``foxglove-sdk``).

Log time of each message = the run's time ``t`` (s) in ns from 0 (Foxglove shows 1970-01-01).
Frames: ``world`` (fixed), ``base`` (the robot), ``base_footprint`` (its ground point and
heading), ``left_foot``, ``right_foot``.

| topic | schema | messages |
| --- | --- | --- |
| ``/tf`` | foxglove.FrameTransforms | one per sample: world -> base, base_footprint, feet |
| ``/footsteps`` | foxglove.SceneUpdate | one per footstep, at its touch-down, kept |
| ``/obstacles`` | foxglove.SceneUpdate | one at t = 0 (if any obstacle is known) |
| ``/paths`` | foxglove.SceneUpdate | one at t = 0: the whole CoM, ZMP and people's paths |
| ``/people`` | foxglove.SceneUpdate | one per sample: a cylinder each (deleted: absent) |
| ``/safety_areas`` | foxglove.SceneUpdate | at t = 0 and each state change (see below) |
| ``/balance`` | foxglove.SceneUpdate | one per sample: CoM, ZMP, capture point (eq. 5.15) |
| ``/supervisor`` | JSON ``coexistence.Supervisor`` | one per sample: state, behaviors |
| ``/events`` | foxglove.Log | one per state transition |
| ``/scalars`` | JSON | one per sample: every scalar series (null: not finite) |
| ``/joint_states`` | foxglove.JointStates | one per sample, full body only |
| ``/video`` | foxglove.CompressedImage | one per frame of ``video.mp4`` (JPEG), if any |

The safety areas are circles around ``base_footprint`` coloured by the robot state.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, cast

import numpy as np

from coexistence.errors import ParameterError
from coexistence.export import scene
from coexistence.export.derived import base_pose, capture_point, footprint, support_feet
from coexistence.export.run_data import RunData, finite_or_none
from coexistence.export.video import Video, run_video

LAYOUT = Path(__file__).with_name("layouts") / "coexistence.json"
#: JSON schemas of the two non-Foxglove topics.
SUPERVISOR_SCHEMA = {
    "title": "coexistence.Supervisor",
    "type": "object",
    "properties": {
        "state": {"type": "string", "description": "robot state (sec. 4.3)"},
        "state_index": {"type": "integer"},
        "behaviors": {"type": "array", "items": {"type": "string"}},
        "active": {"type": "string", "description": "the behaviors, comma-separated"},
    },
}


def ns(t: float) -> int:
    """Time ``t`` (s) in integer nanoseconds."""
    return round(t * 1e9)


def write_mcap(run: RunData, path: str | Path) -> Path:
    """Write ``run`` to the MCAP file ``path`` (overwritten); returns the path."""
    import foxglove
    from foxglove import Channel, Context, Schema
    from foxglove.channels import (
        CompressedImageChannel,
        FrameTransformsChannel,
        JointStatesChannel,
        LogChannel,
        SceneUpdateChannel,
    )

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    ctx = Context()
    writer = foxglove.open_mcap(out, allow_overwrite=True, context=ctx)
    try:
        feet = support_feet(run.t, run.footsteps)
        base = base_pose(run.com, feet, run.q)
        ground = footprint(base)
        tf = FrameTransformsChannel("/tf", context=ctx)
        for i, t in enumerate(run.t):
            tf.log(_transforms(t, base[i], ground[i], feet[i]), log_time=ns(t))
        _log_footsteps(SceneUpdateChannel("/footsteps", context=ctx), run)
        if run.obstacles:
            _log_obstacles(SceneUpdateChannel("/obstacles", context=ctx), run)
        SceneUpdateChannel("/paths", context=ctx).log(_paths(run), log_time=ns(run.t[0]))
        if run.people:
            _log_people(SceneUpdateChannel("/people", context=ctx), run)
        _log_balance(SceneUpdateChannel("/balance", context=ctx), run)
        areas = scene.safety_areas(run.thresholds)
        if areas:
            _log_areas(SceneUpdateChannel("/safety_areas", context=ctx), run, areas)
        if run.supervisor is not None:
            supervisor = Channel(
                "/supervisor",
                schema=Schema(
                    name="coexistence.Supervisor",
                    encoding="jsonschema",
                    data=json.dumps(SUPERVISOR_SCHEMA).encode(),
                ),
                message_encoding="json",
                context=ctx,
            )
            for i, t in enumerate(run.t):
                supervisor.log(
                    {
                        "state": run.supervisor.state_name(i),
                        "state_index": int(run.supervisor.state[i]),
                        "behaviors": list(run.supervisor.active_behaviors(i)),
                        "active": ", ".join(run.supervisor.active_behaviors(i)),
                    },
                    log_time=ns(t),
                )
            _log_events(LogChannel("/events", context=ctx), run)
        _log_scalars(run, ctx)
        if run.q is not None:
            _log_joints(JointStatesChannel("/joint_states", context=ctx), run)
        video = run_video(run)
        if video is not None:
            _log_video(CompressedImageChannel("/video", context=ctx), video)
    finally:
        writer.close()
    return out


def _stamp(t: float) -> Any:
    from foxglove.messages import Timestamp

    sec = math.floor(t)
    return Timestamp(sec=int(sec), nsec=round((t - sec) * 1e9) % 1_000_000_000)


def _pose(x: float, y: float, z: float, quat: tuple[float, float, float, float] = (1, 0, 0, 0)):
    from foxglove.messages import Pose, Quaternion, Vector3

    w, qx, qy, qz = (float(v) for v in quat)
    return Pose(
        position=Vector3(x=float(x), y=float(y), z=float(z)),
        orientation=Quaternion(x=qx, y=qy, z=qz, w=w),
    )


def _color(rgb: scene.Rgb, a: float = 1.0) -> Any:
    from foxglove.messages import Color

    return Color(r=rgb[0], g=rgb[1], b=rgb[2], a=a)


def _vec(x: float, y: float, z: float) -> Any:
    from foxglove.messages import Vector3

    return Vector3(x=float(x), y=float(y), z=float(z))


def _point(x: float, y: float, z: float) -> Any:
    from foxglove.messages import Point3

    return Point3(x=float(x), y=float(y), z=float(z))


def _transforms(t: float, base: np.ndarray, ground: np.ndarray, feet: np.ndarray) -> Any:
    from foxglove.messages import FrameTransform, FrameTransforms, Quaternion

    stamp = _stamp(t)
    items = [
        FrameTransform(
            timestamp=stamp,
            parent_frame_id="world",
            child_frame_id="base",
            translation=_vec(*base[:3]),
            rotation=Quaternion(w=base[3], x=base[4], y=base[5], z=base[6]),
        )
    ]
    for name, foot in (("base_footprint", ground), ("left_foot", feet[0]), ("right_foot", feet[1])):
        if np.isfinite(foot).all():
            items.append(
                FrameTransform(
                    timestamp=stamp,
                    parent_frame_id="world",
                    child_frame_id=name,
                    translation=_vec(foot[0], foot[1], 0.0),
                    rotation=Quaternion(
                        w=math.cos(foot[2] / 2), x=0.0, y=0.0, z=math.sin(foot[2] / 2)
                    ),
                )
            )
    return FrameTransforms(transforms=items)


def _log_footsteps(channel: Any, run: RunData) -> None:
    from foxglove.messages import CubePrimitive, SceneEntity, SceneUpdate

    order = np.argsort(run.footsteps[:, 0], kind="stable")
    for j in order:
        t, x, y, yaw, side = run.footsteps[j]
        color = scene.LEFT_FOOT_COLOR if side > 0 else scene.RIGHT_FOOT_COLOR
        entity = SceneEntity(
            timestamp=_stamp(t),
            frame_id="world",
            id=f"footstep/{j}",
            frame_locked=False,
            metadata=[],
            cubes=[
                CubePrimitive(
                    pose=_pose(x, y, 0.002, (math.cos(yaw / 2), 0, 0, math.sin(yaw / 2))),
                    size=_vec(run.foot.length, run.foot.width, 0.004),
                    color=_color(color, 0.6),
                )
            ],
        )
        channel.log(SceneUpdate(entities=[entity]), log_time=ns(max(t, float(run.t[0]))))


def _solid_primitives(solid: scene.Solid) -> dict[str, list[Any]]:
    from foxglove.messages import (
        CubePrimitive,
        CylinderPrimitive,
        LinePrimitive,
        LinePrimitiveLineType,
    )

    color = _color(scene.OBSTACLE_COLOR, 0.8)
    if isinstance(solid, scene.Cylinder):
        x, y = solid.center
        d = 2.0 * solid.radius
        return {
            "cylinders": [
                CylinderPrimitive(
                    pose=_pose(x, y, solid.height / 2),
                    size=_vec(d, d, solid.height),
                    bottom_scale=1.0,
                    top_scale=1.0,
                    color=color,
                )
            ]
        }
    if isinstance(solid, scene.Box):
        x, y = solid.center
        q = (math.cos(solid.yaw / 2), 0.0, 0.0, math.sin(solid.yaw / 2))
        return {
            "cubes": [
                CubePrimitive(
                    pose=_pose(x, y, solid.height / 2, q),
                    size=_vec(solid.length, solid.width, solid.height),
                    color=color,
                )
            ]
        }
    points = [_point(*p) for p in solid.edges().reshape(-1, 3)]
    return {
        "lines": [
            LinePrimitive(
                type=LinePrimitiveLineType.LineList,
                pose=_pose(0, 0, 0),
                thickness=0.02,
                scale_invariant=False,
                points=points,
                color=color,
            )
        ]
    }


def _log_obstacles(channel: Any, run: RunData) -> None:
    from foxglove.messages import SceneEntity, SceneUpdate

    entities = []
    for obstacle in run.obstacles:
        parts: dict[str, list[Any]] = {}
        for solid in scene.obstacle_solids(obstacle):
            for kind, items in _solid_primitives(solid).items():
                parts.setdefault(kind, []).extend(items)
        entities.append(
            SceneEntity(
                timestamp=_stamp(run.t[0]),
                frame_id="world",
                id=f"obstacle/{obstacle.name}",
                frame_locked=False,
                metadata=[],
                **cast(dict[str, Any], parts),
            )
        )
    channel.log(SceneUpdate(entities=entities), log_time=ns(run.t[0]))


def _line(points: np.ndarray, rgb: scene.Rgb, z: float, thickness: float = 0.01) -> Any:
    from foxglove.messages import LinePrimitive, LinePrimitiveLineType

    return LinePrimitive(
        type=LinePrimitiveLineType.LineStrip,
        pose=_pose(0, 0, 0),
        thickness=thickness,
        scale_invariant=False,
        points=[_point(p[0], p[1], z) for p in points if np.isfinite(p).all()],
        color=_color(rgb),
    )


def _paths(run: RunData) -> Any:
    from foxglove.messages import SceneEntity, SceneUpdate

    step = max(1, run.n // 2000)
    lines = [
        _line(run.com[::step, :2], scene.COM_COLOR, 0.001),
        _line(run.zmp[::step], scene.ZMP_COLOR, 0.001, 0.005),
    ]
    lines += [_line(p.positions[::step], scene.PERSON_COLOR, 0.001) for p in run.people]
    return SceneUpdate(
        entities=[
            SceneEntity(
                timestamp=_stamp(run.t[0]),
                frame_id="world",
                id="paths",
                frame_locked=False,
                metadata=[],
                lines=lines,
            )
        ]
    )


def _log_people(channel: Any, run: RunData) -> None:
    from foxglove.messages import (
        CylinderPrimitive,
        SceneEntity,
        SceneEntityDeletion,
        SceneEntityDeletionType,
        SceneUpdate,
    )

    for i, t in enumerate(run.t):
        entities, deletions = [], []
        for person in run.people:
            x, y = person.positions[i]
            ident = f"person/{person.name}"
            if not (math.isfinite(x) and math.isfinite(y)):
                deletions.append(
                    SceneEntityDeletion(
                        timestamp=_stamp(t), type=SceneEntityDeletionType.MatchingId, id=ident
                    )
                )
                continue
            d = 2.0 * person.radius
            entities.append(
                SceneEntity(
                    timestamp=_stamp(t),
                    frame_id="world",
                    id=ident,
                    frame_locked=False,
                    metadata=[],
                    cylinders=[
                        CylinderPrimitive(
                            pose=_pose(x, y, person.height / 2),
                            size=_vec(d, d, person.height),
                            bottom_scale=1.0,
                            top_scale=1.0,
                            color=_color(scene.PERSON_COLOR, 0.8),
                        )
                    ],
                )
            )
        channel.log(SceneUpdate(entities=entities, deletions=deletions), log_time=ns(t))


def _log_balance(channel: Any, run: RunData) -> None:
    from foxglove.messages import SceneEntity, SceneUpdate, SpherePrimitive

    xi = capture_point(run.com, run.com_vel)
    for i, t in enumerate(run.t):
        spheres = [
            SpherePrimitive(
                pose=_pose(*run.com[i]), size=_vec(0.04, 0.04, 0.04), color=_color(scene.COM_COLOR)
            ),
            SpherePrimitive(
                pose=_pose(run.zmp[i, 0], run.zmp[i, 1], 0.0),
                size=_vec(0.025, 0.025, 0.025),
                color=_color(scene.ZMP_COLOR),
            ),
            SpherePrimitive(
                pose=_pose(xi[i, 0], xi[i, 1], 0.0),
                size=_vec(0.025, 0.025, 0.025),
                color=_color(scene.CAPTURE_POINT_COLOR),
            ),
        ]
        channel.log(
            SceneUpdate(
                entities=[
                    SceneEntity(
                        timestamp=_stamp(t),
                        frame_id="world",
                        id="balance",
                        frame_locked=False,
                        metadata=[],
                        spheres=spheres,
                    )
                ]
            ),
            log_time=ns(t),
        )


def _state_changes(run: RunData) -> list[int]:
    """Sample indices where the supervisor's state changes (the first sample included)."""
    if run.supervisor is None:
        return [0]
    s = run.supervisor.state
    return [0, *(np.flatnonzero(s[1:] != s[:-1]) + 1).tolist()]


def _log_areas(channel: Any, run: RunData, areas: tuple[scene.SafetyArea, ...]) -> None:
    from foxglove.messages import LinePrimitive, LinePrimitiveLineType, SceneEntity, SceneUpdate

    for i in _state_changes(run):
        state = run.supervisor.state_name(i) if run.supervisor is not None else ""
        rgb = scene.state_color(state)
        lines = [
            LinePrimitive(
                type=LinePrimitiveLineType.LineLoop,
                pose=_pose(0, 0, 0.003),
                thickness=0.015,
                scale_invariant=False,
                points=[_point(p[0], p[1], 0.0) for p in scene.circle(a.radius)],
                color=_color(rgb, 0.9 if k == 0 else 0.5),
            )
            for k, a in enumerate(areas)
        ]
        entity = SceneEntity(
            timestamp=_stamp(run.t[i]),
            frame_id="base_footprint",
            id="safety_areas",
            frame_locked=True,
            metadata=_metadata({"state": state, **{a.name: f"{a.radius:g}" for a in areas}}),
            lines=lines,
        )
        channel.log(SceneUpdate(entities=[entity]), log_time=ns(run.t[i]))


def _metadata(values: dict[str, str]) -> list[Any]:
    from foxglove.messages import KeyValuePair

    return [KeyValuePair(key=k, value=v) for k, v in values.items()]


def _log_events(channel: Any, run: RunData) -> None:
    from foxglove.messages import Log, LogLevel

    assert run.supervisor is not None
    for e in run.supervisor.transitions:
        behavior = f" ({e.behavior})" if e.behavior else ""
        channel.log(
            Log(
                timestamp=_stamp(e.time),
                level=LogLevel.Warning if e.to_state == "stopping" else LogLevel.Info,
                message=f"{e.from_state} -> {e.to_state}{behavior}: {e.cause}",
                name="supervisor",
                file="",
                line=0,
            ),
            log_time=ns(e.time),
        )


def scalar_message(run: RunData, i: int, xi: np.ndarray) -> dict[str, Any]:
    """The ``/scalars`` message of sample ``i``: series named ``a.b`` nested as ``{a: {b}}``,
    with ``capture_point`` {x, y}; non-finite values are null."""
    out: dict[str, Any] = {"capture_point": {"x": float(xi[i, 0]), "y": float(xi[i, 1])}}
    for name, series in run.scalars.items():
        head, _, tail = name.partition(".")
        value = finite_or_none(float(series[i]))
        if tail:
            out.setdefault(head, {})[tail] = value
        else:
            out[head] = value
    return out


def _log_scalars(run: RunData, ctx: Any) -> None:
    from foxglove import Channel

    channel = Channel("/scalars", message_encoding="json", context=ctx)
    xi = capture_point(run.com, run.com_vel)
    for i, t in enumerate(run.t):
        channel.log(scalar_message(run, i, xi), log_time=ns(t))


def _log_joints(channel: Any, run: RunData) -> None:
    from foxglove.messages import JointState, JointStates

    from coexistence.export.skeleton import hinge_joint_names

    assert run.q is not None
    names = hinge_joint_names(run.robot, run.q.shape[1])
    if len(names) != run.q.shape[1] - 7:
        raise ParameterError(f"{len(names)} hinges for q with {run.q.shape[1] - 7} angles")
    for i, t in enumerate(run.t):
        joints = [
            JointState(name=n, position=float(v)) for n, v in zip(names, run.q[i, 7:], strict=True)
        ]
        channel.log(JointStates(timestamp=_stamp(t), joints=joints), log_time=ns(t))


def _log_video(channel: Any, video: Video) -> None:
    from foxglove.messages import CompressedImage

    for t, jpeg in video.jpeg_frames():
        channel.log(
            CompressedImage(timestamp=_stamp(t), frame_id="video", data=jpeg, format="jpeg"),
            log_time=ns(t),
        )
