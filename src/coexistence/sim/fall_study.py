"""Validation of r_fall (thesis sec. 4.3, Fig. 4.3) and of the safe fall (sec. 6.1) on the
MuJoCo full body.

- :func:`scenario_fall_risk`: a shipped full-body walking scenario run as ``coexistence run``
  does (:func:`~coexistence.sim.runner.run_scenario`: settle, the robot's IS-MPC, the
  emergency stop on a final zero command, the scenario's pushes), r_fall recorded every tick
  (:class:`~coexistence.perception.fall_risk.FallRiskFilter` of the measured
  :func:`~coexistence.plants.mujoco.balance.balance_sample`, the swing foot's planned touch-down
  mapped from the frame of the plan to the world by the footstep drift). Normal walking must
  stay below r_fall_low.
- :func:`push_study`: a standing robot pushed by impulses of increasing size in several
  directions; per push: fell or not, max r_fall, and the lead time from r_fall crossing
  r_fall_high to the fall detection (``RobotState.fell``).
- :func:`impact_study`: the same provoked falls continued :data:`AFTER_FALL` s after the fall
  detection, without the safe fall or with it (at r_fall > r_fall_high the supervisor enters
  FALLING and the loop hands the body to the fall controller with the plan of
  :func:`~coexistence.behaviors.safe_fall.plan_fall`), with a person placed near the natural
  fall direction in some trials. Recorded: the speed of the head and torso bodies at their first
  floor impact (the speed of the body's CoM at the control period before one of its geoms first
  touches the floor) and the largest speed within +-:data:`IMPACT_WINDOW` of it; the achieved
  fall direction and the clearance to the person.

Every trial is a framework scenario (:func:`fall_scenario`: the robot standing idle under the
safety supervisor, a ``[[pushes]]`` entry, ``[safe_fall] enabled``) run by
:func:`~coexistence.sim.runner.run_scenario`, the one loop ``coexistence run`` uses; the
signals are sampled every control period (10 ms; the studies of earlier versions probed the
impact every 1 ms physics step on their own standing loop).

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

import numpy as np
from numpy.typing import NDArray

from coexistence.behaviors.safe_fall import FallPlan
from coexistence.errors import ParameterError, require_positive
from coexistence.robots import get_fullbody, get_robot
from coexistence.safety.thresholds import Thresholds
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import (
    Scenario,
    load_scenario,
    parse_scenario,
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


def scenario_fall_risk(name_or_path: str | Path, *, duration: float | None = None) -> RiskTrace:
    """Run a shipped full-body scenario through the one loop
    (:func:`~coexistence.sim.runner.run_scenario`) and trace r_fall every tick (the robot's
    :meth:`FallRiskParameters.for_robot`, as the supervisor reads it); ``duration`` (s) cuts
    it."""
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

PERSON_NAME = "bystander"
"""The ``[[humans]]`` name of that person."""


def _person_position(name: str, trial: PushTrial) -> tuple[float, float] | None:
    if trial.person_offset_deg is None:
        return None
    h = 2.2 * get_fullbody(name).standing_com_height * PERSON_DISTANCE
    a = math.radians(trial.direction_deg + trial.person_offset_deg)
    return (h * math.cos(a), h * math.sin(a))


def push_impulse(name: str, trial: PushTrial) -> float:
    """The impulse J = m * speed (N s) of ``trial`` on robot ``name`` (m: its mass constant,
    within 1 % of the MuJoCo model's)."""
    return trial.speed * get_robot(name).mass


def fall_scenario(
    name: str,
    trial: PushTrial,
    *,
    with_behavior: bool,
    duration: float,
    after_fall: float = AFTER_FALL,
) -> Scenario:
    """The framework scenario of one provoked fall, as a user would write it: robot ``name``
    (full body) standing idle under the safety supervisor, pushed at :data:`PUSH_DELAY` by the
    force J / :data:`PUSH_DURATION` for :data:`PUSH_DURATION` (s) in ``trial``'s direction, the
    bystander of ``trial`` if any, ``[safe_fall] enabled = with_behavior``; the run lasts
    ``duration`` (s) or ends ``after_fall`` (s) after the fall is detected."""
    a = math.radians(trial.direction_deg)
    force = push_impulse(name, trial) / PUSH_DURATION
    table: dict[str, object] = {
        "scenario": {
            "name": f"fall_{name}_{trial.direction_deg:g}deg_{trial.speed:g}mps",
            "robot": name, "duration": duration, "model": "fullbody",
        },
        # d_evasion/d_footstep inside the bystander's distance: the robot stays standing
        "thresholds": {"d_stop": 0.1, "d_evasion": 0.15, "d_footstep": 0.15, "d_track": 3.0},
        "perception": {"noise_std": 0.0},
        "safe_fall": {"enabled": with_behavior, "after_fall": after_fall},
        "pushes": [{
            "time": PUSH_DELAY, "duration": PUSH_DURATION,
            "force": [force * math.cos(a), force * math.sin(a)],
        }],
    }  # fmt: skip
    person = _person_position(name, trial)
    if person is not None:
        table["humans"] = [{"name": PERSON_NAME, "radius": PERSON_RADIUS, "height": 1.7,
                            "motion": "still", "start": list(person)}]  # fmt: skip
    return parse_scenario(table, source=f"<fall study {name} {trial}>")


@dataclass(frozen=True)
class _FallRun:
    """One provoked fall run through :func:`~coexistence.sim.runner.run_scenario` (times from
    the push start, s)."""

    trace: RiskTrace
    metrics: dict[str, object]
    arrays: dict[str, FloatArray]
    com: FloatArray
    plan: FallPlan | None

    @property
    def fall_time(self) -> float | None:
        return self.trace.fall_time


def _run_fall(
    name: str, trial: PushTrial, *, with_behavior: bool, duration: float, after_fall: float
) -> _FallRun:
    scenario = fall_scenario(name, trial, with_behavior=with_behavior,
                             duration=PUSH_DELAY + duration, after_fall=after_fall)  # fmt: skip
    result = run_scenario(scenario)
    rec, m = result.recording, result.metrics_json()
    e = rec.extra
    fall = m.get("fall_time_s")
    fall_time = float(fall) - PUSH_DELAY if isinstance(fall, float) else None
    trace = RiskTrace(
        f"{name} {trial.direction_deg:g} deg {trial.speed:g} m/s", rec.t - PUSH_DELAY,
        e["r_fall"].copy(), e["r_fall_raw"], e["capture_risk"], e["zmp_risk"], e["tilt_risk"],
        e["capture_margin"], bool(m.get("fell")), fall_time,
    )  # fmt: skip
    plan = next((k.body.safe_fall for k in result.ticks if k.body.safe_fall is not None), None)
    return _FallRun(trace, m, e, rec.com, plan)


@dataclass(frozen=True)
class PushOutcome:
    """The r_fall record of one push on the standing robot (times from the push start, s).

    Attributes:
        robot: robot name; trial: the push.
        impulse: J (N s).
        fell: the fall was detected; fall_time: when (s), else None.
        max_r_fall: the largest filtered r_fall (until the fall detection).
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
    duration: float = 4.0,
    r_fall_high: float = R_FALL_HIGH,
) -> PushOutcome:
    """Push the standing robot ``name`` (:func:`fall_scenario` without the safe fall) and
    follow r_fall (the robot's :meth:`FallRiskParameters.for_robot`, as the supervisor reads
    it) for ``duration`` (s) after the push starts, or until the fall is detected."""
    run = _run_fall(name, trial, with_behavior=False, duration=duration, after_fall=0.0)
    trace = run.trace
    if trace.fall_time is not None:  # r_fall up to the fall detection
        keep = trace.t <= trace.fall_time + 1e-9
        trace = dataclasses.replace(trace, **{f: getattr(trace, f)[keep] for f in _TRACE_ARRAYS})
    crossing = trace.crossing(r_fall_high)
    fall_time = trace.fall_time
    lead = fall_time - crossing if (fall_time is not None and crossing is not None) else None
    return PushOutcome(
        name, trial, push_impulse(name, trial), fall_time is not None, fall_time,
        trace.max_r_fall, crossing, lead, trace,
    )  # fmt: skip


_TRACE_ARRAYS = ("t", "r_fall", "raw", "capture_risk", "zmp_risk", "tilt_risk", "capture_margin")


def push_study(
    name: str,
    directions_deg: Sequence[float],
    speeds: Sequence[float],
    *,
    duration: float = 4.0,
    progress: Callable[[PushOutcome], None] | None = None,
) -> list[PushOutcome]:
    """Every direction x speed of :func:`push_outcome` on robot ``name``."""
    out = []
    for d in directions_deg:
        for v in speeds:
            outcome = push_outcome(name, PushTrial(d, v), duration=duration)
            out.append(outcome)
            if progress is not None:
                progress(outcome)
    return out


# ------------------------------------------------------------------------ impact study
@dataclass(frozen=True)
class BodyImpact:
    """The first floor impact of one body (m/s, s from the push start), sampled every control
    period.

    Attributes:
        time: the first period at whose end one of its geoms touches the floor.
        speed: the speed of its CoM at the period before.
        peak_speed: the largest speed of its CoM within +-:data:`IMPACT_WINDOW` of it.
    """

    time: float
    speed: float
    peak_speed: float


def _impact(t: FloatArray, floor: FloatArray, speed: FloatArray) -> BodyImpact | None:
    touched = np.flatnonzero(floor > 0)
    if not touched.size:
        return None
    k = int(touched[0])
    window = np.abs(t - t[k]) <= IMPACT_WINDOW + 1e-9
    return BodyImpact(float(t[k]), float(speed[max(0, k - 1)]), float(np.max(speed[window])))


@dataclass(frozen=True)
class ImpactOutcome:
    """One provoked fall of the impact study (module docstring; times from the push start).

    Attributes:
        robot, trial: as :class:`PushOutcome`; with_behavior: the safe fall ran.
        fell, fall_time: the fall detection (s).
        crossing_time: first r_fall > r_fall_high (s), None if never.
        plan: the supervisor's fall plan (only with the behavior: the loop plans the fall when
            the safe fall is enabled).
        head, torso: their first floor impacts (None: never touched the floor).
        achieved_direction: direction (rad, world) of the CoM's displacement at the end of the
            run from where it was at the crossing (at the fall without a crossing).
        person_min_distance: smallest robot-person distance (m, geometry) over the run (None:
            no one); person_contact: the robot touched the person.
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


