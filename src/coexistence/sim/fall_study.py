"""Validation of r_fall (thesis sec. 4.3, Fig. 4.3) and of the safe fall (sec. 6.1) on the
MuJoCo full body.

- :func:`scenario_fall_risk`: a shipped full-body walking scenario run as ``coexistence run``
  does (:func:`~coexistence.sim.runner.run_scenario`: settle, the robot's IS-MPC, the
  emergency stop on a final zero command, the scenario's pushes), r_fall recorded every tick
  (:class:`~coexistence.perception.fall_risk.FallRiskFilter` of the measured
  :func:`~coexistence.plants.mujoco.balance.balance_sample`, the swing foot's planned touch-down
  mapped from the frame of the plan to the world by the footstep drift). Normal walking must
  stay below r_fall_low.
- :func:`push_study`: a standing robot (the standing controller: ``StandingGenerator`` through
  the ``FullBodyExecutor``, as the framework robot stands) pushed by impulses of increasing size
  in several directions; per push: fell or not, max r_fall, and the lead time from r_fall
  crossing r_fall_high to the fall detection (``RobotState.fell``).
- :func:`impact_study`: the same provoked falls continued :data:`AFTER_FALL` s after the fall
  detection, without the safe fall (the standing controller commands until the fall, then the
  last set points are held, as ``FullBodyRobot`` does) or with it (at r_fall > r_fall_high the
  :class:`~coexistence.plants.mujoco.fall_controller.FallController` takes over with the plan of
  :func:`~coexistence.behaviors.safe_fall.plan_fall`, hazards from a person placed near the
  natural fall direction in some trials). Recorded: the speed of the head and torso bodies at
  their first floor impact (the speed of the body's CoM at the last physics step (1 ms) before
  one of its geoms first touches the floor) and the largest speed within +-0.05 s of it; the
  achieved fall direction and the clearance to the person.

Directions: world frame, the robot faces +x at the start; 0 deg = pushed forwards (from
behind), counter-clockwise. Impulses are CoM velocity changes J / m (m/s), applied as the
force J / :data:`PUSH_DURATION` on the torso's CoM.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.behaviors.safe_fall import FallPlan, SafeFallParameters, plan_fall
from coexistence.control import KinematicController
from coexistence.errors import ParameterError, require_positive
from coexistence.gait.footsteps import Footstep
from coexistence.gait.locomotion import VelocityReference
from coexistence.gait.planned_gait import StandingGenerator
from coexistence.perception.fall_risk import FallRisk, FallRiskFilter, FallRiskParameters, fall_risk
from coexistence.plants.mujoco.balance import balance_sample
from coexistence.plants.mujoco.fall_controller import FallController
from coexistence.plants.mujoco.framework_robot import SETTLE_TIME
from coexistence.plants.mujoco.fullbody_loop import (
    FullBodyExecutor,
    settle,
)
from coexistence.plants.mujoco.gaits import standing_feet as measured_feet
from coexistence.plants.mujoco.scene import FullBodyScene, PersonSpec, SceneSpec, build_scene
from coexistence.plants.mujoco.simulation import FullBodySimulation
from coexistence.plants.mujoco.state import RobotState, detect_fall, robot_floor_contacts
from coexistence.plants.mujoco.threads import single_threaded_blas
from coexistence.robots import get_fullbody, get_robot
from coexistence.safety.thresholds import Thresholds
from coexistence.sim.scenario import (
    Scenario,
    load_scenario,
    resolve_scenario_path,
    with_duration,
)

FloatArray = NDArray[np.float64]

R_FALL_LOW = Thresholds().r_fall_low
R_FALL_HIGH = Thresholds().r_fall_high

WALKING_SCENARIOS = (
    "fullbody_walk_nao",
    "fullbody_walk_jvrc1",
    "fullbody_push_jvrc1",
    "fullbody_estop_nao",
)
"""The shipped full-body walking runs r_fall is validated on."""

PUSH_DURATION = 0.1
"""Duration (s) of the force that applies a push impulse."""

PUSH_DELAY = 0.2
"""Standing time (s) after the settle before the push."""

AFTER_FALL = 1.5
"""Simulated time (s) after the fall detection in the impact study (the body comes to rest)."""

IMPACT_WINDOW = 0.05
"""Half-width (s) of the window around the first impact for the peak speed."""

HEAD_BODY = {"nao": "Head", "jvrc1": "NECK_P_S"}
"""The head body of each robot (the one the gaze site is on)."""


# ------------------------------------------------------------------------ walking scenarios
@dataclass(frozen=True)
class RiskTrace:
    """r_fall over one run, one sample per control period (at its end).

    Attributes:
        name: scenario or trial name.
        t: times (s) (scenario time: 0 at the end of the settle), shape (n,).
        r_fall: the filtered r_fall (:class:`FallRiskFilter`), shape (n,).
        raw: the unfiltered r_fall (:func:`fall_risk`), (n,).
        capture_risk, zmp_risk, tilt_risk: the terms, (n,).
        capture_margin: signed distance of the capture point to the viable region (m), (n,).
        fell: the robot fell; fall_time: when it was detected (s), else None.
    """

    name: str
    t: FloatArray
    r_fall: FloatArray
    raw: FloatArray
    capture_risk: FloatArray
    zmp_risk: FloatArray
    tilt_risk: FloatArray
    capture_margin: FloatArray
    fell: bool
    fall_time: float | None

    @property
    def max_r_fall(self) -> float:
        return float(np.max(self.r_fall)) if len(self.r_fall) else 0.0

    @property
    def time_of_max(self) -> float:
        return float(self.t[int(np.argmax(self.r_fall))]) if len(self.t) else 0.0

    def crossing(self, level: float) -> float | None:
        """First time (s) r_fall exceeds ``level``, None if never."""
        above = np.flatnonzero(self.r_fall > level)
        return float(self.t[above[0]]) if len(above) else None

    def summary(self) -> dict[str, object]:
        """Max r_fall, when, the terms' maxima, fell/fall time (for JSON)."""
        return {
            "name": self.name,
            "max_r_fall": self.max_r_fall,
            "time_of_max_s": self.time_of_max,
            "max_capture_risk": float(np.max(self.capture_risk, initial=0.0)),
            "max_zmp_risk": float(np.max(self.zmp_risk, initial=0.0)),
            "max_tilt_risk": float(np.max(self.tilt_risk, initial=0.0)),
            "min_capture_margin_m": float(np.min(self.capture_margin, initial=np.inf)),
            "fell": self.fell,
            "fall_time_s": self.fall_time,
        }


