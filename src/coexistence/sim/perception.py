"""Perception from the simulated scene: what the robot's sensors report each control period.

People are footprint discs, obstacles planar shapes (:mod:`coexistence.world.shapes`); the robot
is a disc of ``robot_radius`` around its CoM ground projection (not given: the robot's
``RobotConstants.perception_radius``, filled by ``Scenario.perception_section``). d_uo is the
clearance between the robot's disc and the closest *unexpected* object (people, and obstacles
with ``mapped = false``, which perception reports as inanimate: ``static``), 0 when they
overlap.
Positions are observed at ``rate`` (on the sensor's clock: at the first tick at or after each
multiple of 1/rate) with Gaussian noise ``noise_std`` and a ``latency`` (the
observation of time t is the scene at t - latency). With nothing in range d_uo is the sensing
range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError
from coexistence.perception.sample_clock import CLOCK_TOLERANCE, next_sample_time
from coexistence.safety.inputs import UnexpectedObject
from coexistence.sim.world_spec import Crowd, ObstacleSpec

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PerceptionSection:
    """``[perception]``: sensing model (SI units)."""

    rate: float = 30.0
    noise_std: float = 0.01
    latency: float = 0.0
    robot_radius: float | None = None
    sensing_range: float = 10.0
    seed: int = 0

    def __post_init__(self) -> None:
        if not self.rate > 0.0:
            raise ParameterError(f"perception rate must be > 0 Hz, got {self.rate}")
        if self.noise_std < 0.0 or self.latency < 0.0:
            raise ParameterError("perception noise_std and latency must be >= 0")
        if (self.robot_radius is not None and not self.robot_radius > 0.0) or not (
            self.sensing_range > 0.0
        ):
            raise ParameterError("robot_radius and sensing_range must be > 0 m")

    @property
    def radius(self) -> float:
        """The robot's disc (m): ``robot_radius``, filled from the robot by
        :meth:`coexistence.sim.scenario.Scenario.perception_section` when the file omits it."""
        if self.robot_radius is None:
            raise ParameterError(
                "perception robot_radius not resolved: take the section from "
                "Scenario.perception_section() (the robot's perception_radius)"
            )
        return self.robot_radius


@dataclass(frozen=True)
class Observation:
    """What perception reports at ``time`` (s).

    Attributes:
        d_uo: clearance to the closest unexpected object (m).
        closest: index of the closest person in the crowd, -1 for an obstacle or nothing.
        closest_position: observed position of the closest person (m), shape (2,), or None.
        objects: the unexpected objects in range, closest first.
        clearances: true clearance robot-person per person (m), shape (h,), inf if absent.
    """

    time: float
    d_uo: float
    closest: int
    closest_position: FloatArray | None
    objects: tuple[UnexpectedObject, ...]
    clearances: FloatArray


class ScenePerception:
    """Observes the crowd and the unmapped obstacles (mutable: noise generator, last sample)."""

    def __init__(
        self, section: PerceptionSection, crowd: Crowd, obstacles: tuple[ObstacleSpec, ...]
    ) -> None:
        self.section = section
        self.crowd = crowd
        self._unmapped = [o.build_shape() for o in obstacles if not o.mapped]
        self._rng = np.random.default_rng(section.seed)
        self._period = 1.0 / section.rate
        self._last: Observation | None = None
        self._next = -math.inf  # the next sample time of the sensor's clock (s)

    def observe(self, t: float, robot_xy: FloatArray) -> Observation:
        """The observation in force at ``t``: a new one at the first tick at or after each
        multiple of 1/rate s (:mod:`coexistence.perception.sample_clock`), else the last."""
        if self._last is not None and t < self._next - CLOCK_TOLERANCE:
            return self._last
        self._last = self._sample(t, robot_xy)
        self._next = next_sample_time(t, self._period)
        return self._last

    def _sample(self, t: float, robot_xy: FloatArray) -> Observation:
        s = self.section
        seen_at = max(0.0, t - s.latency)
        positions = self.crowd.positions(seen_at)
        velocities = self.crowd.velocities(seen_at)
        radii = np.array([h.radius for h in self.crowd.humans])
        present = np.all(np.isfinite(positions), axis=1)
        noisy = positions + self._rng.normal(0.0, s.noise_std, positions.shape)
        centre = np.linalg.norm(noisy - robot_xy, axis=1) if len(radii) else np.zeros(0)
        clear = np.where(present, np.maximum(0.0, centre - radii - s.radius), np.inf)
        objects = []
        for i in np.argsort(clear):
            if not present[i] or clear[i] > s.sensing_range:
                continue
            p, v = noisy[i], velocities[i]
            objects.append(
                UnexpectedObject(
                    float(clear[i]),
                    (float(p[0]), float(p[1]), 0.0),
                    (float(v[0]), float(v[1]), 0.0),
                )
            )
        for shape in self._unmapped:
            d = max(0.0, float(shape.distance(robot_xy)) - s.radius)
            if d <= s.sensing_range:
                cp = shape.closest_point(robot_xy)
                objects.append(UnexpectedObject(d, (float(cp[0]), float(cp[1]), 0.0), static=True))
        objects.sort(key=lambda o: o.distance)
        d_uo = objects[0].distance if objects else s.sensing_range
        closest = -1
        if objects and len(clear) and np.isfinite(clear).any():
            i = int(np.argmin(clear))
            if clear[i] == objects[0].distance:
                closest = i
        true_centre = np.linalg.norm(positions - robot_xy, axis=1) if len(radii) else np.zeros(0)
        true_clear = np.where(present, true_centre - radii - s.radius, np.inf)
        return Observation(
            t,
            d_uo,
            closest,
            noisy[closest].copy() if closest >= 0 else None,
            tuple(objects),
            true_clear,
        )
