"""The type of a robot's gait-level constants (each robot module instantiates it once)."""

from __future__ import annotations

from dataclasses import dataclass

from coexistence.gait.lipm import LipModel
from coexistence.gait.timing import FootGeometry, GaitTiming, StepGeometry, check_foot_fits


@dataclass(frozen=True)
class RobotConstants:
    """Gait-level constants of one robot, SI units.

    Attributes:
        name: identifier used in scenario files.
        description: one line for listings.
        mass: total mass (kg).
        lip: the LIP model (CoM height while walking).
        foot: sole rectangle used by the support polygon.
        zmp_box: side of the square ZMP constraint around the foot centre used by the
            gait generators (m); at most the foot size (thesis ch. 7.2 uses 0.02 m for NAO).
        step: nominal step geometry.
        walk_timing: single/double support durations of the MPC walk (thesis ch. 7.2).
        evasion_timing: durations of the planning-based evasion walk (thesis ch. 7.1).
    """

    name: str
    description: str
    mass: float
    lip: LipModel
    foot: FootGeometry
    zmp_box: float
    step: StepGeometry
    walk_timing: GaitTiming
    evasion_timing: GaitTiming

    def __post_init__(self) -> None:
        check_foot_fits(self.foot, self.step)
