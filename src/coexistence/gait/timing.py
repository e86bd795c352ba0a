"""Gait timing and foot geometry: the static parameters shared by every gait generator."""

from __future__ import annotations

from dataclasses import dataclass

from coexistence.errors import ParameterError, require_positive


@dataclass(frozen=True)
class GaitTiming:
    """Durations of the gait phases (s).

    A step is a single-support phase (one foot swinging) followed by a double-support phase
    (both feet on the ground, the ZMP moving from the old to the new support foot).

    Attributes:
        single_support: duration of single support (s), > 0.
        double_support: duration of double support (s), > 0.
    """

    single_support: float
    double_support: float

    def __post_init__(self) -> None:
        require_positive("single_support (s)", self.single_support)
        require_positive("double_support (s)", self.double_support)

    @property
    def step_duration(self) -> float:
        """T_s = single + double support (s), the duration of one step (eq. 3.11)."""
        return self.single_support + self.double_support


@dataclass(frozen=True)
class FootGeometry:
    """The foot sole as a rectangle centred on the foot frame, in the foot frame.

    Attributes:
        length: side along the foot's x axis (m), > 0.
        width: side along the foot's y axis (m), > 0.
    """

    length: float
    width: float

    def __post_init__(self) -> None:
        require_positive("foot length (m)", self.length)
        require_positive("foot width (m)", self.width)


@dataclass(frozen=True)
class StepGeometry:
    """Nominal footstep geometry of a robot.

    Attributes:
        step_width: lateral distance between the two foot centres when standing (m), > 0.
        max_step_length: largest forward displacement between consecutive steps (m), > 0.
        swing_height: apex height of the swing foot above the ground (m), > 0.
    """

    step_width: float
    max_step_length: float
    swing_height: float

    def __post_init__(self) -> None:
        require_positive("step_width (m)", self.step_width)
        require_positive("max_step_length (m)", self.max_step_length)
        require_positive("swing_height (m)", self.swing_height)


def check_foot_fits(foot: FootGeometry, step: StepGeometry) -> None:
    """Raise :class:`ParameterError` when the two standing feet would overlap."""
    if foot.width >= step.step_width:
        raise ParameterError(
            f"feet overlap: foot width {foot.width} m must be < step_width {step.step_width} m"
        )
