"""Write a reduced URDF tree (:mod:`.urdf_tree`) as an MJCF robot file.

Conventions of the written models (shared by every robot of the library):

- a free joint ``root`` on the root body; ``implicitfast`` integrator, 1 ms step;
- one ``position`` actuator per actuated joint, named like the joint;
- robot geoms have ``contype=1 conaffinity=2``: they touch the floor, people and obstacles
  (``contype=2 conaffinity=1``, see :mod:`coexistence.plants.mujoco.scene`) but never each other
  (self-collision off: JVRC-1 collapses with it on);
- geoms with a name ending in ``_sole`` are the feet (boxes); every other robot geom touching
  the floor means the robot fell;
- a keyframe ``stand`` holds the nominal standing posture and its actuator targets.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from coexistence.robots.constants import JointActuator
from coexistence.robots.model_build.urdf_tree import Body, iter_bodies, matrix_to_quat


def _fmt(values: Sequence[float] | np.ndarray) -> str:
    out = []
    for v in np.asarray(values, dtype=float).ravel():
        s = f"{v:.6g}"
        out.append("0" if s in ("-0", "0") else s)
    return " ".join(out)


@dataclass(frozen=True)
class GeomSpec:
    """A primitive geom of one body, in that body's frame (m).

    ``kind`` is ``box`` (size = half extents (3,)), ``capsule`` (size = (radius,), between
    ``fromto`` (6,)), or ``sphere`` (size = (radius,)).
    """

    body: str
    kind: str
    size: tuple[float, ...]
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    fromto: tuple[float, ...] | None = None
    name: str | None = None
    rgba: tuple[float, float, float, float] = (0.7, 0.7, 0.72, 1.0)


@dataclass(frozen=True)
class SiteSpec:
    """An extra site (m, unit quaternion w x y z) of one body, in that body's frame."""

    body: str
    name: str
    pos: tuple[float, float, float]
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class CameraSpec:
    """A camera fixed to a body: it looks along its -z axis, +y up (MuJoCo convention)."""

    body: str
    name: str
    pos: tuple[float, float, float]
    quat: tuple[float, float, float, float]
    fovy: float = 60.0


@dataclass(frozen=True)
class ActuatorGains:
    """Position-servo gains of one joint: ``kp`` (N m/rad), ``kv`` (N m s/rad), optional torque
    limit (N m, the actuator's ``forcerange``), armature (kg m^2), passive damping (N m s/rad),
    and optional rated (continuous) torque (N m) and no-load speed (rad/s) of its motor.

    A model whose actuators all have ``rated_torque`` and ``no_load_speed`` carries them as
    the custom numerics ``actuator_rated_torque`` and ``actuator_no_load_speed`` (nu,), in
    actuator order (read by :mod:`coexistence.plants.mujoco.actuators`)."""

    kp: float
    kv: float
    force_limit: float | None = None
    armature: float = 0.0
    damping: float = 0.0
    rated_torque: float | None = None
    no_load_speed: float | None = None


def actuator_gains(actuator: JointActuator) -> ActuatorGains:
    """The MJCF gains of a robot's :class:`JointActuator` (forcerange = its peak torque)."""
    a = actuator
    return ActuatorGains(kp=a.kp, kv=a.kv, force_limit=a.peak_torque, armature=a.armature,
                         damping=a.damping, rated_torque=a.rated_torque,
                         no_load_speed=a.no_load_speed)  # fmt: skip


@dataclass
class RobotMjcf:
    """Everything the writer needs besides the tree."""

    model_name: str
    root: Body
    root_height: float
    gains: Mapping[str, ActuatorGains]
    geoms: Sequence[GeomSpec]
    extra_sites: Sequence[SiteSpec] = ()
    cameras: Sequence[CameraSpec] = ()
    joint_equalities: Sequence[tuple[str, str]] = ()
    unactuated: frozenset[str] = frozenset()
    header: str = ""
    timestep: float = 0.001
    friction: tuple[float, float, float] = (1.0, 0.02, 0.001)
    keyframes: dict[str, np.ndarray] = field(default_factory=dict)


def joint_names(root: Body) -> list[str]:
    """Names of the hinge joints of the tree, in MuJoCo order (depth first)."""
    return [b.joint.name for b in iter_bodies(root) if b.joint is not None]


