"""A run as a Rerun recording (``.rrd``), written by ``rerun-sdk`` (the ``[rerun]`` extra).

Timeline ``time``: the run's time ``t`` (s, a duration). Entities (world frame, m):

| entity | archetype | rows |
| --- | --- | --- |
| ``world/base`` | Transform3D | one per sample (reduced model: the CoM's ground point) |
| ``world/footprint`` | Transform3D | one per sample: ground point and heading of the base |
| ``world/footprint/safety_areas`` | LineStrips3D | t = 0, each state change (its colour) |
| ``world/footsteps`` | Boxes3D | one per touch-down: every footstep so far |
| ``world/com``, ``world/zmp``, ``world/capture_point`` | Points3D | one per sample |
| ``world/people/<name>`` | Points3D | one per sample where the person is present |
| ``world/obstacles`` | Cylinders3D / Boxes3D / LineStrips3D | static |
| ``supervisor/state`` | TextLog | one per sample where the state changes (and the first) |
| ``supervisor/state_index`` | Scalars | one per sample |
| ``scalars/<name>`` | Scalars | one per sample (``a.b`` -> ``scalars/a/b``; NaN where not finite) |
| ``joints/<name>`` | Scalars | one per sample, full body (rad) |
| ``video`` | EncodedImage | one per frame of ``video.mp4`` (JPEG), if any |
"""

from __future__ import annotations

import uuid
from pathlib import Path

import numpy as np

from coexistence.errors import CoexistenceError
from coexistence.export import scene
from coexistence.export.derived import base_pose, capture_point, footprint, support_feet
from coexistence.export.run_data import RunData
from coexistence.export.video import run_video


def rerun_available() -> bool:
    """Whether ``rerun-sdk`` is installed."""
    import importlib.util

    return importlib.util.find_spec("rerun") is not None


