"""Parameters of the evasion behavior (thesis sec. 5.1.1, values of ch. 7.1)."""

from __future__ import annotations

from dataclasses import dataclass, field

from coexistence.behaviors.evasion.direction import ApproachDetection
from coexistence.behaviors.evasion.footsteps import KinematicLimits
from coexistence.errors import ParameterError, require_non_negative, require_positive
from coexistence.gait.lipm import LipModel
from coexistence.gait.timing import FootGeometry, GaitTiming
from coexistence.robots.constants import RobotConstants


@dataclass(frozen=True)
class EvasionParameters:
    """Everything the evasion planner needs, validated once here.

    Attributes:
        speed: |v_bar|, the unicycle speed of eq. 5.4 (m/s), > 0; the unicycle is driven
            backwards at v = -speed.
        k: steering gain of eq. 5.5 (rad/s), > 0.
        step_size: Delta, path length between consecutive footsteps (m), > 0.
        timing: single/double support durations of the evasion walk.
        step_width: lateral distance between the feet (m), > 0.
        foot: sole rectangle (support polygon, map clearance).
        lip: the LIP model (eta of the bounded CoM, eq. 3.9).
        straight_distance: path length walked after the arc (m), >= 0; the maneuver covers
            |v_bar| t_s + straight_distance.
        limits: stepping limits; Delta and k Delta t are checked against them here.
        detection: thresholds of the approach test.
        initial_double_support: opening double support of the plan (s), None for the timing's.
        side_choice_samples: samples of the clearance prediction choosing the move-aside side.
        rest_start: shift the first ZMP knot so the bounded CoM starts at rest (see
            :func:`coexistence.gait.closed_form.rest_start_zmp`); without it boundedness
            imposes an initial CoM velocity on a robot standing still.
    """

    speed: float
    k: float
    step_size: float
    timing: GaitTiming
    step_width: float
    foot: FootGeometry
    lip: LipModel
    straight_distance: float = 0.4
    limits: KinematicLimits = field(default_factory=KinematicLimits.nao)
    detection: ApproachDetection = field(default_factory=ApproachDetection)
    initial_double_support: float | None = None
    side_choice_samples: int = 48
    rest_start: bool = True

    def __post_init__(self) -> None:
        require_positive("speed |v_bar| (m/s)", self.speed)
        require_positive("k (rad/s)", self.k)
        require_positive("step_size Delta (m)", self.step_size)
        require_positive("step_width (m)", self.step_width)
        require_non_negative("straight_distance (m)", self.straight_distance)
        if self.initial_double_support is not None:
            require_non_negative("initial_double_support (s)", self.initial_double_support)
        if self.side_choice_samples < 2:
            raise ParameterError(
                f"side_choice_samples must be >= 2, got {self.side_choice_samples}"
            )
        if self.step_size > self.limits.max_step_length:
            raise ParameterError(
                f"step size Delta = {self.step_size} m exceeds max_step_length "
                f"{self.limits.max_step_length} m"
            )
        if self.turn_per_step > self.limits.max_turn_per_step:
            raise ParameterError(
                f"turn per step k Delta / |v_bar| = {self.turn_per_step:.4f} rad exceeds "
                f"max_turn_per_step {self.limits.max_turn_per_step} rad; lower k or Delta, "
                f"or raise |v_bar|"
            )

    @classmethod
    def thesis(cls, robot: RobotConstants) -> EvasionParameters:
        """Thesis ch. 7.1 (on NAO): v_bar = 0.04 m/s, k = 0.2 rad/s, Delta = 0.08 m, with the
        robot's evasion timing (NAO: single/double support 0.425 s / 0.122 s, so Delta t = 2 s
        of unicycle time, 0.4 rad per step), step width, foot and LIP. The opening double
        support (not given in the thesis) is 0.3 s: long enough for the rest start's
        anticipatory ZMP shift to stay inside the initial stance."""
        return cls(
            speed=0.04,
            k=0.2,
            step_size=0.08,
            timing=robot.evasion_timing,
            step_width=robot.step.step_width,
            foot=robot.foot,
            lip=robot.lip,
            initial_double_support=0.3,
        )

    @property
    def v_bar(self) -> float:
        """The signed driving velocity of eq. 5.4 (m/s): -speed (backwards)."""
        return -self.speed

    @property
    def sample_interval(self) -> float:
        """Delta t = Delta / |v_bar| (s of unicycle time) between footstep samples."""
        return self.step_size / self.speed

    @property
    def turn_per_step(self) -> float:
        """Largest yaw change per step, k Delta t (rad)."""
        return self.k * self.sample_interval

    @property
    def lead_time(self) -> float:
        """Opening double support of the plan (s)."""
        if self.initial_double_support is None:
            return self.timing.double_support
        return self.initial_double_support

    @property
    def path_speed(self) -> float:
        """Speed along the path of the planning-based gait, Delta / T_s (m/s): the steps are
        timed by the gait, so the footstep plan runs the unicycle path at this speed."""
        return self.step_size / self.timing.step_duration

    @property
    def time_scale(self) -> float:
        """Unicycle seconds per gait second on the planning-based path (path_speed / |v_bar|)."""
        return self.path_speed / self.speed

    def path_length(self, theta_eva: float, straight_distance: float | None = None) -> float:
        """Path length of a maneuver to theta_eva: the arc |v_bar| |theta_eva| / k plus the
        straight part (m; ``straight_distance`` if given, else the parameters'); at least one
        step."""
        straight = self.straight_distance if straight_distance is None else straight_distance
        return max(self.speed * abs(theta_eva) / self.k + straight, self.step_size)
