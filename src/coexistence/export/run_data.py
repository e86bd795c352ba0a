"""A run directory (``coexistence run SCENARIO --out DIR``) read into typed values.

Reads ``trajectory.npz`` and ``metrics.json`` defensively: the five arrays every run writes
(``t``, ``com``, ``com_vel``, ``zmp``, ``footsteps``) are required and checked for shape and
finiteness; everything else is optional and read when present. Obstacles, people's radii and the
safety thresholds come from ``metrics.json`` (``obstacles``, ``humans``, ``thresholds``) when it
has them, else from the run's scenario file: the one given, else a ``scenario.toml`` in the run
directory or its parent (a campaign episode: ``episodes/NNNNN/scenario.toml`` beside ``run/``),
else the shipped scenario of the run's name (which may have changed since the run); else they
are absent.

Frames and units: world frame, SI units; time ``t`` in s from the start of the run.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import CoexistenceError, ScenarioError
from coexistence.gait.timing import FootGeometry
from coexistence.safety.states import Behavior, RobotState
from coexistence.safety.thresholds import Thresholds
from coexistence.world.shapes import Disc, Polygon, Segment

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
Shape = Disc | Segment | Polygon

TRAJECTORY = "trajectory.npz"
METRICS = "metrics.json"
#: Robot states in the order of their index in the ``state`` array (``list(RobotState)``).
STATE_NAMES: tuple[str, ...] = tuple(s.value for s in RobotState)
#: Behaviors in the column order of the ``behaviors`` array (``list(Behavior)``).
BEHAVIOR_NAMES: tuple[str, ...] = tuple(b.value for b in Behavior)
#: Column names of the known (n, m) arrays turned into scalar series.
COLUMN_NAMES: dict[str, tuple[str, ...]] = {
    "com": ("x", "y", "z"),
    "com_vel": ("x", "y", "z"),
    "zmp": ("x", "y"),
    "reference": ("vx", "vy", "omega"),
    "feet_contact": ("left", "right"),
    "foot_drift": ("x", "y", "yaw"),
    "zmp_planned": ("x", "y"),
    "com_planned": ("x", "y", "z"),
}
#: Arrays that are not scalar series (drawn or exported as their own kind of message).
NOT_SCALAR = frozenset({"t", "footsteps", "humans", "q", "state", "behaviors", "object_distance"})


@dataclass(frozen=True)
class Obstacle:
    """A static obstacle: ``shape`` (world, m), ``height`` (m) and whether the map knows it."""

    name: str
    shape: Shape
    height: float = 1.0
    mapped: bool = True


@dataclass(frozen=True)
class Person:
    """A person: ``positions`` (n, 2) m, NaN while absent; footprint ``radius`` (m)."""

    name: str
    radius: float
    height: float
    positions: FloatArray


@dataclass(frozen=True)
class Transition:
    """A state change of the supervisor (from ``metrics.json`` ``transitions``)."""

    time: float
    from_state: str
    to_state: str
    behavior: str | None
    cause: str


@dataclass(frozen=True)
class Supervisor:
    """The supervisor over the run.

    Attributes:
        state: (n,) index into :data:`STATE_NAMES`.
        behaviors: (n, 7) active flags in :data:`BEHAVIOR_NAMES` order, None if not recorded.
        transitions: the state changes, in time order.
    """

    state: NDArray[np.int64]
    behaviors: BoolArray | None
    transitions: tuple[Transition, ...] = ()

    def state_name(self, i: int) -> str:
        """The state at sample ``i``."""
        return STATE_NAMES[int(self.state[i])]

    def active_behaviors(self, i: int) -> tuple[str, ...]:
        """The behaviors active at sample ``i`` (empty when not recorded)."""
        if self.behaviors is None:
            return ()
        return tuple(n for n, on in zip(BEHAVIOR_NAMES, self.behaviors[i], strict=True) if on)


@dataclass(frozen=True)
class RunData:
    """One run (n samples, k footsteps); world frame, SI units.

    Attributes:
        run_dir: the directory read.
        scenario, robot, model: from ``metrics.json`` ("" when absent).
        t: (n,) s, strictly increasing.
        com: (n, 3) m; com_vel: (n, 3) m/s; zmp: (n, 2) m.
        footsteps: (k, 5): touch-down time (s), x (m), y (m), yaw (rad), side (+1 left, -1 right).
        foot: sole rectangle (m).
        people: one per person (empty without ``humans``).
        obstacles: static obstacles (empty when none is known).
        thresholds: the safety thresholds of sec. 4.4, None when unknown.
        supervisor: None for runs without the framework's supervisor.
        q: (n, nq) full-body configuration (free joint then hinges, MJCF order), None otherwise.
        scalars: every scalar series over time, name -> (n,) (non-finite: not available).
        metrics: the content of ``metrics.json``.
    """

    run_dir: Path
    scenario: str
    robot: str
    model: str
    t: FloatArray
    com: FloatArray
    com_vel: FloatArray
    zmp: FloatArray
    footsteps: FloatArray
    foot: FootGeometry
    people: tuple[Person, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    thresholds: Thresholds | None = None
    supervisor: Supervisor | None = None
    q: FloatArray | None = None
    scalars: Mapping[str, FloatArray] = field(default_factory=dict)
    metrics: Mapping[str, Any] = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Number of samples."""
        return int(self.t.shape[0])

    def index_at(self, time: float) -> int:
        """Index of the last sample at or before ``time`` (s), clipped to the run."""
        return int(np.clip(np.searchsorted(self.t, time, side="right") - 1, 0, self.n - 1))