class _Recorder:
    """r_fall of each state, collected into a :class:`RiskTrace`."""

    def __init__(self, scene: FullBodyScene, params: FallRiskParameters, dt: float) -> None:
        self.scene = scene
        self.params = params
        self.foot = get_robot(scene.robot.name).foot
        self.filter = FallRiskFilter(params)
        self.dt = dt
        self.rows: list[tuple[float, float, float, float, float, float, float]] = []
        self.last: FallRisk | None = None

    def add(self, t: float, state: RobotState, next_touchdown: Footstep | None = None) -> float:
        sample = balance_sample(state, self.scene, self.foot, next_touchdown=next_touchdown)
        risk = fall_risk(sample, self.params)
        value = self.filter.update(risk, self.dt)
        self.last = risk
        self.rows.append((t, value, risk.value, risk.capture_risk, risk.zmp_risk,
                          risk.tilt_risk, risk.capture_margin))  # fmt: skip
        return value

    def trace(self, name: str, fell: bool, fall_time: float | None) -> RiskTrace:
        a = np.array(self.rows, dtype=float).reshape(-1, 7)
        t, value, raw, cp, zmp, tilt, margin = (a[:, i].copy() for i in range(7))
        return RiskTrace(name, t, value, raw, cp, zmp, tilt, margin, fell, fall_time)


