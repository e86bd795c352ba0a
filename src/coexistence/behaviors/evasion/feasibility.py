"""Feasibility of an evasion maneuver against the known map (thesis sec. 5.1.1, ch. 4).

The maneuver is feasible (f_evasion = True) when, from time ``t`` on,

- every footstep still to be stood on (the current support feet and the footsteps not yet
  touched down) keeps its sole rectangle at least ``clearance.sole`` from every static shape,
- the planned CoM, sampled every ``clearance.com_sample_period``, keeps at least
  ``clearance.com`` from every static shape (the body's horizontal radius around the CoM).

Re-check as the maneuver proceeds by passing the current time: footsteps already left behind
no longer count. When f_evasion becomes False the supervisor can invoke an emergency stop.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from coexistence.behaviors.evasion.maneuver import EvasionManeuver
from coexistence.errors import require_finite, require_non_negative, require_positive
from coexistence.gait.support import foot_rectangle
from coexistence.world.shapes import Shape, distances_to_shapes


@dataclass(frozen=True)
class MapClearance:
    """Clearances the maneuver must keep from static obstacles and walls.

    Attributes:
        sole: smallest distance from a sole rectangle to an obstacle (m), >= 0.
        com: smallest distance from the CoM to an obstacle (m), >= 0 (body radius).
        com_sample_period: CoM sample spacing of the check (s), > 0.
    """

    sole: float = 0.02
    com: float = 0.12
    com_sample_period: float = 0.05

    def __post_init__(self) -> None:
        require_non_negative("sole clearance (m)", self.sole)
        require_non_negative("com clearance (m)", self.com)
        require_positive("com_sample_period (s)", self.com_sample_period)


class Infeasibility(Enum):
    """Why a maneuver is infeasible."""

    SOLE_CLEARANCE = "sole_clearance"
    COM_CLEARANCE = "com_clearance"


@dataclass(frozen=True)
class FeasibilityReport:
    """Result of :func:`check_feasibility`.

    Attributes:
        f_evasion: whether the remaining maneuver is feasible.
        reason: None when feasible, else the first violated requirement.
        message: human-readable reason ("feasible" when feasible).
        checked_from: the time the check starts from (s).
        min_sole_clearance: smallest sole-obstacle distance over the remaining footsteps (m);
            ``inf`` with no obstacles.
        min_com_clearance: smallest CoM-obstacle distance over the remaining CoM path (m).
        footstep_index: j of the first footstep f_j violating the sole clearance, else None.
        shape_index: index in ``obstacles`` of the offending shape, else None.
        violation_time: touch-down time of the offending footstep or time of the offending CoM
            sample (s), else None.
    """

    f_evasion: bool
    reason: Infeasibility | None
    message: str
    checked_from: float
    min_sole_clearance: float
    min_com_clearance: float
    footstep_index: int | None = None
    shape_index: int | None = None
    violation_time: float | None = None


def check_feasibility(
    maneuver: EvasionManeuver,
    obstacles: Sequence[Shape],
    *,
    clearance: MapClearance | None = None,
    t: float | None = None,
) -> FeasibilityReport:
    """Check the rest of ``maneuver`` from time ``t`` (s, default its start) against the static
    ``obstacles`` (module docstring)."""
    req = clearance if clearance is not None else MapClearance()
    t_from = maneuver.start_time if t is None else float(t)
    require_finite("t (s)", t_from)
    shapes = tuple(obstacles)
    plan = maneuver.plan
    phase = plan.phase_at(t_from)
    current = {id(f) for f in phase.support}
    remaining = [
        (j, f)
        for j in range(-1, plan.n_steps + 1)
        for f in (plan.foot(j),)
        if id(f) in current or plan.touchdown_time(j) > t_from
    ]
    sole_min = math.inf
    first_sole: tuple[int, int, float, float] | None = None
    for j, foot in remaining:
        corners = foot_rectangle(foot, maneuver.params.foot)
        for s, shape in enumerate(shapes):
            d = shape.distance_to_polygon(corners)
            sole_min = min(sole_min, d)
            if d < req.sole and first_sole is None:
                first_sole = (j, s, plan.touchdown_time(j), d)
    t_end = max(maneuver.end_time, t_from)
    n = max(2, math.ceil((t_end - t_from) / req.com_sample_period) + 1)
    times = np.linspace(t_from, t_end, n)
    com = maneuver.com_samples(times).com
    d_com = distances_to_shapes(com, shapes)
    com_min = float(d_com.min()) if d_com.size else math.inf
    if first_sole is not None:
        j, s, when, d_first = first_sole
        return FeasibilityReport(
            f_evasion=False,
            reason=Infeasibility.SOLE_CLEARANCE,
            message=(
                f"footstep f_{j} (touch-down {when:.3f} s) is {d_first:.3f} m from obstacle {s}: "
                f"below the sole clearance {req.sole} m"
            ),
            checked_from=t_from,
            min_sole_clearance=sole_min,
            min_com_clearance=com_min,
            footstep_index=j,
            shape_index=s,
            violation_time=when,
        )
    if d_com.size and com_min < req.com:
        k_idx, s_idx = np.unravel_index(int(np.argmax(d_com < req.com)), d_com.shape)
        k, shape_at = int(k_idx), int(s_idx)
        return FeasibilityReport(
            f_evasion=False,
            reason=Infeasibility.COM_CLEARANCE,
            message=(
                f"the CoM at {times[k]:.3f} s is {d_com[k, shape_at]:.3f} m from obstacle "
                f"{shape_at}: below the CoM clearance {req.com} m"
            ),
            checked_from=t_from,
            min_sole_clearance=sole_min,
            min_com_clearance=com_min,
            shape_index=shape_at,
            violation_time=float(times[k]),
        )
    return FeasibilityReport(
        f_evasion=True,
        reason=None,
        message="feasible",
        checked_from=t_from,
        min_sole_clearance=sole_min,
        min_com_clearance=com_min,
    )