def load_run(run_dir: str | Path, scenario_file: str | Path | None = None) -> RunData:
    """Read ``run_dir`` (see the module docstring); ``scenario_file`` is the scenario it ran.

    Raises:
        ScenarioError: a required file or array is missing, has the wrong shape or is not
            finite; the message names the file and the key.
    """
    folder = Path(run_dir)
    if not folder.is_dir():
        raise ScenarioError(str(folder), "", "expected a run directory (coexistence run --out)")
    metrics = _read_metrics(folder / METRICS)
    arrays = _read_arrays(folder / TRAJECTORY)
    npz = str(folder / TRAJECTORY)
    t = _required(arrays, npz, "t", None)
    n = t.shape[0]
    if n < 1 or (n > 1 and not np.all(np.diff(t) > 0.0)):
        raise ScenarioError(npz, "t", f"expected at least one strictly increasing time, got {n}")
    com = _required(arrays, npz, "com", (n, 3))
    com_vel = _required(arrays, npz, "com_vel", (n, 3))
    zmp = _required(arrays, npz, "zmp", (n, 2))
    footsteps = _required(arrays, npz, "footsteps", (-1, 5))
    scenario_name = str(metrics.get("scenario", ""))
    robot = str(metrics.get("robot", ""))
    world = _world(folder / METRICS, metrics, _scenario_path(folder, scenario_name, scenario_file))
    people = _people(arrays, npz, n, world.humans)
    return RunData(
        run_dir=folder,
        scenario=scenario_name,
        robot=robot,
        model=str(metrics.get("model", "")),
        t=t,
        com=com,
        com_vel=com_vel,
        zmp=zmp,
        footsteps=footsteps,
        foot=_foot(robot),
        people=people,
        obstacles=world.obstacles,
        thresholds=world.thresholds,
        supervisor=_supervisor(arrays, npz, n, metrics),
        q=_optional(arrays, npz, "q", (n, -1)),
        scalars=_scalars(arrays, n),
        metrics=metrics,
    )


def _read_metrics(path: Path) -> dict[str, Any]:
    if not path.exists():
        raise ScenarioError(str(path), "", "missing: expected the run's metrics.json")
    try:
        content = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as error:
        raise ScenarioError(str(path), "", f"not valid JSON: {error}") from error
    if not isinstance(content, dict):
        raise ScenarioError(str(path), "", f"expected a JSON object, got {type(content).__name__}")
    return content


def _read_arrays(path: Path) -> dict[str, np.ndarray]:
    if not path.exists():
        raise ScenarioError(str(path), "", "missing: expected the run's trajectory.npz")
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: np.asarray(z[k]) for k in z.files}
    except (OSError, ValueError) as error:
        raise ScenarioError(str(path), "", f"not a readable .npz file: {error}") from error


def _check_shape(path: str, key: str, a: np.ndarray, shape: tuple[int, ...] | None) -> None:
    if shape is None:
        ok = a.ndim == 1
        expected = "(n,)"
    else:
        ok = a.ndim == len(shape) and all(s in (-1, d) for s, d in zip(shape, a.shape, strict=True))
        expected = "(" + ", ".join("*" if s == -1 else str(s) for s in shape) + ")"
    if not ok:
        raise ScenarioError(path, key, f"expected shape {expected}, got {a.shape}")