def to_xml(robot: RobotMjcf) -> str:
    """The MJCF text of ``robot``."""
    mj = ET.Element("mujoco", model=robot.model_name)
    ET.SubElement(mj, "compiler", angle="radian", autolimits="true")
    ET.SubElement(
        mj, "option", timestep=f"{robot.timestep:g}", integrator="implicitfast", cone="elliptic"
    )
    default = ET.SubElement(mj, "default")
    cls = ET.SubElement(default, "default", {"class": robot.model_name})
    ET.SubElement(
        cls,
        "geom",
        contype="1",
        conaffinity="2",
        condim="3",
        friction=_fmt(robot.friction),
        group="2",
        density="0",
    )
    ET.SubElement(cls, "site", group="4", size="0.005", rgba="1 0 0 0.5")

    geoms_of: dict[str, list[GeomSpec]] = {}
    for g in robot.geoms:
        geoms_of.setdefault(g.body, []).append(g)
    sites_of: dict[str, list[SiteSpec]] = {}
    for s in robot.extra_sites:
        sites_of.setdefault(s.body, []).append(s)
    cams_of: dict[str, list[CameraSpec]] = {}
    for c in robot.cameras:
        cams_of.setdefault(c.body, []).append(c)
    known = {b.name for b in iter_bodies(robot.root)}
    for name in [*geoms_of, *sites_of, *cams_of]:
        if name not in known:
            raise ValueError(f"unknown body {name!r}; bodies: {sorted(known)}")

    world = ET.SubElement(mj, "worldbody")

    def emit(body: Body, parent: ET.Element, is_root: bool) -> None:
        attrs = {"name": body.name}
        if is_root:
            attrs["pos"] = _fmt([0.0, 0.0, robot.root_height])
            attrs["childclass"] = robot.model_name
        else:
            attrs["pos"] = _fmt(body.pose[:3, 3])
            quat = matrix_to_quat(body.pose[:3, :3])
            if not np.allclose(quat, [1, 0, 0, 0]):
                attrs["quat"] = _fmt(quat)
        el = ET.SubElement(parent, "body", attrs)
        if is_root:
            ET.SubElement(el, "freejoint", name="root")
        inertia = body.inertia
        t = inertia.inertia
        ET.SubElement(
            el,
            "inertial",
            pos=_fmt(inertia.com),
            mass=f"{inertia.mass:.6g}",
            fullinertia=_fmt([t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[0, 2], t[1, 2]]),
        )
        if body.joint is not None:
            j = body.joint
            jg = robot.gains[j.name]
            jattrs = {
                "name": j.name,
                "axis": _fmt(j.axis),
                "range": _fmt([j.lower, j.upper]),
            }
            if jg.armature > 0.0:
                jattrs["armature"] = f"{jg.armature:g}"
            if jg.damping > 0.0:
                jattrs["damping"] = f"{jg.damping:g}"
            ET.SubElement(el, "joint", jattrs)
        for g in geoms_of.get(body.name, []):
            gattrs = {"type": g.kind, "size": _fmt(g.size), "rgba": _fmt(g.rgba)}
            if g.name:
                gattrs = {"name": g.name, **gattrs}
            if g.fromto is not None:
                gattrs["fromto"] = _fmt(g.fromto)
            elif any(g.pos):
                gattrs["pos"] = _fmt(g.pos)
            ET.SubElement(el, "geom", gattrs)
        for name, pose in sorted(body.sites.items()):
            sattrs = {"name": name, "pos": _fmt(pose[:3, 3])}
            quat = matrix_to_quat(pose[:3, :3])
            if not np.allclose(quat, [1, 0, 0, 0]):
                sattrs["quat"] = _fmt(quat)
            ET.SubElement(el, "site", sattrs)
        for s in sites_of.get(body.name, []):
            sattrs = {"name": s.name, "pos": _fmt(s.pos)}
            if s.quat != (1.0, 0.0, 0.0, 0.0):
                sattrs["quat"] = _fmt(s.quat)
            ET.SubElement(el, "site", sattrs)
        for c in cams_of.get(body.name, []):
            ET.SubElement(
                el,
                "camera",
                name=c.name,
                pos=_fmt(c.pos),
                quat=_fmt(c.quat),
                fovy=f"{c.fovy:g}",
            )
        for child in body.children:
            emit(child, el, False)

    emit(robot.root, world, True)

    if robot.joint_equalities:
        eq = ET.SubElement(mj, "equality")
        for follower, leader in robot.joint_equalities:
            ET.SubElement(
                eq,
                "joint",
                name=f"{follower}_equals_{leader}",
                joint1=follower,
                joint2=leader,
                polycoef="0 1 0 0 0",
            )

    joints = {b.joint.name: b.joint for b in iter_bodies(robot.root) if b.joint is not None}
    actuated_gains = [robot.gains[n] for n in joint_names(robot.root) if n not in robot.unactuated]
    if actuated_gains and all(
        g.rated_torque is not None and g.no_load_speed is not None for g in actuated_gains
    ):
        custom = ET.SubElement(mj, "custom")
        for key, values in (
            ("actuator_rated_torque", [g.rated_torque or 0.0 for g in actuated_gains]),
            ("actuator_no_load_speed", [g.no_load_speed or 0.0 for g in actuated_gains]),
        ):  # every one is given (checked above): "or 0.0" only narrows the type
            ET.SubElement(custom, "numeric", name=key, size=str(len(values)), data=_fmt(values))

    act = ET.SubElement(mj, "actuator")
    for name in joint_names(robot.root):
        if name in robot.unactuated:
            continue
        j, gain = joints[name], robot.gains[name]
        aattrs = {
            "name": name,
            "joint": name,
            "kp": f"{gain.kp:g}",
            "kv": f"{gain.kv:g}",
            "ctrlrange": _fmt([j.lower, j.upper]),
        }
        if gain.force_limit is not None:
            aattrs["forcerange"] = _fmt([-gain.force_limit, gain.force_limit])
        ET.SubElement(act, "position", aattrs)

    if robot.keyframes:
        keys = ET.SubElement(mj, "keyframe")
        actuated = [n for n in joint_names(robot.root) if n not in robot.unactuated]
        names = joint_names(robot.root)
        for key, qpos_raw in robot.keyframes.items():
            qpos = np.round(qpos_raw, 6) + 0.0
            ctrl = [qpos[7 + names.index(n)] for n in actuated]
            ET.SubElement(keys, "key", name=key, qpos=_fmt(qpos), ctrl=_fmt(ctrl))

    ET.indent(mj, space="  ")
    text = ET.tostring(mj, encoding="unicode")
    return (robot.header + "\n" if robot.header else "") + text + "\n"


def write(robot: RobotMjcf, path: Path) -> None:
    """Write the MJCF of ``robot`` to ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(to_xml(robot))