def scenario_fall_risk(name_or_path: str | Path, *, duration: float | None = None) -> RiskTrace:
    """Run a shipped full-body scenario through the one loop
    (:func:`~coexistence.sim.runner.run_scenario`) and trace r_fall every tick (the robot's
    :meth:`FallRiskParameters.for_robot`, as the supervisor reads it); ``duration`` (s) cuts
    it."""
    from coexistence.sim.runner import run_scenario

    scenario = load_scenario(resolve_scenario_path(str(name_or_path)))
    if duration is not None:
        cut = with_duration(scenario, duration)
        assert isinstance(cut, Scenario)
        scenario = cut
    result = run_scenario(scenario)
    rec, m = result.recording, result.metrics_json()
    e = rec.extra
    fall_time = m.get("fall_time_s")
    return RiskTrace(
        scenario.scenario.name, rec.t.copy(), e["r_fall"].copy(), e["r_fall_raw"],
        e["capture_risk"], e["zmp_risk"], e["tilt_risk"], e["capture_margin"],
        bool(m.get("fell")), float(fall_time) if isinstance(fall_time, float) else None,
    )  # fmt: skip


# ------------------------------------------------------------------------ provoked falls
@dataclass(frozen=True)
class PushTrial:
    """One push on the standing robot (module docstring for the directions).

    Attributes:
        direction_deg: push direction (deg, world; 0 = forwards).
        speed: CoM velocity change J / m (m/s), > 0.
        person_offset_deg: with a value, a person (capsule of :data:`PERSON_RADIUS`) stands
            :data:`PERSON_DISTANCE` robot heights away at this angle (deg) from the push
            direction (near the natural fall direction); None: nobody.
    """

    direction_deg: float
    speed: float
    person_offset_deg: float | None = None

    def __post_init__(self) -> None:
        require_positive("push speed (m/s)", self.speed)
        if not math.isfinite(self.direction_deg):
            raise ParameterError(f"push direction must be finite, got {self.direction_deg!r}")


PERSON_RADIUS = 0.25
"""Radius (m) of the person of a :class:`PushTrial` with ``person_offset_deg``."""

PERSON_DISTANCE = 0.9
"""Distance of that person's axis from the robot, in robot heights (2.2 standing CoM heights:
NAO 0.51 m, JVRC-1 1.58 m): within reach of a fall towards them."""


@dataclass
class _Standing:
    """A settled standing robot under the standing controller (module docstring)."""

    scene: FullBodyScene
    sim: FullBodySimulation
    executor: FullBodyExecutor
    generator: StandingGenerator
    person: FloatArray | None

    def tick(self) -> None:
        lip = self.executor.observe()
        out = self.generator.step(self.sim.time, lip, VelocityReference())
        self.executor.execute(self.sim.time, out)


def _person_position(name: str, trial: PushTrial) -> FloatArray | None:
    if trial.person_offset_deg is None:
        return None
    h = 2.2 * get_fullbody(name).standing_com_height * PERSON_DISTANCE
    a = math.radians(trial.direction_deg + trial.person_offset_deg)
    return np.array([h * math.cos(a), h * math.sin(a)])


def _standing(name: str, trial: PushTrial) -> _Standing:
    """Build, settle and push (at :data:`PUSH_DELAY` from now) the standing robot."""

    body = get_fullbody(name)
    person = _person_position(name, trial)
    people = () if person is None else (
        PersonSpec("bystander", (float(person[0]), float(person[1])), radius=PERSON_RADIUS),
    )  # fmt: skip
    scene = build_scene(body, SceneSpec(people=people))
    sim = FullBodySimulation(scene)
    controller = KinematicController(body, scene.model)
    settle(sim, controller, duration=SETTLE_TIME)
    executor = FullBodyExecutor(sim, controller)
    generator = StandingGenerator(measured_feet(sim), executor.observe().com)
    mass = sim.weight / -float(scene.model.opt.gravity[2])
    a = math.radians(trial.direction_deg)
    force = trial.speed * mass / PUSH_DURATION * np.array([math.cos(a), math.sin(a), 0.0])
    sim.push(force, PUSH_DURATION, start=sim.time + PUSH_DELAY)
    return _Standing(scene, sim, executor, generator, person)


