"""Axis-aligned bounds of a COLLADA (.dae) mesh, with numpy only (no trimesh/pycollada).

Enough for the simple .dae files of JVRC-1: every ``<node>`` with an ``<instance_geometry>`` and
an optional ``<matrix>``; vertex positions from the ``POSITION`` input of each mesh.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

_NS = {"c": "http://www.collada.org/2005/11/COLLADASchema"}


def mesh_vertices(path: Path) -> np.ndarray:
    """All vertex positions (n, 3) of the mesh in its file frame (m)."""
    root = ET.parse(path).getroot()
    geometries: dict[str, np.ndarray] = {}
    for geometry in root.iter(f"{{{_NS['c']}}}geometry"):
        mesh = geometry.find("c:mesh", _NS)
        if mesh is None:
            continue
        vertices = mesh.find("c:vertices", _NS)
        assert vertices is not None
        position = vertices.find('c:input[@semantic="POSITION"]', _NS)
        assert position is not None
        source_id = position.get("source", "#")[1:]
        for source in mesh.findall("c:source", _NS):
            if source.get("id") == source_id:
                array = source.find("c:float_array", _NS)
                assert array is not None and array.text is not None
                geometries[geometry.get("id", "")] = np.array(
                    array.text.split(), dtype=float
                ).reshape(-1, 3)
    points = []
    for node in root.iter(f"{{{_NS['c']}}}node"):
        matrix = node.find("c:matrix", _NS)
        t = np.eye(4)
        if matrix is not None and matrix.text is not None:
            t = np.array(matrix.text.split(), dtype=float).reshape(4, 4)
        for instance in node.findall("c:instance_geometry", _NS):
            p = geometries[instance.get("url", "#")[1:]]
            points.append(p @ t[:3, :3].T + t[:3, 3])
    return np.vstack(points)
