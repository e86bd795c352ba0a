"""Measured hand contact force (the force input of the manipulation task generator's force
limit, thesis sec. 6.3, and of add contact, sec. 6.4).

The normal forces of MuJoCo's contacts (``mj_contactForce``, the first component in the
contact frame, whose x axis is the contact normal) between the geoms of a hand's subtree and
the given geoms are summed; the point is their force-weighted mean.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.errors import UnknownChoiceError
from coexistence.plants.mujoco.simulation import FullBodySimulation

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class HandContact:
    """The contact of a hand now.

    Attributes:
        normal_force: sum of the contact normal forces (N), >= 0; 0 without contact.
        force: the total contact force on the hand (N, world), shape (3,).
        point: force-weighted mean contact point (m, world), shape (3,); NaN without contact.
        geom: id of the geom of the strongest contact (the touched one), None without contact.
    """

    normal_force: float
    force: FloatArray
    point: FloatArray
    geom: int | None

    @property
    def in_contact(self) -> bool:
        """Some contact pushes on the hand."""
        return self.geom is not None


def subtree_geoms(model: mujoco.MjModel, body: int) -> frozenset[int]:
    """Ids of the geoms of ``body`` and of its descendants."""
    out = set()
    for g in range(model.ngeom):
        b = int(model.geom_bodyid[g])
        while b > 0 and b != body:
            b = int(model.body_parentid[b])
        if b == body:
            out.add(g)
    return frozenset(out)


_SUBTREES: dict[tuple[int, int], tuple[mujoco.MjModel, frozenset[int], NDArray[np.bool_]]] = {}
_SUBTREES_SIZE = 16


def _subtree(model: mujoco.MjModel, body: int) -> tuple[frozenset[int], NDArray[np.bool_]]:
    """:func:`subtree_geoms` of ``body`` as a set and as a mask (ngeom,) (kept per model)."""
    entry = _SUBTREES.get((id(model), body))
    if entry is None or entry[0] is not model:
        geoms = subtree_geoms(model, body)
        if len(_SUBTREES) >= _SUBTREES_SIZE:
            _SUBTREES.pop(next(iter(_SUBTREES)))
        mask = np.zeros(model.ngeom, dtype=bool)
        mask[list(geoms)] = True
        entry = (model, geoms, mask)
        _SUBTREES[(id(model), body)] = entry
    return entry[1], entry[2]


_BODY_IDS: dict[tuple[int, str], tuple[mujoco.MjModel, int]] = {}


def _body_id(model: mujoco.MjModel, name: str) -> int:
    """``mj_name2id`` of body ``name`` (-1: none), kept per model."""
    entry = _BODY_IDS.get((id(model), name))
    if entry is None or entry[0] is not model:
        if len(_BODY_IDS) >= _SUBTREES_SIZE:
            _BODY_IDS.pop(next(iter(_BODY_IDS)))
        entry = (model, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name))
        _BODY_IDS[(id(model), name)] = entry
    return entry[1]


_NO_POINT = np.full(3, np.nan)
"""The contact point of no contact."""


def hand_contact_force(
    simulation: FullBodySimulation, hand_body: str, geoms: Iterable[int] | None = None
) -> HandContact:
    """The contact of the geoms of ``hand_body``'s subtree (the body holding the hand site,
    MuJoCo name) with ``geoms`` (ids; None: with anything) now (after the last physics
    step)."""
    model, data = simulation.model, simulation.data
    body = _body_id(model, hand_body)
    if body < 0:
        names = [model.body(i).name for i in range(model.nbody)]
        raise UnknownChoiceError("hand body", hand_body, names)
    hand, on_hand = _subtree(model, body)
    others = None if geoms is None else frozenset(int(g) for g in geoms)
    wrench = np.zeros(6)
    total = np.zeros(3)
    weighted = np.zeros(3)
    normal_sum = 0.0
    best, best_force = None, 0.0
    pairs = data.contact.geom  # (ncon, 2)
    # the contacts with exactly one geom on the hand (the others are skipped below anyway)
    touching = on_hand[pairs[:, 0]] != on_hand[pairs[:, 1]]
    for i in np.flatnonzero(touching).tolist():
        c = data.contact[i]
        g1, g2 = int(c.geom1), int(c.geom2)
        if g1 in hand and (others is None or g2 in others) and g2 not in hand:
            other, sign = g2, -1.0  # the frame's normal points from geom1 to geom2
        elif g2 in hand and (others is None or g1 in others) and g1 not in hand:
            other, sign = g1, 1.0
        else:
            continue
        mujoco.mj_contactForce(model, data, i, wrench)
        normal = float(wrench[0])
        if normal <= 0.0:
            continue
        frame = c.frame.reshape(3, 3)  # rows: normal, tangent 1, tangent 2 (world)
        total += sign * (frame.T @ wrench[:3])
        normal_sum += normal
        weighted += normal * c.pos
        if normal > best_force:
            best, best_force = other, normal
    point = weighted / normal_sum if normal_sum > 0.0 else _NO_POINT.copy()
    return HandContact(normal_sum, total, point, best)
