"""Scenario files: TOML with a validated schema, loaded into typed objects.

Schema (every key is checked; unknown keys are errors)::

    [scenario]
    name = "zmp_walk"            # identifier, used in outputs
    description = "..."          # one line, shown by `coexistence scenarios`
    robot = "nao"                # "nao" (NAO-class) or "jvrc1" (HRP-4-class)
    duration = 14.0              # simulated time (s), > 0
    model = "lipm"               # "lipm": reduced model
    control_period = 0.01        # s, > 0

    [gait]
    generator = "zmp_plan"       # footsteps planned, ZMP interpolated, CoM in closed form

    [zmp_plan]                   # required when generator = "zmp_plan"
    steps = 20                   # number of steps, >= 1
    step_length = 0.08           # forward displacement per step (m)
    lateral_step = 0.0           # sideways displacement per step (m)
    turn_per_step = 0.0          # yaw change per step (rad)
    first_support = "right"      # foot that stays down during the first step
    start_time = 1.0             # s; the ZMP is held under the initial stance before it
    single_support = 0.425       # s, optional: defaults to the robot's evasion timing
    double_support = 0.122       # s, optional
    swing_height = 0.02          # m, optional: defaults to the robot's

    [ismpc]                      # when generator = "ismpc" (all keys optional, see IsMpcSection)
    formulation = "two_stage"    # "two_stage" | "single_stage" | "standard" (no stability
                                 # constraint, for comparison)
    tail = "periodic"            # "periodic" | "truncated" | "anticipative"
    horizon = 0.6                # T_h (s), a multiple of the MPC period
    k_x = 10.0                   # overrides of the robot's parameter set

    [[commands]]                 # reference velocities, robot frame, from `time` on
    time = 0.0                   # s
    vx = 0.1                     # m/s
    vy = 0.0                     # m/s
    omega = 0.0                  # rad/s

    [[pushes]]                   # pushes on the CoM, world frame
    time = 5.0                   # s
    impulse = [2.0, 0.0]         # N s (a velocity jump), or
    force = [20.0, 0.0]          # N held for
    duration = 0.1               # s
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from coexistence.errors import ParameterError, ScenarioError, UnknownChoiceError
from coexistence.robots import RobotConstants, get_robot, robot_names
from coexistence.safety.script import SupervisorScript
from coexistence.sim.commands import CommandSchedule, VelocityCommand
from coexistence.sim.disturbances import Push
from coexistence.sim.schema import NOT_IN_FILE, from_table

#: Folder of the scenarios shipped with the project.
SCENARIO_DIR = Path(__file__).resolve().parents[3] / "scenarios"


@dataclass(frozen=True)
class ScenarioSection:
    """``[scenario]``: what runs, on which robot and model, for how long."""

    name: str
    robot: str
    duration: float
    description: str = ""
    model: Literal["lipm"] = "lipm"
    control_period: float = 0.01

    def __post_init__(self) -> None:
        if self.robot not in robot_names():
            raise UnknownChoiceError("robot", self.robot, robot_names())
        if self.duration <= 0.0:
            raise ParameterError(f"duration must be > 0 s, got {self.duration}")
        if not 0.0 < self.control_period <= self.duration:
            raise ParameterError(
                f"control_period must be in (0, duration], got {self.control_period}"
            )


@dataclass(frozen=True)
class GaitSection:
    """``[gait]``: which locomotion task generator."""

    generator: Literal["zmp_plan", "ismpc"]


@dataclass(frozen=True)
class IsMpcSection:
    """``[ismpc]``: the IS-MPC (thesis sec. 3.3) and changes to the robot's parameter set.

    ``parameter_set`` defaults to the robot's ("nao" for nao, "hrp4" for jvrc1). Every other
    key, when present, overrides the set's value (SI units): ``horizon`` T_h (s), ``k_x``,
    ``k_y`` (velocity weights of eq. 3.12), ``single_support``/``double_support`` (s),
    ``initial_double_support`` (s), ``theta_max`` (rad).
    """

    parameter_set: Literal["nao", "hrp4"] | None = None
    formulation: Literal["two_stage", "single_stage", "standard"] = "two_stage"
    tail: Literal["periodic", "truncated", "anticipative"] = "periodic"
    horizon: float | None = None
    k_x: float | None = None
    k_y: float | None = None
    single_support: float | None = None
    double_support: float | None = None
    initial_double_support: float | None = None
    theta_max: float | None = None
    divergence_distance: float = 0.25


@dataclass(frozen=True)
class ZmpPlanSection:
    """``[zmp_plan]``: a planned walk of constant step displacement (thesis sec. 3.2)."""

    steps: int
    step_length: float
    lateral_step: float = 0.0
    turn_per_step: float = 0.0
    first_support: Literal["left", "right"] = "right"
    start_time: float = 1.0
    single_support: float | None = None
    double_support: float | None = None
    swing_height: float | None = None

    def __post_init__(self) -> None:
        if self.steps < 1:
            raise ParameterError(f"steps must be >= 1, got {self.steps}")
        if self.start_time < 0.0:
            raise ParameterError(f"start_time must be >= 0 s, got {self.start_time}")


@dataclass(frozen=True)
class Scenario:
    """A whole scenario file. ``source`` is the file it was read from."""

    scenario: ScenarioSection
    gait: GaitSection
    zmp_plan: ZmpPlanSection | None = None
    ismpc: IsMpcSection | None = None
    commands: tuple[VelocityCommand, ...] = ()
    pushes: tuple[Push, ...] = ()
    source: str = field(default="<memory>", metadata=NOT_IN_FILE)

    def __post_init__(self) -> None:
        if self.gait.generator == "zmp_plan" and self.zmp_plan is None:
            raise ScenarioError(
                self.source, "zmp_plan", "missing table; required when gait.generator = 'zmp_plan'"
            )
        if self.gait.generator == "ismpc" and self.ismpc is None:
            object.__setattr__(self, "ismpc", IsMpcSection())
        CommandSchedule(self.commands)  # validates the command times


def parse_scenario(table: dict[str, object], *, source: str) -> Scenario:
    """Validate a parsed TOML document into a :class:`Scenario`."""
    return from_table(Scenario, table, source=source, code_fields={"source": source})


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file; unreadable or malformed files raise :class:`ScenarioError`."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as error:
        raise ScenarioError(str(p), "", f"cannot read the file: {error.strerror}") from error
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(str(p), "", f"malformed TOML: {error}") from error
    return table


def load_scenario(path: str | Path) -> Scenario:
    """Load and validate a robot scenario file; errors name the file and the key."""
    return parse_scenario(read_toml(path), source=str(path))


def load_scenario_file(path: str | Path) -> Scenario | SupervisorScript:
    """Load any shipped kind of scenario file: a robot scenario (``[scenario]`` table) or a
    supervisor input script (``[script]`` table, schema in :mod:`coexistence.safety.script`)."""
    table = read_toml(path)
    if "script" in table:
        return SupervisorScript.from_mapping(table, source=str(path))
    return parse_scenario(table, source=str(path))


def shipped_scenarios() -> list[Path]:
    """The scenario files shipped in ``scenarios/``, sorted by name."""
    return sorted(SCENARIO_DIR.glob("*.toml"))


def resolve_scenario_path(name_or_path: str) -> Path:
    """A path as given, or the shipped scenario of that name (with or without ``.toml``)."""
    p = Path(name_or_path)
    if p.exists():
        return p
    candidate = SCENARIO_DIR / (p.name if p.suffix == ".toml" else f"{p.name}.toml")
    if candidate.exists():
        return candidate
    raise UnknownChoiceError("scenario", name_or_path, [s.stem for s in shipped_scenarios()])


def robot_of(scenario: Scenario) -> RobotConstants:
    """The robot constants the scenario names."""
    return get_robot(scenario.scenario.robot)
