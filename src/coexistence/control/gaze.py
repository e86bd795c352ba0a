"""The head's gaze point (head task generator input, thesis sec. 4.5 and 6.2): looking ahead or
at a target, kept within the neck's yaw range and low-pass filtered.

The head target jumps whenever the behaviors change (the idle scan ends, tracking starts or
stops), and a step of the head's set point jerks the whole body (NAO: the CoM velocity by
0.1 m/s in one period when a walk started with the head turning from the scan to ahead, beyond
what the IS-MPC's initial stance allows: QP infeasible, the robot fell). So the gaze point
follows its goal through a first-order filter of time constant ``time_constant``.

A target beyond the neck's yaw range is turned about the head, horizontally, to within the
range less ``neck_margin``: beyond it the whole-body IK twists the waist and legs to look
(JVRC-1, neck +-70 deg, fell looking at a person at 90 deg). A target nearly behind
(within ``behind_band`` of the back) is held on the side the head already looks to: with the
nearest side chosen from the noisy bearing alone, the goal jumped between the two ends of the
range at every perception sample and the whipping head made NAO fall (a person approaching
from behind, the encounters_fullbody campaign). And a target beyond the range moves to the
other end only after it has stayed on that side for ``side_switch_time``: two people
approaching from behind at +-50 deg are the closest object in turn, sample after sample, and
the goal jumping between +-103 deg made NAO fall twice in the 2-3 people full-body encounters,
before either person came within 1 m.

All points are in one horizontal frame (the frame of the plan on the robot), m; angles rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError, require_non_negative, require_positive

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class GazeParameters:
    """Attributes:
    time_constant: of the gaze point's first-order filter (s), > 0.
    neck_yaw: the neck's yaw range about the torso (rad, +-), > 0 (the robot's joint range).
    neck_margin: the gaze stays this far (rad) inside that range, in [0, neck_yaw).
    behind_band: half-width (rad) of the band about the back in which a target keeps the
        side the head looks to, in [0, pi).
    side_switch_time: a target beyond the range must stay nearer the other end this long (s)
        before the gaze moves there, >= 0 (0: at once).
    max_yaw_rate: the gaze's bearing about the head turns at most this fast (rad/s), > 0.
    """

    neck_yaw: float
    time_constant: float = 0.3
    neck_margin: float = 0.1
    behind_band: float = 0.5
    side_switch_time: float = 1.0
    max_yaw_rate: float = 1.5

    def __post_init__(self) -> None:
        require_positive("gaze time_constant (s)", self.time_constant)
        require_positive("neck_yaw (rad)", self.neck_yaw)
        require_non_negative("side_switch_time (s)", self.side_switch_time)
        require_positive("max_yaw_rate (rad/s)", self.max_yaw_rate)
        if not 0.0 <= self.behind_band < math.pi:
            raise ParameterError(f"behind_band must be in [0, pi) rad, got {self.behind_band!r}")
        if not 0.0 <= self.neck_margin < self.neck_yaw:
            raise ParameterError(
                f"neck_margin must be in [0, neck_yaw = {self.neck_yaw:g}) rad, got "
                f"{self.neck_margin!r}"
            )


def point_ahead(com: ArrayLike, heading: float, distance: float, height: float) -> FloatArray:
    """The point (3,) ``distance`` (m) ahead of the CoM (x, y used) along ``heading`` (rad), at
    ``height`` (m): where the robot looks when it has no target."""
    c = np.asarray(com, dtype=float)
    return np.array(
        [c[0] + distance * math.cos(heading), c[1] + distance * math.sin(heading), height]
    )


def within_neck_range(
    goal: ArrayLike,
    head: ArrayLike,
    heading: float,
    params: GazeParameters,
    side: float | None = None,
    *,
    hold: bool = False,
) -> FloatArray:
    """``goal`` (3,) turned about ``head`` (x, y of the head, m), horizontally, to within
    ``params.neck_yaw - params.neck_margin`` of ``heading`` (rad); unchanged if within it.
    ``side`` (+1 left, -1 right): the end of the range a target within ``params.behind_band``
    of the back is held at, or any target beyond the range with ``hold`` (None: the nearer
    end)."""
    g = np.array(goal, dtype=float)
    centre = np.asarray(head, dtype=float)[:2]
    d = g[:2] - centre
    relative = relative_bearing(g, head, heading)
    limit = params.neck_yaw - params.neck_margin
    if abs(relative) <= limit:
        return g
    sign = math.copysign(1.0, relative)
    if side is not None and (hold or abs(relative) > math.pi - params.behind_band):
        sign = math.copysign(1.0, side)
    turned = heading + sign * limit
    r = math.hypot(d[0], d[1])
    return np.array([centre[0] + r * math.cos(turned), centre[1] + r * math.sin(turned), g[2]])


def relative_bearing(point: ArrayLike, head: ArrayLike, heading: float) -> float:
    """The bearing (rad, in (-pi, pi]) of ``point`` (x, y used) seen from ``head`` (x, y)
    relative to ``heading`` (rad)."""
    p, c = np.asarray(point, dtype=float), np.asarray(head, dtype=float)
    bearing = math.atan2(p[1] - c[1], p[0] - c[0])
    return math.atan2(math.sin(bearing - heading), math.cos(bearing - heading))


class GazeFilter:
    """The filtered gaze point (module docstring); the first call starts looking ahead,
    whatever the first target."""

    def __init__(self, params: GazeParameters) -> None:
        self.params = params
        self._gaze: FloatArray | None = None
        self._other_side = 0.0  # time (s) a target beyond the range has been on the other side

    def step(
        self,
        dt: float,
        ahead: ArrayLike,
        target: ArrayLike | None,
        head: ArrayLike,
        heading: float,
    ) -> FloatArray:
        """The gaze point (3,) for a period of ``dt`` (s): towards ``target`` (3,) within the
        neck's range about ``heading`` (rad) seen from ``head`` (x, y), or ``ahead`` (3,) when
        ``target`` is None."""
        require_positive("dt (s)", dt)
        ahead = np.array(ahead, dtype=float)
        side = None
        if self._gaze is not None:  # the side the head looks to now
            side = math.sin(relative_bearing(self._gaze, head, heading)) or None
        hold = False
        if target is not None and side is not None:
            relative = relative_bearing(target, head, heading)
            beyond = abs(relative) > self.params.neck_yaw - self.params.neck_margin
            if beyond and relative * side < 0.0:  # beyond the range, nearer the other end
                self._other_side += dt
                hold = self._other_side < self.params.side_switch_time
            else:
                self._other_side = 0.0
        goal = (
            ahead
            if target is None
            else within_neck_range(target, head, heading, self.params, side, hold=hold)
        )
        if not np.isfinite(goal).all() or goal.shape != (3,):
            raise ParameterError(f"gaze goal must be a finite (3,) point, got {goal!r}")
        if self._gaze is None:
            self._gaze = ahead
        else:
            self._gaze = self._filtered(dt, goal, np.asarray(head, dtype=float)[:2], heading)
        return self._gaze.copy()

    def _filtered(
        self, dt: float, goal: FloatArray, head: FloatArray, heading: float
    ) -> FloatArray:
        """One filter step in polar coordinates about the head: the bearing (relative to
        ``heading``, through the front) at most ``max_yaw_rate`` dt, range and height
        first-order."""
        assert self._gaze is not None
        p = self.params
        gain = 1.0 - math.exp(-dt / p.time_constant)
        now, to = self._gaze[:2] - head, goal[:2] - head
        r0, rg = math.hypot(now[0], now[1]), math.hypot(to[0], to[1])
        if r0 < 1e-6 or rg < 1e-6:  # a point at the head: no bearing, filter the point
            return self._gaze + gain * (goal - self._gaze)
        b0 = relative_bearing(self._gaze, head, heading)
        bg = relative_bearing(goal, head, heading)
        limit = p.max_yaw_rate * dt
        b = heading + b0 + max(-limit, min(limit, gain * (bg - b0)))
        r = r0 + gain * (rg - r0)
        z = self._gaze[2] + gain * (goal[2] - self._gaze[2])
        return np.array([head[0] + r * math.cos(b), head[1] + r * math.sin(b), z])
