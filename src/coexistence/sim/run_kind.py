"""The kinds of robot scenario run and the tables each accepts, decided in one place.

A scenario file's kind is derived from its tables (or stated by ``[scenario] kind``, which
must then agree):

- ``pursuit_evasion``: a ``[pursuit_evasion]`` table (unicycles, or two reduced-model
  humanoids: thesis sec. 5.1.2, 7.2);
- ``framework``: a ``[supervisor]`` or ``[thresholds]`` table: the safety supervisor of ch. 4
  runs, the operator's ``[[events]]`` give the task;
- ``walk``: ``[gait] generator = "ismpc"`` (the default) without a supervisor: the IS-MPC walks
  the ``[[commands]]`` schedule (sec. 3.3), the supervisor switched off;
- ``planned_walk``: ``[gait] generator = "zmp_plan"``: the footstep plan of ``[zmp_plan]``, its
  ZMP interpolated and the CoM in closed form (sec. 3.2), the supervisor switched off.

Every kind runs the one loop of Fig. 4.5 (:mod:`coexistence.sim.build`); in a humanoid
``pursuit_evasion`` the robot is the evader and the pursuer a second humanoid of the world
(:mod:`coexistence.sim.pursuit_agents`). Only the unicycle game (``model = "unicycle"``, the
kinematic template of Fig. 5.5, no robot) is integrated by
:func:`coexistence.behaviors.pursuit_evasion.simulate_pursuit_evasion`. A table
a kind does not accept is an error naming the table and why (:func:`check_tables`): nothing
in a scenario file is silently ignored.
"""

from __future__ import annotations

from enum import Enum

from coexistence.errors import ScenarioError


class RunKind(Enum):
    """The kind of a robot scenario run (module docstring)."""

    PURSUIT_EVASION = "pursuit_evasion"
    FRAMEWORK = "framework"
    WALK = "walk"
    PLANNED_WALK = "planned_walk"


ALWAYS = frozenset({"scenario", "expect"})
"""Tables every kind accepts."""

WORLD = frozenset({"humans", "obstacles", "perception"})
"""The world: people and obstacles are in the scene and measured (separation, collision,
footstep clearance) whether or not a behavior reacts to them."""

FULL_BODY_ONLY = frozenset(
    {"visual_tracking", "manipulation", "add_contact", "safe_fall", "stop_actions"}
)
"""Chapter 6 behaviors that need the MuJoCo full body (head, hands, falls)."""

ESTIMATION = frozenset({"estimation"})
"""The full body's state estimation (ground truth or sensors), for any full-body run."""

ACCEPTED: dict[RunKind, frozenset[str]] = {
    RunKind.PURSUIT_EVASION: frozenset({"pursuit_evasion", "obstacles", "footstep_adaptation"}),
    RunKind.FRAMEWORK: WORLD
    | FULL_BODY_ONLY
    | ESTIMATION
    | frozenset(
        {
            "gait",
            "ismpc",
            "thresholds",
            "supervisor",
            "evasion",
            "footstep_adaptation",
            "goal_reaching",
            "events",
            "pushes",
            "sensor_faults",
        }
    ),
    RunKind.WALK: WORLD
    | ESTIMATION
    | frozenset({"gait", "ismpc", "commands", "pushes", "emergency_stop", "footstep_adaptation"}),
    RunKind.PLANNED_WALK: WORLD | ESTIMATION | frozenset({"gait", "zmp_plan"}),
}
"""The tables each kind accepts besides :data:`ALWAYS`."""

WHY: dict[tuple[RunKind, str], str] = {
    (RunKind.FRAMEWORK, "commands"): "the supervisor's task comes from [[events]] "
    "(task = 'reference_velocity' with velocity = [vx, vy, omega])",
    (RunKind.FRAMEWORK, "emergency_stop"): "the supervisor decides the stops; script a stop "
    "condition with [[events]] (contact, l_battery) instead",
    (RunKind.PLANNED_WALK, "pushes"): "on the reduced model a planned walk follows its plan "
    "exactly, a push cannot act on it; use generator = 'ismpc' (or model = 'fullbody')",
    (RunKind.WALK, "sensor_faults"): "the reaction to a sensor fault is the supervisor's "
    "input-fault stop; make it a framework run ([thresholds], the task in [[events]])",
    (RunKind.PLANNED_WALK, "ismpc"): "the [ismpc] table configures generator = 'ismpc'",
    (RunKind.WALK, "zmp_plan"): "the [zmp_plan] table configures generator = 'zmp_plan'",
}


def run_kind(tables: frozenset[str], generator: str) -> RunKind:
    """The kind of a scenario with ``tables`` present and ``[gait] generator``."""
    if "pursuit_evasion" in tables:
        return RunKind.PURSUIT_EVASION
    if "supervisor" in tables or "thresholds" in tables:
        return RunKind.FRAMEWORK
    return RunKind.PLANNED_WALK if generator == "zmp_plan" else RunKind.WALK


def check_tables(kind: RunKind, tables: frozenset[str], *, source: str, model: str) -> None:
    """Raise :class:`ScenarioError` for the first table of ``tables`` that ``kind`` (on
    ``model``) does not accept, saying why."""
    accepted = ALWAYS | ACCEPTED[kind]
    if model == "fullbody" and kind is RunKind.PLANNED_WALK:
        accepted |= {"pushes"}  # the physics acts on the body under the open-loop plan
    for table in sorted(tables - accepted):
        reason = WHY.get((kind, table))
        if reason is None:
            needs = sorted(k.value for k, names in ACCEPTED.items() if table in names)
            reason = f"it applies to {' or '.join(needs) or 'no'} runs"
        raise ScenarioError(source, table, f"does not apply to a {kind.value} run: {reason}")
    if model != "fullbody":
        for table in sorted(tables & (FULL_BODY_ONLY | ESTIMATION)):
            raise ScenarioError(
                source,
                table,
                f"needs the full body (scenario.model = 'fullbody'), got model = {model!r}",
            )
