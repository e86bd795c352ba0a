"""Velocity of every perceived person, from perceived positions only (issue #15).

Perception reports, each sample, the (noisy, delayed) positions of the unexpected objects in
range, without identities. :class:`PersonVelocityEstimator` associates them to tracks (nearest
predicted position within a gate, greedy, closest pairs first) and runs one constant-velocity
Kalman filter per track (world frame, both axes with the same covariance):

    x = (p, v),  x_k+1 = F x_k + w,  F = [[1, dt], [0, 1]],
    Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]]  (white acceleration of spectral density q, m^2/s^3),
    z = p + n,   R = sigma^2              (the perception noise, m^2).

A new track starts at the observed position with velocity 0 and velocity variance
``initial_speed^2`` (the ISO 13855 walking speed 1.6 m/s by default: a person of unknown motion
may walk at it). The observation of a sample taken at time t shows the scene at t - latency;
:meth:`PersonVelocityEstimator.estimates` predicts every track to the query time, so the latency
is compensated by the prediction (and its uncertainty grows with it). A track not seen for
``lost_after`` s is dropped.

Each track also keeps the *contact radius* of the object (m): centre distance minus the
reported clearance, i.e. the person's footprint radius plus the robot's (for an obstacle's
closest point, the robot's alone), the median of its samples.

Besides the filter's velocity (which follows a change of pace within a few samples, at a
standard deviation of about 0.03 m/s with 1 cm of noise), each track gives the least-squares
slope of its positions over the last ``approach_window`` s, ``mean_velocity`` (m/s), with
standard deviation sigma / sqrt(sum (t_i - mean t)^2) per coordinate for white noise of sigma
(0.007 m/s over 1 s at 25 samples/s): whether a person approaches at all, for the evasion
trigger (the framework loop's ``d_uo_rate``).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, require_non_negative, require_positive
from coexistence.safety.inputs import UnexpectedObject
from coexistence.safety.separation import DEFAULT_HUMAN_SPEED

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class VelocityFilterParameters:
    """The tracker's model (validated here).

    Attributes:
        position_noise: sigma of a perceived position (m), > 0 (``[perception] noise_std``; a
            floor of 1 mm keeps the filter well posed for noiseless perception).
        acceleration_noise: q, spectral density of the white acceleration (m^2/s^3), > 0.
        latency: perception latency (s), >= 0: an observation at t shows the scene at t - it.
        initial_speed: sigma of a new track's velocity (m/s), > 0.
        gate: largest distance (m) from a track's predicted position to an observation
            associated with it, > 0.
        lost_after: a track unseen this long (s) is dropped, > 0.
        track_range: objects with a clearance above this (m) are not tracked (d_track).
        approach_window: the least-squares velocity's window (s), > 0.
    """

    position_noise: float = 0.01
    acceleration_noise: float = 0.005
    latency: float = 0.0
    initial_speed: float = DEFAULT_HUMAN_SPEED
    gate: float = 0.5
    lost_after: float = 0.5
    track_range: float = math.inf
    approach_window: float = 1.0

    def __post_init__(self) -> None:
        require_positive("approach_window (s)", self.approach_window)
        require_positive("position_noise (m)", self.position_noise)
        require_positive("acceleration_noise (m^2/s^3)", self.acceleration_noise)
        require_non_negative("latency (s)", self.latency)
        require_positive("initial_speed (m/s)", self.initial_speed)
        require_positive("gate (m)", self.gate)
        require_positive("lost_after (s)", self.lost_after)
        if not self.track_range > 0.0:
            raise ParameterError(f"track_range must be > 0 m, got {self.track_range}")


@dataclass(frozen=True)
class PersonEstimate:
    """One tracked object predicted to ``time``.

    Attributes:
        track_id: the track's number (stable while it is tracked).
        time: time of the estimate (s).
        position: estimated centre (m, world), shape (2,).
        velocity: estimated velocity (m/s, world), shape (2,).
        position_std: standard deviation of each position coordinate (m).
        velocity_std: standard deviation of each velocity coordinate (m/s).
        contact_radius: centre distance at contact with the robot (m): its radius plus the
            robot's.
        observations: samples associated with the track so far.
        age: time since the track's first sample (s).
        max_speed: the largest estimated speed over the track once its velocity was known
            (from its 10th sample on; m/s).
        static: perception marked the track's last object ``static`` (inanimate, e.g. an
            unmapped obstacle: it cannot move).
        mean_velocity: least-squares velocity over the last ``approach_window`` s of samples
            (m/s, world), shape (2,); zero with fewer than 3 samples.
        mean_velocity_std: its standard deviation per coordinate (m/s); inf with fewer than
            3 samples.
    """

    track_id: int
    time: float
    position: FloatArray
    velocity: FloatArray
    position_std: float
    velocity_std: float
    contact_radius: float
    observations: int
    age: float
    max_speed: float = 0.0
    static: bool = False
    mean_velocity: FloatArray = field(default_factory=lambda: np.zeros(2))
    mean_velocity_std: float = math.inf

    @property
    def speed(self) -> float:
        """|velocity| (m/s)."""
        return math.hypot(float(self.velocity[0]), float(self.velocity[1]))

    def predict(self, t: FloatArray) -> FloatArray:
        """Positions (n, 2) (m, world) at times ``t`` (n,) (s), at constant velocity."""
        return self.position + (np.asarray(t, dtype=float) - self.time)[:, None] * self.velocity


@dataclass
class _Track:
    track_id: int
    time: float  # time of the filter state (scene time of the last sample)
    x: FloatArray  # (2, 2): rows p, v; columns x, y
    P: FloatArray  # (2, 2) shared covariance of (p, v) per axis
    first_time: float
    radii: list[float] = field(default_factory=list)
    observations: int = 1
    max_speed: float = 0.0
    contact_radius: float = math.nan  # median of radii, kept with them
    static: bool = False  # the last object associated was marked static
    # the associated positions (scene time s, x m, y m) of the last approach_window s
    history: deque[tuple[float, float, float]] = field(default_factory=deque)
    # their least-squares velocity (m/s) and its standard deviation per coordinate (m/s)
    mean_velocity: FloatArray = field(default_factory=lambda: np.zeros(2))
    mean_velocity_std: float = math.inf

    def __post_init__(self) -> None:
        self.contact_radius = float(np.median(self.radii)) if self.radii else math.nan


def _remember(track: _Track, time: float, z: FloatArray, window: float, sigma: float) -> None:
    """Append an associated position (m, world) at scene ``time`` (s), forget those older
    than ``window`` s, and fit the track's least-squares velocity (noise ``sigma``, m)."""
    history = track.history
    history.append((time, float(z[0]), float(z[1])))
    while time - history[0][0] > window:
        history.popleft()
    track.mean_velocity, track.mean_velocity_std = _slope(history, sigma)


