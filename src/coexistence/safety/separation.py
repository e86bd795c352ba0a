"""Speed and separation monitoring: the protective separation distance of ISO/TS 15066.

Beyond the thesis. Instead of a fixed radius ``d_stop`` of the proximal area (sec. 4.3.1, E1),
the stop distance is recomputed every tick from the current motion, in the form of
ISO/TS 15066:2016, clause 5.5.4:

    S_p = S_h + S_r + S_s + C + Z_d + Z_r

with
    S_h = v_h (T_r + T_s)   distance the human covers while the robot reacts and stops, m;
    S_r = v_r T_r           distance the robot covers during the reaction time, m;
    S_s                     robot stopping distance (e.g. from the capture point and gait), m;
    C                       intrusion distance (reach of a body part past the detection), m;
    Z_d, Z_r                position uncertainty of the human (sensing) and of the robot, m;
    T_r                     reaction time: perception latency + supervisor period, s;
    T_s                     robot stopping time, s.

The human speed ``v_h`` is the measured one if given, else 1.6 m/s (ISO 13855 walking speed);
if the measured closing speed ``-d_uo_rate`` exceeds ``v_h + v_r``, the excess is attributed to
the human (never less conservative than the measurement). The stop distance used that tick is
``max(d_stop, S_p)``: the fixed proximal radius stays a lower bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import require_non_negative, require_positive

#: Human walking speed assumed when it is not measured, m/s (ISO 13855, ISO/TS 15066).
DEFAULT_HUMAN_SPEED = 1.6


@dataclass(frozen=True, slots=True)
class SeparationParameters:
    """Constant terms of the protective separation distance (validated on construction).

    Attributes:
        reaction_time: T_r, perception latency plus supervisor period, s.
        intrusion_distance: C, m.
        human_uncertainty: Z_d, m.
        robot_uncertainty: Z_r, m.
        human_speed: v_h used when the input gives none, m/s.
        default_robot_speed: v_r used when the input gives none, m/s.
        default_stopping_time: T_s used when the input gives none, s.
        default_stopping_distance: S_s used when the input gives none, m.
    """

    reaction_time: float = 0.1
    intrusion_distance: float = 0.1
    human_uncertainty: float = 0.1
    robot_uncertainty: float = 0.05
    human_speed: float = DEFAULT_HUMAN_SPEED
    default_robot_speed: float = 0.5
    default_stopping_time: float = 1.0
    default_stopping_distance: float = 0.3

    def __post_init__(self) -> None:
        require_positive("reaction_time", self.reaction_time)
        require_positive("human_speed", self.human_speed)
        for name in (
            "intrusion_distance",
            "human_uncertainty",
            "robot_uncertainty",
            "default_robot_speed",
            "default_stopping_time",
            "default_stopping_distance",
        ):
            require_non_negative(name, getattr(self, name))


@dataclass(frozen=True, slots=True)
class SeparationTerms:
    """The terms of ``S_p`` (all in m), for logging and plots."""

    s_h: float
    s_r: float
    s_s: float
    c: float
    z_d: float
    z_r: float

    @property
    def total(self) -> float:
        """S_p = S_h + S_r + S_s + C + Z_d + Z_r, m."""
        return self.s_h + self.s_r + self.s_s + self.c + self.z_d + self.z_r


def separation_terms(
    params: SeparationParameters,
    *,
    human_speed: float | None = None,
    robot_speed: float | None = None,
    stopping_time: float | None = None,
    stopping_distance: float | None = None,
    d_uo_rate: float | None = None,
) -> SeparationTerms:
    """The terms of the protective separation distance for the current motion.

    Args:
        params: constant terms and defaults.
        human_speed: v_h toward the robot, m/s (``params.human_speed`` if ``None``).
        robot_speed: v_r toward the human, m/s (``params.default_robot_speed`` if ``None``).
        stopping_time: T_s, s (``params.default_stopping_time`` if ``None``).
        stopping_distance: S_s, m (``params.default_stopping_distance`` if ``None``).
        d_uo_rate: measured rate of ``d_uo``, m/s; a closing speed above ``v_h + v_r`` raises
            ``v_h``.
    """
    v_h = params.human_speed if human_speed is None else human_speed
    v_r = params.default_robot_speed if robot_speed is None else robot_speed
    t_s = params.default_stopping_time if stopping_time is None else stopping_time
    s_s = params.default_stopping_distance if stopping_distance is None else stopping_distance
    if d_uo_rate is not None and -d_uo_rate - v_r > v_h:
        v_h = -d_uo_rate - v_r
    t_r = params.reaction_time
    return SeparationTerms(
        s_h=v_h * (t_r + t_s),
        s_r=v_r * t_r,
        s_s=s_s,
        c=params.intrusion_distance,
        z_d=params.human_uncertainty,
        z_r=params.robot_uncertainty,
    )


def protective_separation_distance(
    params: SeparationParameters,
    *,
    human_speed: float | None = None,
    robot_speed: float | None = None,
    stopping_time: float | None = None,
    stopping_distance: float | None = None,
    d_uo_rate: float | None = None,
) -> float:
    """S_p in m (see :func:`separation_terms`); the fast path used every tick."""
    v_h = params.human_speed if human_speed is None else human_speed
    v_r = params.default_robot_speed if robot_speed is None else robot_speed
    t_s = params.default_stopping_time if stopping_time is None else stopping_time
    s_s = params.default_stopping_distance if stopping_distance is None else stopping_distance
    if d_uo_rate is not None and -d_uo_rate - v_r > v_h:
        v_h = -d_uo_rate - v_r
    t_r = params.reaction_time
    return (
        v_h * (t_r + t_s)
        + v_r * t_r
        + s_s
        + params.intrusion_distance
        + params.human_uncertainty
        + params.robot_uncertainty
    )


def protective_separation_distances(
    params: SeparationParameters,
    *,
    human_speed: NDArray[np.float64],
    robot_speed: NDArray[np.float64],
    stopping_time: float,
    stopping_distance: NDArray[np.float64] | float,
) -> NDArray[np.float64]:
    """S_p (m) elementwise for arrays of v_h and v_r (m/s, toward each other, broadcast
    together) and the stopping distance S_s (m): the formula of :func:`separation_terms`
    without the d_uo_rate correction (the speeds are per person and per instant)."""
    t_r = params.reaction_time
    return (
        np.asarray(human_speed, dtype=float) * (t_r + stopping_time)
        + np.asarray(robot_speed, dtype=float) * t_r
        + stopping_distance
        + (params.intrusion_distance + params.human_uncertainty + params.robot_uncertainty)
    )
