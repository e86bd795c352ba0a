"""Footstep plans and their timing (thesis sec. 3.2).

Indexing. A plan holds footsteps f_0 ... f_K in the order they are stood on, plus the foot
``initial_swing`` (f_-1) that stands beside f_0 at the start and swings first. Step j (1..K) is

- single support on f_(j-1) while the swing foot moves from f_(j-2) to f_j, then
- double support on f_(j-1) and f_j, the ZMP moving from f_(j-1) towards f_j.

The plan opens with a double support of ``initial_double_support`` on f_-1 and f_0 (the ZMP moves
from their midpoint to f_0) and, after the last step, the ZMP comes to rest at the midpoint of
f_(K-1) and f_K: a finite final stance. Times are in seconds, positions in metres in the world
frame, yaw in radians about the world z axis.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum, IntEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError, PlanningError, require_finite, require_non_negative
from coexistence.gait.timing import GaitTiming

FloatArray = NDArray[np.float64]


class Side(IntEnum):
    """Which foot: +1 left, -1 right (the sign of its lateral offset from the body)."""

    LEFT = 1
    RIGHT = -1

    @property
    def other(self) -> Side:
        return Side(-int(self))


class PhaseKind(Enum):
    """Single support (one foot on the ground) or double support (both)."""

    SINGLE_SUPPORT = "single_support"
    DOUBLE_SUPPORT = "double_support"


@dataclass(frozen=True)
class Footstep:
    """A foot placement: centre (x, y) (m, world), yaw (rad) and which foot."""

    x: float
    y: float
    yaw: float
    side: Side

    def __post_init__(self) -> None:
        require_finite("footstep (x, y, yaw)", (self.x, self.y, self.yaw))
        object.__setattr__(self, "side", Side(self.side))

    @property
    def position(self) -> FloatArray:
        """Centre (x, y) (m), shape (2,)."""
        return np.array([self.x, self.y])

    def local_to_world(self, points: ArrayLike) -> FloatArray:
        """Map points (..., 2) from this foot's frame to the world frame (m)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        p = np.asarray(points, dtype=float)
        return np.stack(
            [self.x + c * p[..., 0] - s * p[..., 1], self.y + s * p[..., 0] + c * p[..., 1]],
            axis=-1,
        )


@dataclass(frozen=True)
class GaitPhase:
    """What the feet do at one instant of a plan.

    Attributes:
        kind: single or double support.
        step_index: j of the step in progress (1..K), 0 during the initial double support,
            K + 1 once the plan has ended.
        support: feet on the ground (one in single support, two in double support).
        swing_from, swing_to: the swing foot's lift-off and touch-down placements (single
            support only, else None).
        start, end: the phase's time interval (s); ``end`` is ``inf`` after the plan.
    """

    kind: PhaseKind
    step_index: int
    support: tuple[Footstep, ...]
    swing_from: Footstep | None
    swing_to: Footstep | None
    start: float
    end: float

    def progress(self, t: float) -> float:
        """Fraction of the phase elapsed at ``t`` (0..1; 1 after an infinite phase starts)."""
        if not math.isfinite(self.end):
            return 1.0
        return min(1.0, max(0.0, (t - self.start) / (self.end - self.start)))