@dataclass(frozen=True)
class PushOutcome:
    """The r_fall record of one push on the standing robot (times from the push start, s).

    Attributes:
        robot: robot name; trial: the push.
        impulse: J (N s).
        fell: the fall was detected; fall_time: when (s), else None.
        max_r_fall: the largest filtered r_fall.
        crossing_time: first r_fall > r_fall_high (s), None if never.
        lead_time: fall_time - crossing_time (s) for a fall that crossed, else None.
        trace: r_fall over the run (times from the push start).
    """

    robot: str
    trial: PushTrial
    impulse: float
    fell: bool
    fall_time: float | None
    max_r_fall: float
    crossing_time: float | None
    lead_time: float | None
    trace: RiskTrace = field(repr=False)

    def summary(self) -> dict[str, object]:
        return {
            "robot": self.robot,
            "direction_deg": self.trial.direction_deg,
            "speed_m_s": self.trial.speed,
            "impulse_Ns": self.impulse,
            "fell": self.fell,
            "fall_time_s": self.fall_time,
            "max_r_fall": self.max_r_fall,
            "crossing_time_s": self.crossing_time,
            "lead_time_s": self.lead_time,
        }


def push_outcome(
    name: str,
    trial: PushTrial,
    *,
    params: FallRiskParameters | None = None,
    duration: float = 4.0,
    r_fall_high: float = R_FALL_HIGH,
) -> PushOutcome:
    """Push the standing robot ``name`` (module docstring) and follow r_fall for ``duration``
    (s) after the push starts, or until the fall is detected."""
    params = params or FallRiskParameters.for_robot(name)
    rig = _standing(name, trial)
    dt = rig.scene.robot.control_period
    recorder = _Recorder(rig.scene, params, dt)
    t_push = rig.sim.time + PUSH_DELAY
    fall_time = None
    with single_threaded_blas():
        for _ in range(round((PUSH_DELAY + duration) / dt)):
            rig.tick()
            state = rig.executor.state
            recorder.add(state.time - t_push, state)
            if state.fell:
                fall_time = state.time - t_push
                break
    trace = recorder.trace(f"{name} {trial.direction_deg:g} deg {trial.speed:g} m/s",
                           fall_time is not None, fall_time)  # fmt: skip
    crossing = trace.crossing(r_fall_high)
    lead = fall_time - crossing if (fall_time is not None and crossing is not None) else None
    mass = rig.sim.weight / -float(rig.scene.model.opt.gravity[2])
    return PushOutcome(
        name, trial, trial.speed * mass, fall_time is not None, fall_time, trace.max_r_fall,
        crossing, lead, trace,
    )  # fmt: skip


def push_study(
    name: str,
    directions_deg: Sequence[float],
    speeds: Sequence[float],
    *,
    params: FallRiskParameters | None = None,
    duration: float = 4.0,
    progress: Callable[[PushOutcome], None] | None = None,
) -> list[PushOutcome]:
    """Every direction x speed of :func:`push_outcome` on robot ``name``."""
    out = []
    for d in directions_deg:
        for v in speeds:
            outcome = push_outcome(name, PushTrial(d, v), params=params, duration=duration)
            out.append(outcome)
            if progress is not None:
                progress(outcome)
    return out


# ------------------------------------------------------------------------ impact study
@dataclass(frozen=True)
class BodyImpact:
    """The first floor impact of one body (m/s, s from the push start).

    Attributes:
        time: the first physics step at which one of its geoms touches the floor.
        speed: the speed of its CoM at the physics step (1 ms) before.
        peak_speed: the largest speed of its CoM within +-:data:`IMPACT_WINDOW` of it.
    """

    time: float
    speed: float
    peak_speed: float