def _required(
    arrays: Mapping[str, np.ndarray], path: str, key: str, shape: tuple[int, ...] | None
) -> FloatArray:
    if key not in arrays:
        raise ScenarioError(path, key, f"missing; the file has {', '.join(sorted(arrays))}")
    a = np.asarray(arrays[key], dtype=float)
    _check_shape(path, key, a, shape)
    if not np.isfinite(a).all():
        raise ScenarioError(path, key, f"expected finite values, {np.sum(~np.isfinite(a))} are not")
    a.setflags(write=False)
    return a


def _optional(
    arrays: Mapping[str, np.ndarray], path: str, key: str, shape: tuple[int, ...] | None
) -> FloatArray | None:
    return _required(arrays, path, key, shape) if key in arrays else None


def _foot(robot: str) -> FootGeometry:
    """The robot's sole, or a NAO-sized one (0.16 x 0.08 m) for an unknown robot."""
    from coexistence.robots import get_robot

    try:
        return get_robot(robot).foot
    except CoexistenceError:
        return FootGeometry(length=0.16, width=0.08)


@dataclass(frozen=True)
class _World:
    obstacles: tuple[Obstacle, ...] = ()
    thresholds: Thresholds | None = None
    humans: tuple[tuple[str, float, float], ...] = ()  # name, radius (m), height (m)


def _scenario_path(folder: Path, name: str, given: str | Path | None) -> Path | None:
    """The scenario file of the run (see the module docstring), None if none is found."""
    from coexistence.sim.scenario import SCENARIO_DIR

    if given is not None:
        path = Path(given)
        if not path.is_file():
            raise ScenarioError(str(path), "", "missing: expected the run's scenario file")
        return path
    for candidate in (folder / "scenario.toml", folder.parent / "scenario.toml"):
        if candidate.is_file():
            return candidate
    shipped = SCENARIO_DIR / f"{name}.toml"
    return shipped if name and shipped.is_file() else None


def _world(metrics_path: Path, metrics: Mapping[str, Any], scenario: Path | None) -> _World:
    """Obstacles, thresholds and people from metrics.json (its ``world`` table, written by
    every robot run), else from the scenario file."""
    world = metrics.get("world")
    if isinstance(world, dict):  # the run's own world, unless a top-level key overrides it
        keys = ("obstacles", "thresholds", "humans")
        metrics = {**world, **{k: metrics[k] for k in keys if k in metrics}}
    from_file = _world_from_scenario(scenario) if scenario is not None else _World()
    obstacles = from_file.obstacles
    if "obstacles" in metrics:
        obstacles = tuple(
            _obstacle(str(metrics_path), f"obstacles[{i}]", entry)
            for i, entry in enumerate(_list(str(metrics_path), "obstacles", metrics["obstacles"]))
        )
    thresholds = from_file.thresholds
    if metrics.get("thresholds") is not None:
        entry = metrics["thresholds"]
        if not isinstance(entry, dict):
            raise ScenarioError(str(metrics_path), "thresholds", f"expected an object: {entry!r}")
        names = {f.name for f in dataclasses.fields(Thresholds)}
        try:
            thresholds = Thresholds(**{k: v for k, v in entry.items() if k in names})
        except (TypeError, CoexistenceError) as error:
            raise ScenarioError(str(metrics_path), "thresholds", str(error)) from error
    humans = from_file.humans
    if "humans" in metrics:
        humans = tuple(
            (
                str(h.get("name", f"person {i}")),
                float(h.get("radius", 0.25)),
                float(h.get("height", 1.7)),
            )
            for i, h in enumerate(_list(str(metrics_path), "humans", metrics["humans"]))
        )
    return _World(obstacles, thresholds, humans)


def _list(path: str, key: str, value: Any) -> list[dict[str, Any]]:
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise ScenarioError(path, key, f"expected a list of objects, got {value!r}")
    return value


def _obstacle(path: str, key: str, entry: Mapping[str, Any]) -> Obstacle:
    """An obstacle from the fields of a ``[[obstacles]]`` table (sim/world_spec.py)."""
    from coexistence.sim.world_spec import ObstacleSpec

    names = {f.name for f in dataclasses.fields(ObstacleSpec)}
    unknown = sorted(set(entry) - names)
    if unknown:
        raise ScenarioError(path, key, f"unknown keys {unknown}; valid: {sorted(names)}")
    values = {k: _tuples(v) for k, v in entry.items()}
    try:
        spec = ObstacleSpec(**values)
    except (TypeError, CoexistenceError) as error:
        raise ScenarioError(path, key, str(error)) from error
    return Obstacle(spec.name, spec.build_shape(), spec.height, spec.mapped)  # type: ignore[arg-type]


