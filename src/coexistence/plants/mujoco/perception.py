"""Perception inputs computed from the scene: distances to people/obstacles, unexpected
contacts.

Distances are the minimum distance between any robot geom and the object's geom
(``mj_geomDistance``, negative when penetrating), clipped at ``max_distance``; this is the
thesis's d_uo for each object. An unexpected contact is any contact between a robot geom and
something other than the floor under its feet: a person, an obstacle, or the floor touched by
a non-foot body. Its location says whether it is on the upper body (not moved by a leg joint).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.perception.sample_clock import CLOCK_TOLERANCE, next_sample_time
from coexistence.plants.mujoco.scene import FullBodyScene

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class UnexpectedContact:
    """One unexpected contact.

    Attributes:
        robot_body: name of the robot body touched.
        other: name of what it touches (``floor``, ``person_<name>``, ``obstacle_<name>``).
        position: contact point (m, world), shape (3,).
        upper_body: the robot body is not moved by any leg joint.
    """

    robot_body: str
    other: str
    position: FloatArray
    upper_body: bool


def distances(
    scene: FullBodyScene, data: mujoco.MjData, *, max_distance: float = 10.0
) -> dict[str, float]:
    """Minimum robot-to-object distance (m) for every person and obstacle, by name."""
    out: dict[str, float] = {}
    fromto = np.zeros(6)
    objects = {**scene.person_geoms, **scene.obstacle_geoms}
    for name, geom in objects.items():
        best = max_distance
        for g in scene.robot_geoms:
            d = mujoco.mj_geomDistance(scene.model, data, int(g), geom, max_distance, fromto)
            best = min(best, d)
        out[name] = float(best)
    return out


def unexpected_contacts(scene: FullBodyScene, data: mujoco.MjData) -> list[UnexpectedContact]:
    """The current unexpected contacts (see the module docstring), in MuJoCo's contact
    order."""
    if data.ncon == 0:
        return []
    model = scene.model
    pairs = data.contact.geom  # (ncon, 2)
    robot = scene.robot_geom_mask
    first = robot[pairs[:, 0]]
    mixed = first != robot[pairs[:, 1]]  # exactly one geom of the robot
    out = []
    for i in np.flatnonzero(mixed).tolist():
        g1, g2 = int(pairs[i, 0]), int(pairs[i, 1])
        mine, other = (g1, g2) if first[i] else (g2, g1)
        if other == scene.floor_geom and mine in scene.foot_geoms:
            continue
        body = int(model.geom_bodyid[mine])
        out.append(
            UnexpectedContact(
                robot_body=model.body(body).name,
                other=model.geom(other).name,
                position=data.contact.pos[i].copy(),
                upper_body=body not in scene.lower_body_bodies,
            )
        )
    return out


@dataclass(frozen=True)
class PerceptionSample:
    """What the robot perceives at ``time`` (s), from the scene ``latency`` s earlier.

    Attributes:
        time: when the sample is in force (s).
        seen_at: the scene time it describes (s), ``time - latency`` or later.
        distances: perceived robot-to-object distance (m) per object, in the order of
            :attr:`ScenePerception.names`, shape (o,) (true distance + noise, clipped at 0
            below and ``max_distance`` above).
        true_distances: the same without noise, shape (o,).
        d_uo: perceived distance to the closest unexpected object (m); ``max_distance`` with
            none in range.
        d_uo_rate: its rate of change between the last two samples (m/s); 0 for the first.
        contacts: unexpected contacts of the described scene (with their location).
    """

    time: float
    seen_at: float
    distances: FloatArray
    true_distances: FloatArray
    d_uo: float
    d_uo_rate: float
    contacts: tuple[UnexpectedContact, ...]


class ScenePerception:
    """Perception of a full-body scene: distances to every person and obstacle
    (:func:`distances`) and the unexpected contacts, sampled at ``rate`` and reported
    ``latency`` later with Gaussian noise ``noise_std`` on each distance (the parameters of
    :class:`coexistence.sim.perception.PerceptionSection`). Mutable (sample queue, noise
    generator).

    Args:
        scene: the scene; unexpected: names of the objects counted in d_uo (people and
            unmapped obstacles).
        rate: sampling rate (Hz); latency (s); noise_std (m); max_distance: sensing range (m);
            seed: of the noise generator.
    """

    def __init__(
        self,
        scene: FullBodyScene,
        *,
        unexpected: frozenset[str],
        rate: float = 30.0,
        latency: float = 0.0,
        noise_std: float = 0.0,
        max_distance: float = 10.0,
        seed: int = 0,
    ) -> None:
        from coexistence.errors import ParameterError, require_positive

        require_positive("perception rate (Hz)", rate)
        require_positive("max_distance (m)", max_distance)
        if latency < 0.0 or noise_std < 0.0:
            raise ParameterError(
                f"latency and noise_std must be >= 0, got {latency} s, {noise_std} m"
            )
        self.scene = scene
        self.names: tuple[str, ...] = (*scene.person_geoms, *scene.obstacle_geoms)
        unknown = set(unexpected) - set(self.names)
        if unknown:
            raise ParameterError(f"unknown objects {sorted(unknown)}; objects: {self.names}")
        self._mask = np.array([n in unexpected for n in self.names], dtype=bool)
        self._period = 1.0 / rate
        self._latency = latency
        self._noise = noise_std
        self._max = max_distance
        self._rng = np.random.default_rng(seed)
        self._queue: list[tuple[float, FloatArray, tuple[UnexpectedContact, ...]]] = []
        self._next = -np.inf
        self._current: PerceptionSample | None = None

    def update(self, data: mujoco.MjData) -> PerceptionSample:
        """Sample the scene of ``data`` if a sample is due, and return the perception in
        force at ``data.time`` (the newest sample at least ``latency`` old; the oldest one
        before that much time has passed)."""
        t = float(data.time)
        if t + CLOCK_TOLERANCE >= self._next:
            d = distances(self.scene, data, max_distance=self._max)
            true = np.array([d[n] for n in self.names], dtype=float)
            self._queue.append((t, true, tuple(unexpected_contacts(self.scene, data))))
            self._next = next_sample_time(t, self._period)
        due = [i for i, (ts, _, _) in enumerate(self._queue) if ts <= t - self._latency + 1e-9]
        index = due[-1] if due else 0
        seen_at, true, contacts = self._queue[index]
        del self._queue[:index]
        current = self._current
        if current is not None and current.seen_at == seen_at:
            return current
        noisy = np.clip(true + self._rng.normal(0.0, self._noise, true.shape), 0.0, self._max)
        d_uo = float(np.min(noisy[self._mask])) if self._mask.any() else self._max
        rate = 0.0
        if current is not None and seen_at > current.seen_at:
            rate = (d_uo - current.d_uo) / (seen_at - current.seen_at)
        self._current = PerceptionSample(t, seen_at, noisy, true, d_uo, rate, contacts)
        return self._current