@dataclass(frozen=True)
class ImpactOutcome:
    """One provoked fall of the impact study (module docstring; times from the push start).

    Attributes:
        robot, trial: as :class:`PushOutcome`; with_behavior: the safe fall ran.
        fell, fall_time: the fall detection (s).
        crossing_time: first r_fall > r_fall_high (s), None if never.
        plan: the fall plan made at the crossing (executed only with the behavior).
        head, torso: their first floor impacts (None: never touched the floor).
        achieved_direction: direction (rad, world) of the CoM's displacement at the end of the
            run from the support centre at the crossing (at the fall without a crossing).
        person_min_distance: smallest robot-person distance (m) over the run (None: no one);
            person_contact: the robot touched the person.
    """

    robot: str
    trial: PushTrial
    with_behavior: bool
    fell: bool
    fall_time: float | None
    crossing_time: float | None
    plan: FallPlan | None
    head: BodyImpact | None
    torso: BodyImpact | None
    achieved_direction: float | None
    person_min_distance: float | None
    person_contact: bool

    def summary(self) -> dict[str, object]:
        def impact(b: BodyImpact | None) -> dict[str, float] | None:
            return None if b is None else dataclasses.asdict(b)

        plan = self.plan
        return {
            "robot": self.robot,
            "direction_deg": self.trial.direction_deg,
            "speed_m_s": self.trial.speed,
            "person_offset_deg": self.trial.person_offset_deg,
            "with_behavior": self.with_behavior,
            "fell": self.fell,
            "fall_time_s": self.fall_time,
            "crossing_time_s": self.crossing_time,
            "plan": None if plan is None else {
                "kind": plan.kind.value,
                "natural_direction_deg": math.degrees(plan.natural_direction),
                "direction_deg": math.degrees(plan.direction),
                "clearance_m": plan.clearance if math.isfinite(plan.clearance) else None,
                "natural_clearance_m": (
                    plan.natural_clearance if math.isfinite(plan.natural_clearance) else None
                ),
            },
            "head": impact(self.head),
            "torso": impact(self.torso),
            "achieved_direction_deg": (
                None if self.achieved_direction is None else math.degrees(self.achieved_direction)
            ),
            "person_min_distance_m": self.person_min_distance,
            "person_contact": self.person_contact,
        }  # fmt: skip


class _ImpactProbe:
    """Per physics step: the head's and torso's CoM speeds and their first floor contact."""

    def __init__(self, scene: FullBodyScene, head: str) -> None:
        model = scene.model
        self.scene = scene
        self.bodies = (model.body(head).id, scene.torso_body)
        self.geoms = [np.flatnonzero(model.geom_bodyid == b) for b in self.bodies]
        self.floor = scene.floor_geom
        self.samples: list[tuple[float, float, float]] = []  # (t, head speed, torso speed)
        self.first: list[int | None] = [None, None]  # sample index of the first contact
        self._v = np.zeros(6)

    def record(self, data: mujoco.MjData, t: float) -> None:
        """Called after ``mj_step``: contacts and velocities are those of the state at ``t``
        (before the integration)."""
        speeds = []
        for b in self.bodies:
            mujoco.mj_objectVelocity(self.scene.model, data, mujoco.mjtObj.mjOBJ_BODY, b,
                                     self._v, 0)  # fmt: skip
            speeds.append(float(np.linalg.norm(self._v[3:])))
        self.samples.append((t, speeds[0], speeds[1]))
        n = data.ncon
        if n == 0 or all(f is not None for f in self.first):
            return
        g1, g2 = data.contact.geom1[:n], data.contact.geom2[:n]
        other = np.where(g1 == self.floor, g2, np.where(g2 == self.floor, g1, -1))
        for i, geoms in enumerate(self.geoms):
            if self.first[i] is None and np.isin(other, geoms).any():
                self.first[i] = len(self.samples) - 1

    def impacts(self, t_push: float) -> tuple[BodyImpact | None, BodyImpact | None]:
        a = np.array(self.samples).reshape(-1, 3)
        out: list[BodyImpact | None] = []
        for i, k in enumerate(self.first):
            if k is None:
                out.append(None)
                continue
            before = a[max(0, k - 1), 1 + i]
            window = np.abs(a[:, 0] - a[k, 0]) <= IMPACT_WINDOW + 1e-9
            out.append(BodyImpact(float(a[k, 0] - t_push), float(before),
                                  float(np.max(a[window, 1 + i]))))  # fmt: skip
        return out[0], out[1]


