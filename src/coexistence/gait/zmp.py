"""Reference ZMP trajectories (thesis sec. 3.2).

A :class:`PiecewiseLinearZmp` is the ZMP moved linearly between knots and held constant after
the last one. :func:`zmp_from_plan` derives it from a footstep plan: constant at the support-foot
centre in single support, moved linearly from the old to the new support foot in double support
(inside the convex hull of both feet, hence inside the support polygon), at rest at the midpoint
of the final two feet. Piecewise-linear ZMP is what the closed-form CoM of
:mod:`coexistence.gait.closed_form` evaluates exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError
from coexistence.gait.footsteps import FootstepPlan

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PiecewiseLinearZmp:
    """ZMP trajectory linear between knots, constant before the first and after the last.

    Attributes:
        times: knot times (s), shape (n,), strictly increasing.
        points: ZMP at the knots (m, world), shape (n, 2).
    """

    times: FloatArray
    points: FloatArray

    def __post_init__(self) -> None:
        t = np.array(self.times, dtype=float)
        p = np.array(self.points, dtype=float)
        if t.ndim != 1 or t.size < 1:
            raise ParameterError(f"ZMP knot times must have shape (n,), n >= 1, got {t.shape}")
        if p.shape != (t.size, 2):
            raise ParameterError(f"ZMP knot points must have shape ({t.size}, 2), got {p.shape}")
        if not (np.isfinite(t).all() and np.isfinite(p).all()):
            raise ParameterError("ZMP knot times and points must be finite (got NaN or inf)")
        if np.any(np.diff(t) <= 0.0):
            bad = int(np.argmax(np.diff(t) <= 0.0))
            raise ParameterError(
                f"ZMP knot times must be strictly increasing: t[{bad}] = {t[bad]} s, "
                f"t[{bad + 1}] = {t[bad + 1]} s"
            )
        t.setflags(write=False)
        p.setflags(write=False)
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "points", p)

    @property
    def slopes(self) -> FloatArray:
        """ZMP velocity on each segment (m/s), shape (n - 1, 2)."""
        return np.diff(self.points, axis=0) / np.diff(self.times)[:, None]

    def segment_index(self, t: ArrayLike) -> NDArray[np.intp]:
        """Index i of the segment [t_i, t_(i+1)) containing each time (n - 1 after the end,
        0 before the start), same shape as ``t``."""
        idx = np.searchsorted(self.times, np.asarray(t, dtype=float), side="right") - 1
        return np.clip(idx, 0, self.times.size - 1)

    def evaluate(self, t: ArrayLike) -> FloatArray:
        """ZMP at times ``t`` (s), shape t.shape + (2,)."""
        tt = np.asarray(t, dtype=float)
        return np.stack(
            [np.interp(tt, self.times, self.points[:, axis]) for axis in range(2)], axis=-1
        )

    def velocity(self, t: ArrayLike) -> FloatArray:
        """ZMP velocity at ``t`` (m/s), right-continuous, shape t.shape + (2,)."""
        tt = np.asarray(t, dtype=float)
        slopes = np.vstack([self.slopes, np.zeros((1, 2))])
        idx = self.segment_index(tt)
        out = slopes[idx]
        out[tt < self.times[0]] = 0.0
        return out


def zmp_from_plan(plan: FootstepPlan, *, settle_time: float = 0.0) -> PiecewiseLinearZmp:
    """The reference ZMP of a footstep plan (see the module docstring).

    Args:
        settle_time: the ZMP is held at the midpoint of the initial feet for this long (s)
            before ``plan.start_time``; the bounded CoM then starts at rest to within
            exp(-eta * settle_time) of the first ZMP shift.
    """
    if not settle_time >= 0.0:
        raise ParameterError(f"settle_time must be >= 0 s, got {settle_time}")
    first, support = plan.foot(-1), plan.foot(0)
    times = [plan.start_time]
    points = [0.5 * (first.position + support.position)]
    if settle_time > 0.0:
        times.insert(0, plan.start_time - settle_time)
        points.insert(0, points[0])
    if plan.n_steps == 0:
        return PiecewiseLinearZmp(np.array(times), np.array(points))
    if plan.initial_double_support > 0.0:
        times.append(plan.start_time + plan.initial_double_support)
        points.append(support.position)
    else:
        points[0] = support.position
    for j in range(1, plan.n_steps + 1):
        old, new = plan.foot(j - 1), plan.foot(j)
        end_single = plan.touchdown_time(j)
        times.append(end_single)
        points.append(old.position)
        times.append(end_single + plan.timing.double_support)
        target = 0.5 * (old.position + new.position) if j == plan.n_steps else new.position
        points.append(target)
    return PiecewiseLinearZmp(np.array(times), np.array(points))
