"""The feedback settings of the whole-body execution of a locomotion output: the LIP observer,
the footstep-drift estimate, the heading hold, the task mapping (CoM offset, capture-point
feedback, gaze, touch-down) and the feed-forwards (see :mod:`coexistence.plants.mujoco.
fullbody_loop` for the loop they serve and the reasons for each)."""

from __future__ import annotations

from dataclasses import dataclass

from coexistence.errors import ParameterError, require_non_negative, require_positive
from coexistence.robots import get_robot
from coexistence.robots.fullbody import FullBodyConstants


@dataclass(frozen=True)
class LoopSettings:
    """Parameters of the task mapping (SI units).

    Attributes:
        com_height: CoM height above the floor kept while walking (m), the LIP height.
        offset_time_constant: time constant of the CoM-offset estimate (s); 0 takes the offset
            as it is measured (incremental mapping: the IK CoM moves by the plan's increment
            from the measured CoM; the right choice for a generator fed the measured state).
        offset_hold_error: while the robot stands (a standing output: no swing foot, a phase
            without end), the CoM-offset estimate is frozen when the measured capture point
            is more than this (m) from the plan's (conditional integration). The estimate
            integrates the CoM error with gain 1 / ``offset_time_constant``: after a push or a
            person's touch it took the displacement for sag and drove the CoM back past the
            stance, and JVRC-1 rocked from one sole edge to the other with a growing
            amplitude until it fell (``walk_into_fullbody``, docs/fullbody.md). None: never
            frozen.
        dcm_gain: capture-point feedback gain k (dimensionless, 0 = off); for open-loop
            generators only (see the module docstring).
        gaze_distance: the head looks at a point this far ahead of the CoM (m), at gaze height.
        touchdown_depth: the swing sole is aimed this far below the floor at touch-down (m),
            ramped in over the last quarter of the swing, so that the foot lands firmly
            despite the servo lag instead of hovering.
        impulse_duration: an impulse push J (N s) is applied as the force J / this (s).
        velocity_feedforward: add the servo velocity feed-forward (:class:`ServoFeedForward`).
        sag_feedforward: add the gravity-sag feed-forward (:mod:`.sag`) to the set points.
        observer_com_gain, observer_velocity_gain, observer_zmp_gain: per-period gains L
            (0..1) of the :class:`LipObserver` on the measured CoM, CoM velocity and ZMP (1 =
            feed the measurement as it is, 0 = the generator's own prediction).
        drift_time_constant: time constant (s) of the :class:`FootDrift` estimate; ``None``
            turns the footstep-drift compensation off (the measured state is fed as it is).
        heading_gain: k_psi (1/s) of the heading hold (module docstring): the turning rate
            asked of the generator is omega + k_psi (psi_goal - psi_measured); 0 = off (also
            off without the drift estimate).
        heading_deadband: the hold acts once the heading error exceeds this (rad) and until it
            is below a quarter of it: in between the generator's footstep yaws stay constant,
            which keeps the IS-MPC on its cached workspaces (a correction every tick would
            change every yaw of the horizon and triple NAO's MPC time).
    """

    com_height: float
    offset_time_constant: float = 0.2
    offset_hold_error: float | None = 0.01
    dcm_gain: float = 0.0
    gaze_distance: float = 2.0
    touchdown_depth: float = 0.0
    impulse_duration: float = 0.01
    velocity_feedforward: bool = True
    sag_feedforward: bool = True
    observer_com_gain: float = 0.05
    observer_velocity_gain: float = 0.05
    observer_zmp_gain: float = 0.0
    drift_time_constant: float | None = 0.3
    heading_gain: float = 0.5
    heading_deadband: float = 0.02

    def __post_init__(self) -> None:
        require_positive("com_height (m)", self.com_height)
        require_non_negative("offset_time_constant (s)", self.offset_time_constant)
        require_non_negative("dcm_gain", self.dcm_gain)
        if self.offset_hold_error is not None:
            require_positive("offset_hold_error (m)", self.offset_hold_error)
        require_positive("gaze_distance (m)", self.gaze_distance)
        require_non_negative("touchdown_depth (m)", self.touchdown_depth)
        require_positive("impulse_duration (s)", self.impulse_duration)
        if self.drift_time_constant is not None:
            require_positive("drift_time_constant (s)", self.drift_time_constant)
        require_non_negative("heading_gain (1/s)", self.heading_gain)
        require_non_negative("heading_deadband (rad)", self.heading_deadband)
        for name in ("observer_com_gain", "observer_velocity_gain", "observer_zmp_gain"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ParameterError(f"{name} must be in [0, 1], got {value!r}")


def default_settings(robot: FullBodyConstants) -> LoopSettings:
    """The tuned loop settings of a robot: its gait-level LIP height (see
    :mod:`coexistence.robots.jvrc1` for why JVRC-1 walks at its standing height), capture-point
    gain 0.5 and the observer gains 0.05 (0.2 s) on the CoM and its velocity."""
    return LoopSettings(com_height=get_robot(robot.name).lip.com_height, dcm_gain=0.5)