@dataclass(frozen=True)
class FootstepPlan:
    """A timed footstep sequence (see the module docstring for the indexing).

    Attributes:
        initial_swing: f_-1, the foot beside f_0 at the start, which swings first.
        footsteps: f_0 ... f_K; sides alternate and f_0 is on the other side of f_-1.
        timing: single/double support durations.
        start_time: time at which the plan starts (s).
        initial_double_support: duration of the opening double support (s); defaults to
            ``timing.double_support``.
    """

    initial_swing: Footstep
    footsteps: tuple[Footstep, ...]
    timing: GaitTiming
    start_time: float = 0.0
    initial_double_support: float = -1.0
    _step_starts: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "footsteps", tuple(self.footsteps))
        if not self.footsteps:
            raise PlanningError("a footstep plan needs at least the initial support foot f_0")
        require_finite("start_time (s)", self.start_time)
        if self.initial_double_support == -1.0:
            object.__setattr__(self, "initial_double_support", self.timing.double_support)
        require_non_negative("initial_double_support (s)", self.initial_double_support)
        previous = self.initial_swing
        for j, step in enumerate(self.footsteps):
            if step.side == previous.side:
                raise ParameterError(
                    f"footstep sides must alternate: f_{j} and f_{j - 1} are both {step.side.name}"
                )
            previous = step
        first = self.start_time + self.initial_double_support
        starts = first + self.timing.step_duration * np.arange(self.n_steps, dtype=float)
        starts.setflags(write=False)
        object.__setattr__(self, "_step_starts", starts)

    @property
    def n_steps(self) -> int:
        """K, the number of steps (swing phases)."""
        return len(self.footsteps) - 1

    @property
    def end_time(self) -> float:
        """Time (s) when the ZMP reaches the final stance."""
        return (
            self.start_time
            + self.initial_double_support
            + self.n_steps * (self.timing.step_duration)
        )

    def step_start(self, j: int) -> float:
        """Lift-off time of step j (1..K) (s)."""
        if not 1 <= j <= self.n_steps:
            raise ParameterError(f"step index must be in 1..{self.n_steps}, got {j}")
        return float(self._step_starts[j - 1])

    def touchdown_time(self, j: int) -> float:
        """Touch-down time of f_j (s); f_0 and f_-1 are down at ``start_time``."""
        if j <= 0:
            return self.start_time
        return self.step_start(j) + self.timing.single_support

    def foot(self, j: int) -> Footstep:
        """f_j for j in -1..K."""
        if j == -1:
            return self.initial_swing
        if not 0 <= j <= self.n_steps:
            raise ParameterError(f"footstep index must be in -1..{self.n_steps}, got {j}")
        return self.footsteps[j]

    def phase_at(self, t: float) -> GaitPhase:
        """The gait phase at time ``t`` (s); before ``start_time`` the initial stance holds."""
        ss = self.timing.single_support
        first = self.start_time + self.initial_double_support
        if t < first or self.n_steps == 0:
            end = first if self.n_steps else math.inf
            return GaitPhase(
                PhaseKind.DOUBLE_SUPPORT,
                0,
                (self.initial_swing, self.footsteps[0]),
                None,
                None,
                self.start_time,
                end,
            )
        j = int((t - first) // self.timing.step_duration) + 1
        if j > self.n_steps:
            k = self.n_steps
            return GaitPhase(
                PhaseKind.DOUBLE_SUPPORT,
                k + 1,
                (self.foot(k - 1), self.foot(k)),
                None,
                None,
                self.end_time,
                math.inf,
            )
        start = float(self._step_starts[j - 1])
        if t < start + ss:
            return GaitPhase(
                PhaseKind.SINGLE_SUPPORT,
                j,
                (self.foot(j - 1),),
                self.foot(j - 2),
                self.foot(j),
                start,
                start + ss,
            )
        return GaitPhase(
            PhaseKind.DOUBLE_SUPPORT,
            j,
            (self.foot(j - 1), self.foot(j)),
            None,
            None,
            start + ss,
            start + self.timing.step_duration,
        )

    def as_array(self) -> FloatArray:
        """Footsteps f_-1 ... f_K as rows (touch-down time (s), x (m), y (m), yaw (rad),
        side (+1 left, -1 right)), shape (K + 2, 5)."""
        rows = [
            (
                self.start_time,
                self.initial_swing.x,
                self.initial_swing.y,
                self.initial_swing.yaw,
                float(self.initial_swing.side),
            )
        ]
        rows += [
            (self.touchdown_time(j), f.x, f.y, f.yaw, float(f.side))
            for j, f in enumerate(self.footsteps)
        ]
        return np.array(rows, dtype=float)


def plan_along_poses(
    poses: ArrayLike,
    *,
    first_support: Side,
    step_width: float,
    timing: GaitTiming,
    start_time: float = 0.0,
    initial_double_support: float | None = None,
) -> FootstepPlan:
    """Footsteps displaced alternately left and right of a sequence of body poses (Fig. 5.4).

    Args:
        poses: body poses (x (m), y (m), yaw (rad)), shape (K + 1, 3); f_j is placed at pose j,
            offset by ``step_width / 2`` to its side. The initial swing foot stands beside f_0.
        first_support: side of f_0 (the foot that stays down during the first step).
        step_width: lateral distance between the two feet (m).
        timing: phase durations.
        start_time: plan start (s).
        initial_double_support: duration of the opening double support (s).
    """
    p = np.asarray(poses, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < 1:
        raise ParameterError(f"poses must have shape (K + 1, 3), got {p.shape}")
    require_finite("poses", p)

    def place(pose: FloatArray, side: Side) -> Footstep:
        offset = 0.5 * step_width * int(side)
        return Footstep(
            x=float(pose[0] - math.sin(pose[2]) * offset),
            y=float(pose[1] + math.cos(pose[2]) * offset),
            yaw=float(pose[2]),
            side=side,
        )

    side = Side(first_support)
    steps = []
    for pose in p:
        steps.append(place(pose, side))
        side = side.other
    return FootstepPlan(
        initial_swing=place(p[0], Side(first_support).other),
        footsteps=tuple(steps),
        timing=timing,
        start_time=start_time,
        initial_double_support=(
            timing.double_support if initial_double_support is None else initial_double_support
        ),
    )


def straight_walk_poses(
    n_steps: int,
    step_length: float,
    *,
    turn_per_step: float = 0.0,
    lateral_step: float = 0.0,
    start: Sequence[float] = (0.0, 0.0, 0.0),
) -> FloatArray:
    """Body poses for ``n_steps`` steps of constant displacement in the body frame.

    Each step advances ``step_length`` (m) forward and ``lateral_step`` (m) sideways in the body
    frame and turns ``turn_per_step`` (rad); the last step brings the feet side by side, so the
    result has shape (n_steps + 1, 3) with its last two poses equal.
    """
    if n_steps < 1:
        raise ParameterError(f"n_steps must be >= 1, got {n_steps}")
    require_finite("step geometry", (step_length, turn_per_step, lateral_step))
    x, y, yaw = (float(v) for v in start)
    poses = [(x, y, yaw)]
    for _ in range(n_steps - 1):
        yaw += turn_per_step
        x += step_length * math.cos(yaw) - lateral_step * math.sin(yaw)
        y += step_length * math.sin(yaw) + lateral_step * math.cos(yaw)
        poses.append((x, y, yaw))
    poses.append(poses[-1])
    return np.array(poses, dtype=float)
