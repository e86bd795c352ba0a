"""Thresholds of the safety areas and of the risk of fall (thesis sec. 4.4, Fig. 4.3 / 4.4).

The distance thresholds define concentric annular areas around the robot:
``d_stop < d_evasion <= d_footstep < d_track`` and ``d_stop < d_scale``, with
``d_scale = d_footstep`` by default ("a sensible choice", sec. 4.3.1). On the risk of fall,
``0 <= r_fall_low < r_fall_high <= 1``; on the battery, ``0 < l_battery_low < 1``.

The thesis gives no numbers; the defaults below are ours, sized for a child-size humanoid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from coexistence.errors import ParameterError


@dataclass(frozen=True, slots=True)
class Thresholds:
    """Safety thresholds, validated on construction.

    Attributes:
        d_stop: radius of the robot proximal area, m (E1: ``d_uo < d_stop``).
        d_evasion: evasion advisable below this distance, m.
        d_footstep: footstep adaptation advisable below this distance, m.
        d_track: visual tracking area outer radius, m.
        d_scale: velocity/force scaling below this distance, m; ``None`` means ``d_footstep``.
        r_fall_low: risk of fall above which it is moderate (add contact), dimensionless.
        r_fall_high: risk of fall of an unrecoverable loss of balance (safe fall).
        l_battery_low: minimum battery level for safe operation, fraction of full charge.

    Raises:
        ParameterError: a value is not finite or the ordering above is violated; the message
            names the offending values.
    """

    d_stop: float = 0.5
    d_evasion: float = 1.5
    d_footstep: float = 1.5
    d_track: float = 3.0
    d_scale: float | None = None
    r_fall_low: float = 0.3
    r_fall_high: float = 0.7
    l_battery_low: float = 0.15

    def __post_init__(self) -> None:
        if self.d_scale is None:
            object.__setattr__(self, "d_scale", self.d_footstep)
        for name in (
            "d_stop",
            "d_evasion",
            "d_footstep",
            "d_track",
            "d_scale",
            "r_fall_low",
            "r_fall_high",
            "l_battery_low",
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ParameterError(f"threshold {name} must be a number, got {value!r}")
            if not math.isfinite(value):
                raise ParameterError(f"threshold {name} must be finite, got {value!r}")
        if self.d_stop <= 0.0:
            raise ParameterError(f"thresholds must satisfy 0 < d_stop, got d_stop={self.d_stop}")
        _require_order("d_stop", self.d_stop, "<", "d_evasion", self.d_evasion)
        _require_order("d_evasion", self.d_evasion, "<=", "d_footstep", self.d_footstep)
        _require_order("d_footstep", self.d_footstep, "<", "d_track", self.d_track)
        _require_order("d_stop", self.d_stop, "<", "d_scale", self.scale_distance)
        _require_order("0", 0.0, "<=", "r_fall_low", self.r_fall_low)
        _require_order("r_fall_low", self.r_fall_low, "<", "r_fall_high", self.r_fall_high)
        _require_order("r_fall_high", self.r_fall_high, "<=", "1", 1.0)
        _require_order("0", 0.0, "<", "l_battery_low", self.l_battery_low)
        _require_order("l_battery_low", self.l_battery_low, "<", "1", 1.0)

    @property
    def scale_distance(self) -> float:
        """``d_scale`` in m, resolved (``d_footstep`` unless given)."""
        assert self.d_scale is not None  # set in __post_init__
        return self.d_scale


def _require_order(a_name: str, a: float, op: str, b_name: str, b: float) -> None:
    ok = a < b if op == "<" else a <= b
    if not ok:
        got = ", ".join(f"{n}={v!r}" for n, v in ((a_name, a), (b_name, b)) if n.isidentifier())
        raise ParameterError(f"thresholds must satisfy {a_name} {op} {b_name}, got {got}")