def impact_outcome(
    name: str,
    trial: PushTrial,
    with_behavior: bool,
    *,
    after_fall: float = AFTER_FALL,
    max_duration: float = 4.0,
    r_fall_high: float = R_FALL_HIGH,
) -> ImpactOutcome:
    """One provoked fall of the impact study (module docstring): :func:`fall_scenario` with or
    without the safe fall, continued ``after_fall`` (s) after the fall detection (at most
    ``max_duration`` s after the push)."""
    run = _run_fall(name, trial, with_behavior=with_behavior, duration=max_duration,
                    after_fall=after_fall)  # fmt: skip
    trace, e, m = run.trace, run.arrays, run.metrics
    crossing = trace.crossing(r_fall_high)
    head = _impact(trace.t, e["head_floor"], e["head_speed"])
    torso = _impact(trace.t, e["torso_floor"], e["torso_speed"])
    achieved = None
    if trace.fall_time is not None:
        at = crossing if crossing is not None else trace.fall_time
        k = int(np.searchsorted(trace.t, at - 1e-9))
        shift = run.com[-1, :2] - run.com[min(k, len(run.com) - 1), :2]
        achieved = math.atan2(float(shift[1]), float(shift[0]))
    distances = m.get("min_true_distance_m")
    person = distances.get(PERSON_NAME) if isinstance(distances, dict) else None
    return ImpactOutcome(
        robot=name, trial=trial, with_behavior=with_behavior, fell=trace.fell,
        fall_time=trace.fall_time, crossing_time=crossing, plan=run.plan, head=head, torso=torso,
        achieved_direction=achieved,
        person_min_distance=None if person is None else float(person),
        person_contact=person is not None and float(person) <= 0.0,
    )  # fmt: skip


def impact_study(
    robot_name: str,
    pushes: Sequence[PushTrial],
    with_behavior: bool,
    *,
    progress: Callable[[ImpactOutcome], None] | None = None,
) -> list[ImpactOutcome]:
    """:func:`impact_outcome` of every push, with or without the safe fall."""
    out = []
    for trial in pushes:
        o = impact_outcome(robot_name, trial, with_behavior)
        out.append(o)
        if progress is not None:
            progress(o)
    return out


FALL_SPEEDS = {"nao": 0.8, "jvrc1": 0.5}
"""Push speeds (m/s) that knock each standing robot over in every direction (push study;
NAO's was 0.6 m/s until the CoM-offset estimate was held while the standing robot is
disturbed, after which it recovers 0.6-0.7 m/s in six of the eight directions)."""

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