def _fine_period(
    rig: _Standing,
    targets: FloatArray,
    probe: _ImpactProbe,
    push: tuple[FloatArray, float, float],
) -> None:
    """One control period of :meth:`FullBodySimulation.step` (set points held, the push force
    on the torso while it lasts), probed after every physics step."""
    sim = rig.sim
    force, start, end = push
    data = sim.data
    data.ctrl[:] = targets
    for _ in range(rig.scene.control_substeps):
        xfrc = data.xfrc_applied[rig.scene.torso_body]
        xfrc[:3] = force if start <= data.time < end else 0.0
        t = float(data.time)
        mujoco.mj_step(sim.model, data)
        probe.record(data, t)


def impact_outcome(
    name: str,
    trial: PushTrial,
    with_behavior: bool,
    *,
    params: FallRiskParameters | None = None,
    fall_params: SafeFallParameters | None = None,
    after_fall: float = AFTER_FALL,
    max_duration: float = 4.0,
    r_fall_high: float = R_FALL_HIGH,
) -> ImpactOutcome:
    """One provoked fall of the impact study (module docstring): the standing controller
    until the fall (without the behavior) or until r_fall > ``r_fall_high`` (with it, then the
    :class:`FallController`), continued ``after_fall`` (s) after the fall detection (at most
    ``max_duration`` s after the push)."""
    params = params or FallRiskParameters.for_robot(name)
    fall_params = fall_params or SafeFallParameters.for_robot(name)
    rig = _standing(name, trial)
    sim, scene = rig.sim, rig.scene
    dt = scene.robot.control_period
    recorder = _Recorder(scene, params, dt)
    probe = _ImpactProbe(scene, HEAD_BODY[name])
    t_push = sim.time + PUSH_DELAY
    a = math.radians(trial.direction_deg)
    mass = sim.weight / -float(scene.model.opt.gravity[2])
    force = trial.speed * mass / PUSH_DURATION * np.array([math.cos(a), math.sin(a), 0.0])
    push = (force, t_push, t_push + PUSH_DURATION)
    hazards = np.zeros((0, 2)) if rig.person is None else rig.person[None, :]
    controller: FallController | None = None
    plan: FallPlan | None = None
    crossing: float | None = None
    fall_time: float | None = None
    person_min = math.inf
    person_contact = False
    person_geom = scene.person_geoms.get("bystander")
    end = t_push + max_duration
    with single_threaded_blas():
        while sim.time < end:
            fallen = fall_time is not None
            if controller is None and not fallen:
                rig.tick()  # the standing controller (sim.step: its own push and fall latch)
                state = rig.executor.state
            else:
                targets = controller.step() if controller is not None else rig.executor.targets
                _fine_period(rig, targets, probe, push)
                state = sim.state()
                if fall_time is None:
                    contacts = robot_floor_contacts(scene, sim.data)
                    if detect_fall(scene, sim.data, contacts) is not None:
                        state = dataclasses.replace(state, fell=True)
            t = state.time - t_push
            r = recorder.add(t, state)
            if crossing is None and r > r_fall_high and recorder.last is not None:
                crossing = t
                plan = plan_fall(recorder.last, hazards, fall_params, radii=PERSON_RADIUS)
                if with_behavior:
                    controller = FallController(sim, scene.robot)
                    controller.start(plan, rig.executor.targets)
            if fall_time is None and state.fell:
                fall_time = t
                end = min(end, state.time + after_fall)
            if person_geom is not None:
                d = sim.distances()["bystander"]
                person_min = min(person_min, d)
                person_contact = person_contact or d <= 0.0
    head, torso = probe.impacts(t_push)
    achieved = None
    if fall_time is not None:
        origin = plan.origin if plan is not None else sim.state().com[:2]
        shift = sim.state().com[:2] - origin
        achieved = math.atan2(float(shift[1]), float(shift[0]))
    return ImpactOutcome(
        robot=name, trial=trial, with_behavior=with_behavior, fell=fall_time is not None,
        fall_time=fall_time, crossing_time=crossing, plan=plan, head=head, torso=torso,
        achieved_direction=achieved,
        person_min_distance=None if person_geom is None else float(person_min),
        person_contact=person_contact,
    )  # fmt: skip


