"""Scenario files: TOML with a validated schema, loaded into typed objects.

Schema (every key is checked; unknown keys are errors)::

    [scenario]
    name = "zmp_walk"            # identifier, used in outputs
    description = "..."          # one line, shown by `coexistence scenarios`
    robot = "nao"                # "nao" (NAO-class) or "jvrc1" (HRP-4-class)
    duration = 14.0              # simulated time (s), > 0
    model = "lipm"               # "lipm": reduced model; "fullbody": MuJoCo full body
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

import dataclasses
import tomllib
from pathlib import Path
from typing import Any

from coexistence.data import data_dir
from coexistence.errors import ParameterError, ScenarioError, UnknownChoiceError
from coexistence.robots import RobotConstants, get_robot
from coexistence.safety.script import SupervisorScript
from coexistence.sim.expectations import validate_expectations
from coexistence.sim.scenario_model import (  # the typed model, re-exported
    MIN_PURSUIT_SEPARATION,
    AddContactSection,
    EmergencyStopSection,
    EvasionSection,
    EventSpec,
    FootstepAdaptationSection,
    GaitSection,
    GoalSection,
    IsMpcSection,
    ManipulationSection,
    PursuitEvasionSection,
    SafeFallSection,
    Scenario,
    ScenarioSection,
    StopActionsSection,
    SupervisorSection,
    VisualTrackingSection,
    ZmpPlanSection,
)
from coexistence.sim.schema import from_table
from coexistence.sim.validation import validate_scenario

#: Folder of the scenarios shipped with the package (``coexistence/data/scenarios``).
SCENARIO_DIR = data_dir("scenarios")


def parse_scenario(table: dict[str, object], *, source: str) -> Scenario:
    """Validate a parsed TOML document into a :class:`Scenario` (with the cross-table checks
    of :mod:`coexistence.sim.validation`)."""
    scenario = from_table(Scenario, table, source=source, code_fields={"source": source})
    validate_expectations(scenario.expect, duration=scenario.scenario.duration, source=source)
    return validate_scenario(scenario)


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file; unreadable or malformed files raise :class:`ScenarioError`."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError as error:
        raise ScenarioError(str(p), "", "the file does not exist") from error
    except OSError as error:
        raise ScenarioError(str(p), "", f"cannot read the file: {error.strerror}") from error
    except UnicodeDecodeError as error:
        raise ScenarioError(
            str(p), "",
            f"expected a UTF-8 text file (TOML), got byte {error.object[error.start]:#04x} at "
            f"offset {error.start}: a binary or differently encoded file",
        ) from error  # fmt: skip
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
    """The scenario files shipped with the package, sorted by name."""
    return sorted(SCENARIO_DIR.glob("*.toml"))


def resolve_scenario_path(name_or_path: str) -> Path:
    """A path as given, or the shipped scenario of that name (a bare name, with or without
    ``.toml``). A path that does not exist raises :class:`ScenarioError` saying so; a bare
    name that is neither a file nor shipped raises :class:`UnknownChoiceError` listing the
    shipped names."""
    p = Path(name_or_path)
    if p.is_dir():
        raise ScenarioError(str(p), "", "is a folder; expected a scenario file (TOML)")
    if p.exists():
        return p
    if len(p.parts) == 1:  # a bare name: a shipped scenario?
        candidate = SCENARIO_DIR / (p.name if p.suffix == ".toml" else f"{p.name}.toml")
        if candidate.exists():
            return candidate
        if p.suffix != ".toml":
            shipped = [s.stem for s in shipped_scenarios()]
            raise UnknownChoiceError("scenario", name_or_path, shipped)
    raise ScenarioError(str(p), "", "the file does not exist")


def robot_of(scenario: Scenario) -> RobotConstants:
    """The robot constants the scenario names."""
    return get_robot(scenario.scenario.robot)


def with_duration(
    scenario: Scenario | SupervisorScript, duration: float
) -> Scenario | SupervisorScript:
    """The scenario with its simulated duration replaced by ``duration`` (s, > 0); a
    pursuit-evasion's limit-cycle ``tail`` is clipped to half of it."""
    if not duration > 0.0:
        raise ParameterError(f"duration must be > 0 s, got {duration}")
    if isinstance(scenario, SupervisorScript):
        return dataclasses.replace(scenario, duration=duration)
    section = dataclasses.replace(
        scenario.scenario,
        duration=duration,
        control_period=min(scenario.scenario.control_period, duration),
    )
    pursuit = scenario.pursuit_evasion
    if pursuit is not None:
        pursuit = dataclasses.replace(pursuit, tail=min(pursuit.tail, 0.5 * duration))
    return dataclasses.replace(scenario, scenario=section, pursuit_evasion=pursuit)


__all__ = [
    "MIN_PURSUIT_SEPARATION",
    "SCENARIO_DIR",
    "AddContactSection",
    "EmergencyStopSection",
    "EvasionSection",
    "EventSpec",
    "FootstepAdaptationSection",
    "GaitSection",
    "GoalSection",
    "IsMpcSection",
    "ManipulationSection",
    "PursuitEvasionSection",
    "SafeFallSection",
    "Scenario",
    "ScenarioSection",
    "StopActionsSection",
    "SupervisorSection",
    "VisualTrackingSection",
    "ZmpPlanSection",
    "load_scenario",
    "load_scenario_file",
    "parse_scenario",
    "read_toml",
    "resolve_scenario_path",
    "robot_of",
    "shipped_scenarios",
    "with_duration",
]
