"""A URDF reduced to the kinematic tree MuJoCo needs: moving bodies only.

Fixed joints (and joints listed as welded) are removed: a fixed child link's inertia is merged
into its nearest moving ancestor (parallel-axis theorem), and massless fixed links can be kept
as sites. Every pose is expressed in the frame of the body that holds it.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of URDF roll-pitch-yaw angles (rad): ``Rz(y) Ry(p) Rx(r)``."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def transform(xyz: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Homogeneous transform (4, 4) from a translation (3,) and a rotation (3, 3)."""
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = xyz
    return t


def matrix_to_quat(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (3, 3), w >= 0."""
    m = rotation
    w = np.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2.0
    x = np.sqrt(max(0.0, 1.0 + m[0, 0] - m[1, 1] - m[2, 2])) / 2.0
    y = np.sqrt(max(0.0, 1.0 - m[0, 0] + m[1, 1] - m[2, 2])) / 2.0
    z = np.sqrt(max(0.0, 1.0 - m[0, 0] - m[1, 1] + m[2, 2])) / 2.0
    x = np.copysign(x, m[2, 1] - m[1, 2])
    y = np.copysign(y, m[0, 2] - m[2, 0])
    z = np.copysign(z, m[1, 0] - m[0, 1])
    q = np.array([w, x, y, z])
    return q / np.linalg.norm(q)


@dataclass(frozen=True)
class Inertia:
    """Rigid-body inertia: mass (kg), CoM (3,) (m) and inertia (3, 3) about the CoM (kg m^2),
    both expressed in the frame of the body that holds it."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    def moved(self, t: np.ndarray) -> Inertia:
        """The same inertia expressed in a parent frame, ``t`` (4, 4) = parent <- this frame."""
        rot = t[:3, :3]
        return Inertia(self.mass, rot @ self.com + t[:3, 3], rot @ self.inertia @ rot.T)


def combine(parts: list[Inertia]) -> Inertia:
    """Sum of rigid inertias expressed in one frame (parallel-axis theorem)."""
    mass = sum(p.mass for p in parts)
    if mass <= 0.0:
        return Inertia(0.0, np.zeros(3), np.zeros((3, 3)))
    com = np.sum([p.mass * p.com for p in parts], axis=0) / mass
    inertia = np.zeros((3, 3))
    for p in parts:
        d = p.com - com
        inertia += p.inertia + p.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return Inertia(mass, com, inertia)


@dataclass
class Body:
    """A moving body of the reduced tree.

    ``pose`` (4, 4) is the body frame in its parent body's frame; ``joint`` is ``None`` for the
    root. ``sites`` maps a site name to its pose (4, 4) in this body's frame; ``links`` maps each
    URDF link merged into this body to its pose (4, 4) in this body's frame.
    """

    name: str
    pose: np.ndarray
    joint: Joint | None
    inertia: Inertia
    children: list[Body] = field(default_factory=list)
    sites: dict[str, np.ndarray] = field(default_factory=dict)
    links: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass(frozen=True)
class Joint:
    """A URDF revolute joint: axis (3,) in the child frame, limits (rad), effort (N m)."""

    name: str
    axis: np.ndarray
    lower: float
    upper: float
    effort: float
    velocity: float


@dataclass(frozen=True)
class _UrdfJoint:
    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    effort: float
    velocity: float


def _origin(element: ET.Element | None) -> np.ndarray:
    if element is None:
        return np.eye(4)
    xyz = np.array(element.get("xyz", "0 0 0").split(), dtype=float)
    rpy = np.array(element.get("rpy", "0 0 0").split(), dtype=float)
    return transform(xyz, rpy_matrix(rpy))


def _link_inertia(link: ET.Element) -> Inertia:
    inertial = link.find("inertial")
    if inertial is None:
        return Inertia(0.0, np.zeros(3), np.zeros((3, 3)))
    mass_el, tensor_el = inertial.find("mass"), inertial.find("inertia")
    assert mass_el is not None and tensor_el is not None
    mass = float(mass_el.get("value", "0"))
    g = {k: float(tensor_el.get(k, "0")) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    tensor = np.array(
        [
            [g["ixx"], g["ixy"], g["ixz"]],
            [g["ixy"], g["iyy"], g["iyz"]],
            [g["ixz"], g["iyz"], g["izz"]],
        ]
    )
    return Inertia(mass, np.zeros(3), tensor).moved(_origin(inertial.find("origin")))


def reduce_urdf(
    path: Path,
    *,
    weld: Collection[str] = (),
    sites: Mapping[str, str] | None = None,
    root_name: str | None = None,
    min_mass: float = 1e-6,
) -> Body:
    """Parse ``path`` into the tree of moving bodies.

    Args:
        path: the URDF file (meshes are never read).
        weld: names of revolute joints to treat as fixed (e.g. fingers), at angle 0.
        sites: site name -> URDF link name; the link's frame becomes a site of the body it is
            merged into.
        root_name: name of the root body (default: the URDF root link's name).
        min_mass: links lighter than this (kg) contribute no inertia.
    """
    root_el = ET.parse(path).getroot()
    links = {link.get("name", ""): link for link in root_el.findall("link")}
    joints: list[_UrdfJoint] = []
    for el in root_el.findall("joint"):
        limit = el.find("limit")
        axis_el = el.find("axis")
        parent_el, child_el = el.find("parent"), el.find("child")
        assert parent_el is not None and child_el is not None
        joints.append(
            _UrdfJoint(
                name=el.get("name", ""),
                kind=el.get("type", "fixed"),
                parent=parent_el.get("link", ""),
                child=child_el.get("link", ""),
                origin=_origin(el.find("origin")),
                axis=np.array(
                    (axis_el.get("xyz", "1 0 0") if axis_el is not None else "1 0 0").split(),
                    dtype=float,
                ),
                lower=float(limit.get("lower", "0")) if limit is not None else 0.0,
                upper=float(limit.get("upper", "0")) if limit is not None else 0.0,
                effort=float(limit.get("effort", "0")) if limit is not None else 0.0,
                velocity=float(limit.get("velocity", "0")) if limit is not None else 0.0,
            )
        )
    children: dict[str, list[_UrdfJoint]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)
    child_links = {j.child for j in joints}
    roots = [name for name in links if name not in child_links]
    assert len(roots) == 1, roots
    site_of_link = {link: site for site, link in (sites or {}).items()}

    parts: dict[str, list[Inertia]] = {}

    def visit(link: str, body: Body, t_body_link: np.ndarray) -> None:
        body.links[link] = t_body_link
        inertia = _link_inertia(links[link])
        if inertia.mass >= min_mass:
            parts[body.name].append(inertia.moved(t_body_link))
        if link in site_of_link:
            body.sites[site_of_link[link]] = t_body_link
        for j in children.get(link, []):
            t = t_body_link @ j.origin
            if j.kind == "fixed" or j.name in weld:
                visit(j.child, body, t)
                continue
            if j.kind not in ("revolute", "continuous"):
                raise ValueError(f"unsupported joint type {j.kind!r} for {j.name}")
            axis = j.axis / np.linalg.norm(j.axis)
            child = Body(
                name=j.child,
                pose=t,
                joint=Joint(j.name, axis, j.lower, j.upper, j.effort, j.velocity),
                inertia=Inertia(0.0, np.zeros(3), np.zeros((3, 3))),
            )
            body.children.append(child)
            parts[child.name] = []
            visit(j.child, child, np.eye(4))

    root = Body(
        name=root_name or roots[0],
        pose=np.eye(4),
        joint=None,
        inertia=Inertia(0.0, np.zeros(3), np.zeros((3, 3))),
    )
    parts[root.name] = []
    visit(roots[0], root, np.eye(4))

    def finish(body: Body) -> None:
        body.inertia = combine(parts[body.name])
        for c in body.children:
            finish(c)

    finish(root)
    return root


def iter_bodies(body: Body) -> list[Body]:
    """The bodies of the tree, depth first, parents before children."""
    out = [body]
    for c in body.children:
        out.extend(iter_bodies(c))
    return out