def impact_study(
    robot_name: str,
    pushes: Sequence[PushTrial],
    with_behavior: bool,
    *,
    params: FallRiskParameters | None = None,
    fall_params: SafeFallParameters | None = None,
    progress: Callable[[ImpactOutcome], None] | None = None,
) -> list[ImpactOutcome]:
    """:func:`impact_outcome` of every push, with or without the safe fall."""
    out = []
    for trial in pushes:
        o = impact_outcome(robot_name, trial, with_behavior, params=params,
                           fall_params=fall_params)  # fmt: skip
        out.append(o)
        if progress is not None:
            progress(o)
    return out


FALL_SPEEDS = {"nao": 0.6, "jvrc1": 0.5}
"""Push speeds (m/s) that knock each standing robot over in every direction (push study)."""

DIRECTIONS = (0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0)
"""Push directions (deg) of the impact study."""


def impact_pushes(name: str) -> tuple[PushTrial, ...]:
    """The impact study's pushes for robot ``name``: every one of :data:`DIRECTIONS` at
    :data:`FALL_SPEEDS`, then the four axis directions again with a person 20 deg off the push
    direction."""
    v = FALL_SPEEDS[name]
    plain = tuple(PushTrial(d, v) for d in DIRECTIONS)
    return plain + tuple(PushTrial(d, v, 20.0) for d in (0.0, 90.0, 180.0, 270.0))


def _speed(b: BodyImpact | None) -> float:
    return 0.0 if b is None else b.speed


def compare_impacts(
    without: Sequence[ImpactOutcome], with_behavior: Sequence[ImpactOutcome]
) -> dict[str, float]:
    """Medians and means (m/s) of the head and torso impact speeds without and with the safe
    fall (a body that never touched the floor counts as 0 m/s; ``touched_median``: over the
    trials where it touched), their ratios (with / without, of the means), how many touched,
    the person contacts and the mean |achieved - planned| fall direction (deg) with the
    behavior. The two sequences are the same pushes, in order."""
    if len(without) != len(with_behavior) or not without:
        raise ParameterError(
            f"need the same non-empty pushes with and without, got {len(without)} and "
            f"{len(with_behavior)}"
        )
    out: dict[str, float] = {}
    for key, outcomes in (("without", without), ("with", with_behavior)):
        for body in ("head", "torso"):
            speeds = [_speed(getattr(o, body)) for o in outcomes]
            peaks = [0.0 if getattr(o, body) is None else getattr(o, body).peak_speed
                     for o in outcomes]  # fmt: skip
            touched = [v for v, o in zip(speeds, outcomes, strict=True)
                       if getattr(o, body) is not None]  # fmt: skip
            out[f"{body}_median_{key}_m_s"] = float(np.median(speeds))
            out[f"{body}_mean_{key}_m_s"] = float(np.mean(speeds))
            out[f"{body}_touched_median_{key}_m_s"] = (
                float(np.median(touched)) if touched else math.nan
            )
            out[f"{body}_peak_median_{key}_m_s"] = float(np.median(peaks))
            out[f"{body}_impacts_{key}"] = float(sum(getattr(o, body) is not None
                                                     for o in outcomes))  # fmt: skip
        out[f"falls_{key}"] = float(sum(o.fell for o in outcomes))
        out[f"person_contacts_{key}"] = float(sum(o.person_contact for o in outcomes))
        out[f"person_trials_{key}"] = float(sum(o.person_min_distance is not None
                                                for o in outcomes))  # fmt: skip
    for body in ("head", "torso"):
        base = out[f"{body}_mean_without_m_s"]
        out[f"{body}_ratio"] = out[f"{body}_mean_with_m_s"] / base if base > 0 else math.nan
    errors = [
        abs(math.degrees(math.remainder(o.achieved_direction - o.plan.direction, 2 * math.pi)))
        for o in with_behavior if o.plan is not None and o.achieved_direction is not None
    ]  # fmt: skip
    out["direction_error_mean_deg"] = float(np.mean(errors)) if errors else math.nan
    out["trials"] = float(len(without))
    return out