def _slope(history: deque[tuple[float, float, float]], sigma: float) -> tuple[FloatArray, float]:
    """Least-squares velocity (m/s) of the positions in ``history`` and its standard deviation
    per coordinate for white position noise ``sigma`` (m): (zeros, inf) below 3 samples."""
    n = len(history)
    if n < 3:
        return np.zeros(2), math.inf
    # two passes in scalar arithmetic (at most a second of samples: quicker than arrays)
    mean_t = mean_x = mean_y = 0.0
    for t, x, y in history:
        mean_t += t
        mean_x += x
        mean_y += y
    mean_t, mean_x, mean_y = mean_t / n, mean_x / n, mean_y / n
    spread = sx = sy = 0.0
    for t, x, y in history:
        dt = t - mean_t
        spread += dt * dt
        sx += dt * (x - mean_x)
        sy += dt * (y - mean_y)
    if spread <= 0.0:
        return np.zeros(2), math.inf
    slope = np.array([sx / spread, sy / spread])
    slope.setflags(write=False)
    return slope, sigma / math.sqrt(spread)


def _predict(x: FloatArray, P: FloatArray, dt: float, q: float) -> tuple[FloatArray, FloatArray]:
    F = np.array([[1.0, dt], [0.0, 1.0]])
    Q = q * np.array([[dt**3 / 3.0, dt**2 / 2.0], [dt**2 / 2.0, dt]])
    return F @ x, F @ P @ F.T + Q


