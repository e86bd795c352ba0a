"""IS-MPC parameter sets (thesis sec. 3.3 and ch. 7.2).

:class:`MpcParameters` is the static model of the gait generator: sampling, horizon, timing,
ZMP box, kinematic feasibility box, weights, tail and formulation. It is validated once, when it
is built; nothing is checked again in the control loop.

Notation (thesis): delta the sampling time, T_h = N delta the horizon, T_s the step duration,
(d_x^z, d_y^z) the sides of the ZMP box (eq. 3.13), ell the lateral reference distance between
consecutive footsteps and (x_f^max, y_f^max) the half-sides of the feasibility box (eq. 3.14),
k_x, k_y the velocity-tracking weights (eq. 3.12), theta_max the largest yaw change between two
consecutive footsteps (constraint of eq. 3.11).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from enum import Enum
from typing import Any

from coexistence.errors import ParameterError, require_non_negative, require_positive
from coexistence.gait.lipm import LipModel
from coexistence.gait.timing import FootGeometry, GaitTiming


class Formulation(Enum):
    """Which MPC is solved (thesis sec. 3.3)."""

    TWO_STAGE = "two_stage"  # orientations first (eq. 3.11), then positions and ZMP (3.12-3.15)
    SINGLE_STAGE = "single_stage"  # orientations as decision variables (end of sec. 3.3.2)
    STANDARD = "standard"  # two-stage without the stability constraint (comparison, Fig. 3.4-3.5)


class TailKind(Enum):
    """What the ZMP velocity is assumed to do beyond the horizon (see :mod:`.stability`)."""

    TRUNCATED = "truncated"  # zero ZMP velocity after T_h
    PERIODIC = "periodic"  # the horizon's ZMP velocities repeated forever (eq. 3.15)
    ANTICIPATIVE = "anticipative"  # the ZMP of footsteps conjectured from the reference


#: The largest horizon in samples N = T_h / delta: the QP's matrices grow as N^2 (N = 1000 is
#: 10 s at the thesis's delta = 0.01 s, far beyond the 0.6-1.2 s of the thesis; a larger N
#: is refused instead of exhausting the memory)
MAX_HORIZON_SAMPLES = 1000


def _samples(name: str, duration: float, delta: float) -> int:
    n = round(duration / delta)
    if n < 1 or abs(n * delta - duration) > 1e-9 * max(1.0, duration):
        raise ParameterError(
            f"{name} = {duration} s must be a positive integer multiple of delta = {delta} s "
            f"(got {duration / delta:.6g} samples)"
        )
    return int(n)


@dataclass(frozen=True)
class MpcParameters:
    """Parameters of the IS-MPC gait generator, SI units, validated in ``__post_init__``.

    Attributes:
        lip: the LIP model (CoM height).
        timing: single/double support durations (s); both multiples of ``delta``.
        foot: sole rectangle (m), used to check the ZMP box and the feet distance.
        delta: sampling time = control period (s).
        horizon: T_h (s), a multiple of ``delta`` and at least one step duration.
        zmp_box_x, zmp_box_y: sides d_x^z, d_y^z of the ZMP box around the foot centre (m),
            in the foot frame, at most the sole's sides (eq. 3.13).
        lateral_distance: ell, nominal lateral distance between consecutive footsteps (m).
        feasibility_x, feasibility_y: x_f^max, y_f^max, half-sides of the kinematic
            feasibility box centred at (0, +-ell) in the previous foot's frame (m) (eq. 3.14).
        k_x, k_y: weights of the velocity-tracking terms of eq. 3.12 (s^2/s^2, i.e. unitless
            relative to the ZMP-velocity term).
        theta_max: largest |theta_j - theta_(j-1)| (rad), eq. 3.11.
        tail: the tail assumed by the stability constraint (eq. 3.15).
        formulation: two-stage, single-stage or the standard MPC.
        footstep_regularization: epsilon (1/s^2) of the regularising footstep cost
            epsilon * |R_(j-1)^T (f_j - f_(j-1)) - d_j^nom|^2 that makes the Hessian positive
            definite (footsteps do not appear in eq. 3.12; see docs/ismpc.md).
        footstep_weight: k_f (unitless, like k_x, k_y), weight of the footstep-displacement
            tracking term k_f * |(R_(j-1)^T (f_j - f_(j-1)) - d_j^nom) / T_s|^2 added to eq.
            3.12, d_j^nom = (v_x T_s, +-ell + v_y T_s). Without it eq. 3.12 prefers stepping
            in place at minimum width to any lateral reference below ~0.1 m/s (docs/ismpc.md,
            "Sideways walking"); 0 gives the thesis cost alone. Same term as the
            regularisation: the footsteps are weighted by :attr:`footstep_cost_weight`.
        orientation_weight: weight of eq. 3.11 in the single-stage cost (s^2/rad^2 * m^2/s^2).
        swing_height: apex of the swing foot (m).
        initial_double_support: duration of the opening double support (s), a multiple of
            ``delta`` and at most T_h - single_support (so that the first swing target is in
            the first horizon). In it the ZMP may be anywhere between the two standing feet
            (the box of the initial stance spans both foot boxes), which lets the CoM shift
            over the first support foot before the first lift-off.
    """

    lip: LipModel
    timing: GaitTiming
    foot: FootGeometry
    delta: float = 0.01
    horizon: float = 0.6
    zmp_box_x: float = 0.02
    zmp_box_y: float = 0.02
    lateral_distance: float = 0.125
    feasibility_x: float = 0.05
    feasibility_y: float = 0.025
    k_x: float = 10.0
    k_y: float = 10.0
    theta_max: float = math.pi / 16
    tail: TailKind = TailKind.PERIODIC
    formulation: Formulation = Formulation.TWO_STAGE
    footstep_regularization: float = 1e-2
    footstep_weight: float = 3000.0
    orientation_weight: float = 1e-2
    swing_height: float = 0.02
    initial_double_support: float = 0.3

    def __post_init__(self) -> None:
        for name in (
            "delta",
            "horizon",
            "zmp_box_x",
            "zmp_box_y",
            "lateral_distance",
            "feasibility_x",
            "feasibility_y",
            "k_x",
            "k_y",
            "theta_max",
            "footstep_regularization",
            "orientation_weight",
            "swing_height",
            "initial_double_support",
        ):
            require_positive(f"MpcParameters.{name}", getattr(self, name))
        require_non_negative("MpcParameters.footstep_weight", self.footstep_weight)
        if not isinstance(self.tail, TailKind):
            raise ParameterError(f"tail must be a TailKind ({list(TailKind)}), got {self.tail!r}")
        if not isinstance(self.formulation, Formulation):
            raise ParameterError(
                f"formulation must be a Formulation ({list(Formulation)}), got {self.formulation!r}"
            )
        n = _samples("horizon T_h", self.horizon, self.delta)
        if n > MAX_HORIZON_SAMPLES:
            raise ParameterError(
                f"horizon T_h = {self.horizon} s is {n} samples of delta = {self.delta} s; at "
                f"most {MAX_HORIZON_SAMPLES} samples "
                f"(T_h <= {MAX_HORIZON_SAMPLES * self.delta:.4g} s)"
            )
        _samples("single_support", self.timing.single_support, self.delta)
        _samples("double_support", self.timing.double_support, self.delta)
        if self.horizon < self.timing.step_duration - 1e-9:
            raise ParameterError(
                f"horizon T_h = {self.horizon} s must cover at least one step "
                f"(T_s = {self.timing.step_duration} s)"
            )
        _samples("initial_double_support", self.initial_double_support, self.delta)
        if self.initial_double_support > self.horizon - self.timing.single_support + 1e-9:
            raise ParameterError(
                f"initial_double_support = {self.initial_double_support} s must be at most "
                f"T_h - single_support = {self.horizon - self.timing.single_support:.4g} s"
            )
        if self.zmp_box_x > self.foot.length or self.zmp_box_y > self.foot.width:
            raise ParameterError(
                f"ZMP box {self.zmp_box_x} x {self.zmp_box_y} m must fit in the sole "
                f"{self.foot.length} x {self.foot.width} m"
            )
        if self.lateral_distance - self.feasibility_y <= self.foot.width:
            raise ParameterError(
                f"feet would overlap: ell - y_f^max = "
                f"{self.lateral_distance - self.feasibility_y:.4g} m must exceed the foot width "
                f"{self.foot.width} m"
            )
        if self.theta_max >= math.pi / 2:
            raise ParameterError(f"theta_max must be < pi/2 rad, got {self.theta_max}")

    # ----------------------------------------------------------------------------------------
    @property
    def n_samples(self) -> int:
        """N = T_h / delta."""
        return round(self.horizon / self.delta)

    @property
    def n_single(self) -> int:
        """Samples of single support."""
        return round(self.timing.single_support / self.delta)

    @property
    def n_double(self) -> int:
        """Samples of double support."""
        return round(self.timing.double_support / self.delta)

    @property
    def n_initial(self) -> int:
        """Samples of the opening double support."""
        return round(self.initial_double_support / self.delta)

    @property
    def n_step(self) -> int:
        """Samples of one step T_s / delta."""
        return self.n_single + self.n_double

    @property
    def step_duration(self) -> float:
        """T_s (s)."""
        return self.timing.step_duration

    @property
    def footstep_cost_weight(self) -> float:
        """Weight (1/s^2) of |R_(j-1)^T (f_j - f_(j-1)) - d_j^nom|^2 in the position stage:
        ``footstep_regularization + footstep_weight / T_s^2``."""
        return self.footstep_regularization + self.footstep_weight / self.timing.step_duration**2

    @property
    def eta(self) -> float:
        """eta = sqrt(g / z_CoM) (1/s)."""
        return self.lip.eta

    def replace(self, **changes: Any) -> MpcParameters:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)