def write_rerun(run: RunData, path: str | Path) -> Path:
    """Write ``run`` to the Rerun file ``path`` (overwritten); returns the path.

    Raises:
        CoexistenceError: ``rerun-sdk`` is not installed (``pip install 'coexistence[rerun]'``).
    """
    if not rerun_available():
        raise CoexistenceError("the rerun format needs rerun-sdk: pip install 'coexistence[rerun]'")
    import rerun as rr

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    # a new recording id per file: the viewer merges recordings that share one
    rec = rr.RecordingStream("coexistence", recording_id=str(uuid.uuid4()))
    rec.save(out)
    time = rr.TimeColumn("time", duration=run.t)
    feet = support_feet(run.t, run.footsteps)
    base = base_pose(run.com, feet, run.q)
    ground = footprint(base)

    def columns(entity: str, cols: object, rows: np.ndarray | None = None) -> None:
        index = time if rows is None else rr.TimeColumn("time", duration=run.t[rows])
        rec.send_columns(entity, indexes=[index], columns=cols)  # type: ignore[arg-type]

    columns(
        "world/base",
        rr.Transform3D.columns(translation=base[:, :3], quaternion=base[:, [4, 5, 6, 3]]),
    )
    yaw = ground[:, 2]
    columns(
        "world/footprint",
        rr.Transform3D.columns(
            translation=np.column_stack([ground[:, :2], np.zeros(run.n)]),
            quaternion=np.column_stack(
                [np.zeros(run.n), np.zeros(run.n), np.sin(yaw / 2), np.cos(yaw / 2)]
            ),
        ),
    )
    xi = capture_point(run.com, run.com_vel)
    for entity, points, rgb in (
        ("world/com", run.com, scene.COM_COLOR),
        ("world/zmp", np.column_stack([run.zmp, np.zeros(run.n)]), scene.ZMP_COLOR),
        ("world/capture_point", np.column_stack([xi, np.zeros(run.n)]), scene.CAPTURE_POINT_COLOR),
    ):
        columns(entity, rr.Points3D.columns(positions=points))
        rec.log(entity, rr.Points3D.from_fields(colors=[_rgb8(rgb)], radii=[0.02]), static=True)
    for person in run.people:
        present = np.flatnonzero(np.all(np.isfinite(person.positions), axis=1))
        if present.size == 0:
            continue
        entity = f"world/people/{person.name}"
        positions = np.column_stack([person.positions[present], np.zeros(present.size)])
        columns(entity, rr.Points3D.columns(positions=positions), present)
        rec.log(
            entity,
            rr.Points3D.from_fields(colors=[_rgb8(scene.PERSON_COLOR)], radii=[person.radius]),
            static=True,
        )
    order = np.argsort(run.footsteps[:, 0], kind="stable")
    steps = run.footsteps[order]
    for j in range(len(steps)):
        so_far = steps[: j + 1]
        rec.set_time("time", duration=max(float(steps[j, 0]), float(run.t[0])))
        rec.log(
            "world/footsteps",
            rr.Boxes3D(
                centers=np.column_stack([so_far[:, 1:3], np.full(j + 1, 0.002)]),
                half_sizes=[(run.foot.length / 2, run.foot.width / 2, 0.002)] * (j + 1),
                rotation_axis_angles=[
                    rr.RotationAxisAngle(axis=(0, 0, 1), radians=y) for y in so_far[:, 3]
                ],
                colors=[
                    _rgb8(scene.LEFT_FOOT_COLOR if s > 0 else scene.RIGHT_FOOT_COLOR)
                    for s in so_far[:, 4]
                ],
            ),
        )
    _obstacles(rec, run)
    areas = scene.safety_areas(run.thresholds)
    changes = [0]
    if run.supervisor is not None:
        s = run.supervisor.state
        changes += (np.flatnonzero(s[1:] != s[:-1]) + 1).tolist()
    for i in changes:
        state = run.supervisor.state_name(i) if run.supervisor is not None else ""
        rec.set_time("time", duration=float(run.t[i]))
        if areas:
            rec.log(
                "world/footprint/safety_areas",
                rr.LineStrips3D(
                    [
                        np.column_stack([c, np.zeros(len(c))])
                        for c in (
                            np.vstack([r, r[:1]]) for r in (scene.circle(a.radius) for a in areas)
                        )
                    ],
                    colors=[_rgb8(scene.state_color(state))] * len(areas),
                    labels=[a.name for a in areas],
                ),
            )
        if run.supervisor is not None:
            behaviors = ", ".join(run.supervisor.active_behaviors(i))
            rec.log("supervisor/state", rr.TextLog(f"{state} {behaviors}".strip()))
    if run.supervisor is not None:
        columns(
            "supervisor/state_index", rr.Scalars.columns(scalars=run.supervisor.state.astype(float))
        )
    for name, series in run.scalars.items():
        columns("scalars/" + name.replace(".", "/"), rr.Scalars.columns(scalars=series))
    if run.q is not None:
        from coexistence.export.skeleton import hinge_joint_names

        for j, name in enumerate(hinge_joint_names(run.robot, run.q.shape[1])):
            columns(f"joints/{name}", rr.Scalars.columns(scalars=run.q[:, 7 + j]))
    video = run_video(run)
    if video is not None:
        for t, jpeg in video.jpeg_frames():
            rec.set_time("time", duration=t)
            rec.log("video", rr.EncodedImage(contents=jpeg, media_type="image/jpeg"))
    rec.flush()
    rec.disconnect()
    return out


def _rgb8(rgb: scene.Rgb) -> tuple[int, int, int]:
    return (round(255 * rgb[0]), round(255 * rgb[1]), round(255 * rgb[2]))


def _obstacles(rec: object, run: RunData) -> None:
    import rerun as rr

    cylinders: list[scene.Cylinder] = []
    boxes: list[scene.Box] = []
    lines: list[np.ndarray] = []
    for obstacle in run.obstacles:
        for solid in scene.obstacle_solids(obstacle):
            if isinstance(solid, scene.Cylinder):
                cylinders.append(solid)
            elif isinstance(solid, scene.Box):
                boxes.append(solid)
            else:
                lines.extend(solid.edges())
    color = _rgb8(scene.OBSTACLE_COLOR)
    log = rec.log  # type: ignore[attr-defined]
    if cylinders:
        log(
            "world/obstacles/cylinders",
            rr.Cylinders3D(
                lengths=[c.height for c in cylinders],
                radii=[c.radius for c in cylinders],
                centers=[(c.center[0], c.center[1], c.height / 2) for c in cylinders],
                colors=[color] * len(cylinders),
            ),
            static=True,
        )
    if boxes:
        log(
            "world/obstacles/boxes",
            rr.Boxes3D(
                centers=[(b.center[0], b.center[1], b.height / 2) for b in boxes],
                half_sizes=[(b.length / 2, b.width / 2, b.height / 2) for b in boxes],
                rotation_axis_angles=[
                    rr.RotationAxisAngle(axis=(0, 0, 1), radians=b.yaw) for b in boxes
                ],
                colors=[color] * len(boxes),
            ),
            static=True,
        )
    if lines:
        log(
            "world/obstacles/prisms",
            rr.LineStrips3D(lines, colors=[color] * len(lines)),
            static=True,
        )
