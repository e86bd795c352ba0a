"""Configuration of the safety supervisor: thresholds, input limits, and the extensions."""

from __future__ import annotations

from dataclasses import dataclass, field

from coexistence.errors import ParameterError, require_non_negative, require_positive
from coexistence.safety.input_monitor import InputLimits
from coexistence.safety.separation import SeparationParameters
from coexistence.safety.thresholds import Thresholds


@dataclass(frozen=True, slots=True)
class SupervisorConfig:
    """Everything the supervisor needs besides its inputs; validated on construction.

    Attributes:
        thresholds: the safety thresholds of sec. 4.4.
        limits: physical ranges of the inputs and the staleness timeout.
        rate_window: interval over which ``d_uo_rate`` is estimated when not given, s.
        standstill_timeout: time allowed after entering stopping to reach a standstill, s.
        standstill_speed: robot speed above which the robot is moving, m/s; moving after
            ``standstill_timeout`` in stopping is a fault.
        scale_floor: velocity/force scale factor at ``d_uo = d_stop``, in [0, 1).
        separation: ``None`` for the fixed ``d_stop`` of the thesis (default); otherwise the
            stop distance is ``max(d_stop, S_p)`` with S_p of ISO/TS 15066 every tick.
        release_hysteresis: margin added to every distance *release* condition, m (E1
            ``d_uo > d_stop + h``, evasion ``d_uo > d_evasion + h``, tracking, footstep
            adaptation, scaling); 0 reproduces the thesis. A few centimetres stop noisy
            distance measurements from toggling a behavior at its threshold.
        scale_static_objects: velocity/force scaling acts on every unexpected object (true)
            or only on those perception does not mark ``static`` (false, default). Fig. 4.4
            defines the scaling area for an unexpected *moving* obstacle; scaling next to a
            static one that footstep adaptation passes at 0.23-0.30 m with d_stop = 0.2 m
            holds the walk at 4-12 % of its speed (the ``obstacle_layouts`` campaign).
        approach_rate: evasion needs ``d_uo_rate < -approach_rate``, m/s (>= 0; 0 is the
            thesis's ``d_uo_rate < 0``); a small positive value keeps measurement noise on a
            standing object from triggering evasion.
    """

    thresholds: Thresholds = field(default_factory=Thresholds)
    limits: InputLimits = field(default_factory=InputLimits)
    rate_window: float = 0.1
    standstill_timeout: float = 2.0
    standstill_speed: float = 0.05
    scale_floor: float = 0.0
    separation: SeparationParameters | None = None
    release_hysteresis: float = 0.0
    approach_rate: float = 0.0
    scale_static_objects: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.thresholds, Thresholds):
            raise ParameterError(f"thresholds must be a Thresholds, got {self.thresholds!r}")
        if not isinstance(self.limits, InputLimits):
            raise ParameterError(f"limits must be an InputLimits, got {self.limits!r}")
        if self.separation is not None and not isinstance(self.separation, SeparationParameters):
            raise ParameterError(
                f"separation must be SeparationParameters or None, got {self.separation!r}"
            )
        require_positive("rate_window", self.rate_window)
        require_non_negative("standstill_timeout", self.standstill_timeout)
        require_positive("standstill_speed", self.standstill_speed)
        require_non_negative("scale_floor", self.scale_floor)
        require_non_negative("release_hysteresis (m)", self.release_hysteresis)
        require_non_negative("approach_rate (m/s)", self.approach_rate)
        if not isinstance(self.scale_static_objects, bool):
            raise ParameterError(
                f"scale_static_objects must be a bool, got {self.scale_static_objects!r}"
            )
        if self.scale_floor >= 1.0:
            raise ParameterError(f"scale_floor must be in [0, 1), got {self.scale_floor!r}")
        if self.limits.d_uo_max <= self.thresholds.d_track:
            raise ParameterError(
                f"the sensing range must exceed the tracking area, got "
                f"d_uo_max={self.limits.d_uo_max!r} <= d_track={self.thresholds.d_track!r}"
            )