def _tuples(value: Any) -> Any:
    return tuple(_tuples(v) for v in value) if isinstance(value, list) else value


def _world_from_scenario(path: Path) -> _World:
    """The world of scenario file ``path`` (empty if it is not a robot scenario)."""
    from coexistence.sim.scenario import Scenario, load_scenario_file

    loaded = load_scenario_file(path)  # a ScenarioError names the file and the key
    if not isinstance(loaded, Scenario):
        return _World()
    thresholds = loaded.thresholds
    if thresholds is None and loaded.supervisor is not None:
        thresholds = Thresholds()  # the supervisor runs on the default thresholds
    return _World(
        obstacles=tuple(
            Obstacle(o.name, o.build_shape(), o.height, o.mapped)  # type: ignore[arg-type]
            for o in loaded.obstacles
        ),
        thresholds=thresholds,
        humans=tuple((h.name, h.radius, h.height) for h in loaded.humans),
    )


def _people(
    arrays: Mapping[str, np.ndarray],
    path: str,
    n: int,
    humans: tuple[tuple[str, float, float], ...],
) -> tuple[Person, ...]:
    if "humans" not in arrays:
        return ()
    positions = np.asarray(arrays["humans"], dtype=float)
    _check_shape(path, "humans", positions, (n, -1, 2))
    if np.any(np.isinf(positions)):
        raise ScenarioError(path, "humans", "expected finite positions or NaN (absent)")
    people = []
    for i in range(positions.shape[1]):
        name, radius, height = humans[i] if i < len(humans) else (f"person {i}", 0.25, 1.7)
        p = positions[:, i].copy()
        p.setflags(write=False)
        people.append(Person(name, radius, height, p))
    return tuple(people)


def _supervisor(
    arrays: Mapping[str, np.ndarray], path: str, n: int, metrics: Mapping[str, Any]
) -> Supervisor | None:
    if "state" not in arrays:
        return None
    raw = _required(arrays, path, "state", None)
    if raw.shape != (n,) or np.any(raw != np.round(raw)) or raw.min() < 0:
        raise ScenarioError(path, "state", f"expected (n,) indices into {STATE_NAMES}")
    if raw.max() >= len(STATE_NAMES):
        raise ScenarioError(path, "state", f"index {raw.max():g} beyond {STATE_NAMES}")
    behaviors = None
    if "behaviors" in arrays:
        b = _required(arrays, path, "behaviors", (n, len(BEHAVIOR_NAMES)))
        behaviors = b > 0.5
    transitions = tuple(
        Transition(
            float(e["time"]),
            str(e["from"]),
            str(e["to"]),
            None if e.get("behavior") is None else str(e["behavior"]),
            str(e.get("cause", "")),
        )
        for e in metrics.get("transitions", [])
        if isinstance(e, dict) and {"time", "from", "to"} <= set(e)
    )
    return Supervisor(raw.astype(np.int64), behaviors, transitions)


def _scalars(arrays: Mapping[str, np.ndarray], n: int) -> dict[str, FloatArray]:
    """Every (n,) array, and the columns of every (n, m <= 6) array, as float series."""
    out: dict[str, FloatArray] = {}
    for key in sorted(arrays):
        if key in NOT_SCALAR:
            continue
        a = np.asarray(arrays[key])
        if a.dtype.kind not in "biuf" or a.shape[:1] != (n,):
            continue
        a = a.astype(float)
        if a.ndim == 1:
            out[key] = a
        elif a.ndim == 2 and 1 <= a.shape[1] <= 6:
            names = COLUMN_NAMES.get(key, tuple(str(j) for j in range(a.shape[1])))
            if len(names) != a.shape[1]:
                names = tuple(str(j) for j in range(a.shape[1]))
            for j, column in enumerate(names):
                out[f"{key}.{column}"] = a[:, j]
    for a in out.values():
        a.setflags(write=False)
    return out


def finite_or_none(value: float) -> float | None:
    """``value`` as a float, or None when it is NaN or infinite (JSON has no NaN)."""
    return float(value) if math.isfinite(value) else None