class PersonVelocityEstimator:
    """Tracks and velocities of the perceived objects (module docstring; mutable)."""

    def __init__(self, params: VelocityFilterParameters) -> None:
        self.params = params
        self._tracks: list[_Track] = []
        self._next_id = 0
        self._last_sample: float | None = None
        # the estimates of the last time asked, until a sample is folded in: the framework
        # loop reads them several times a tick (d_uo_rate, the route, S_p, the static map)
        self._estimated: tuple[float, tuple[PersonEstimate, ...]] | None = None

    def update(
        self, sample_time: float, robot_xy: FloatArray, objects: Sequence[UnexpectedObject]
    ) -> None:
        """Fold in one perception sample taken at ``sample_time`` (s) with the robot at
        ``robot_xy`` (m, world); a sample already folded in (same time) is ignored."""
        if not math.isfinite(sample_time):
            raise ParameterError(f"sample_time must be finite, got {sample_time}")
        if self._last_sample is not None and sample_time <= self._last_sample:
            return
        self._last_sample = sample_time
        self._estimated = None
        p, sigma = self.params, max(self.params.position_noise, 1e-3)
        r = sigma**2
        scene_time = sample_time - p.latency
        robot = np.asarray(robot_xy, dtype=float)[:2]
        seen = []
        for o in objects:
            z = np.array(o.position[:2], dtype=float)
            if o.distance <= p.track_range and np.isfinite(z).all() and math.isfinite(o.distance):
                seen.append((z, float(np.linalg.norm(z - robot)) - o.distance, o.static))
        self._tracks = [k for k in self._tracks if scene_time - k.time <= p.lost_after]
        predicted = [
            _predict(k.x, k.P, scene_time - k.time, p.acceleration_noise) for k in self._tracks
        ]
        pairs = sorted(
            (float(np.linalg.norm(z - x[0])), i, j)
            for i, (x, _) in enumerate(predicted)
            for j, (z, _, _) in enumerate(seen)
        )
        used_tracks: set[int] = set()
        used_seen: set[int] = set()
        for distance, i, j in pairs:
            if distance > p.gate or i in used_tracks or j in used_seen:
                continue
            used_tracks.add(i)
            used_seen.add(j)
            x, P = predicted[i]
            S = P[0, 0] + r
            K = P[:, 0] / S
            x = x + np.outer(K, seen[j][0] - x[0])
            P = P - np.outer(K, P[0, :])
            track = self._tracks[i]
            track.x, track.P, track.time = x, 0.5 * (P + P.T), scene_time
            track.radii.append(seen[j][1])
            del track.radii[:-31]
            track.contact_radius = float(np.median(track.radii))
            track.static = seen[j][2]
            _remember(track, scene_time, seen[j][0], p.approach_window, sigma)
            track.observations += 1
            if track.observations >= 10:
                track.max_speed = max(track.max_speed, float(np.hypot(*x[1])))
        for j, (z, radius, static) in enumerate(seen):
            if j in used_seen:
                continue
            x = np.vstack([z, np.zeros(2)])
            P = np.diag([r, p.initial_speed**2])
            track = _Track(self._next_id, scene_time, x, P, scene_time, [radius], static=static)
            _remember(track, scene_time, z, p.approach_window, sigma)
            self._tracks.append(track)
            self._next_id += 1

    @property
    def last_sample(self) -> float | None:
        """Time (s) of the latest sample folded in (None: none yet)."""
        return self._last_sample

    def estimates(self, t: float) -> tuple[PersonEstimate, ...]:
        """Every track predicted to time ``t`` (s), in track order."""
        if self._estimated is not None and self._estimated[0] == t:
            return self._estimated[1]
        q = self.params.acceleration_noise
        out = []
        for k in self._tracks:
            x, P = _predict(k.x, k.P, max(0.0, t - k.time), q)
            x.setflags(write=False)
            out.append(
                PersonEstimate(
                    track_id=k.track_id,
                    time=t,
                    position=x[0],
                    velocity=x[1],
                    position_std=math.sqrt(max(P[0, 0], 0.0)),
                    velocity_std=math.sqrt(max(P[1, 1], 0.0)),
                    contact_radius=k.contact_radius,
                    observations=k.observations,
                    age=t - k.first_time,
                    max_speed=k.max_speed,
                    static=k.static,
                    mean_velocity=k.mean_velocity,
                    mean_velocity_std=k.mean_velocity_std,
                )
            )
        self._estimated = (t, tuple(out))
        return self._estimated[1]

    def reset(self) -> None:
        """Forget every track."""
        self._tracks.clear()
        self._last_sample = None
        self._estimated = None
