"""Scenarios on the MuJoCo full body (``[scenario] model = "fullbody"``, issue 7).

:func:`run_fullbody` builds the scene of the scenario, runs the full-body closed loop
(:func:`~coexistence.sim.mujoco.fullbody_loop.run_fullbody_closed_loop`: IS-MPC -> task
mapping -> whole-body IK -> physics, every 10 ms) and returns the same :class:`Recording` as
the reduced model with the full-body arrays added, its :class:`FullBodyMetrics` and, with a
video folder, the rendered files.

Scene. ``[[humans]]`` are vertical capsules of their ``radius`` and ``height`` moved
kinematically by their motion models each period (:class:`~coexistence.sim.world_spec.Crowd`:
``positions(t)``; pursuers steer at the robot's CoM with ``Crowd.step``); a person not present
(before ``appear_time``, after ``leave_time``) is parked far away. ``[[obstacles]]``: a disc is
a cylinder, a segment a wall (thickness 2 ``radius``), a polygon the box spanned by its
vertices along its longest edge (exact for rectangles), all of their ``height``.

Time. The robot first settles for :data:`SETTLE_TIME` standing (contact transient of the
keyframe); scenario time 0 is the end of the settle: the commands, pushes, people and the
recording are all in scenario time.

Gait. The robot's IS-MPC from the feet where it stands (:func:`fullbody_parameters`: the
robot's set with the ``[ismpc]`` overrides, the full-body LIP height); JVRC-1's HRP-4 set is
replanned every 50 ms (:data:`~coexistence.sim.mujoco.gaits.REPLAN_EVERY`). A scenario whose
*last* command is zero (vx = vy = omega = 0) ends with a stop: from that command's time the
IS-MPC is wrapped in the emergency stop of sec. 5.3
(:class:`~coexistence.behaviors.emergency_stop.EmergencyStop`), so the robot comes to rest
standing on both feet instead of stepping in place.

Pushes (``[[pushes]]``, world frame) act on the torso's CoM: a force for its duration, an
impulse J as the force J / 10 ms.

Perception (``[perception]``, the reduced model's parameters): the distance of every person and
obstacle to the nearest robot geom (``mj_geomDistance``), sampled at ``rate``, delayed by
``latency``, with Gaussian noise ``noise_std``; d_uo is the smallest over the people and the
unmapped obstacles, its rate the difference of successive samples; unexpected contacts (any
robot geom touching a person, an obstacle, or the floor with a non-foot body) with the body
touched. ``robot_radius`` (the reduced model's disc) is not used: the geometry is exact.

Recording (n samples, one per control period, at the *end* of each period, scenario time):
``t``, ``com`` (n, 3) and ``com_vel`` (n, 3) measured; ``zmp`` (n, 2) the *measured* ZMP (the CoM
ground projection when no foot touches the floor); ``zmp_margin`` (n,) its signed distance to
the polygon of the feet measured in contact at their measured sole poses (m, positive inside;
against both soles when none is in contact); ``footsteps`` (k, 5) the planned footsteps in the
order they touched down (time, x, y, yaw, side). Extra arrays (documented in
:data:`EXTRA_ARRAYS`).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from coexistence.behaviors.emergency_stop import (
    EmergencyStop,
    EmergencyStopParameters,
    StopReport,
)
from coexistence.control import KinematicController
from coexistence.gait.footsteps import Footstep, Side
from coexistence.gait.ismpc import IsMpc, MpcParameters
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import (
    LocomotionGenerator,
    LocomotionOutput,
    SolveStatus,
    VelocityReference,
)
from coexistence.gait.support import convex_hull, foot_rectangle, signed_distance
from coexistence.gait.timing import FootGeometry
from coexistence.robots import RobotConstants
from coexistence.robots.fullbody import get_fullbody
from coexistence.sim.commands import CommandSchedule, VelocityCommand
from coexistence.sim.mpc_metrics import mpc_parameters
from coexistence.sim.mujoco import FullBodySimulation, SceneSpec, build_scene
from coexistence.sim.mujoco.fullbody_loop import FullBodyTick, run_fullbody_closed_loop, settle
from coexistence.sim.mujoco.gaits import (
    NAO_SWING_HEIGHT,
    REPLAN_EVERY,
    MultiRateGenerator,
    fullbody_ismpc,
)
from coexistence.sim.mujoco.perception import PerceptionSample, ScenePerception
from coexistence.sim.mujoco.threads import single_threaded_blas
from coexistence.sim.mujoco.world_scene import place_people, world_scene_spec
from coexistence.sim.perception import PerceptionSection
from coexistence.sim.recording import Recording
from coexistence.sim.scenario import IsMpcSection, Scenario
from coexistence.sim.world_spec import Crowd

FloatArray = NDArray[np.float64]
_log = logging.getLogger(__name__)

SETTLE_TIME = 0.5
"""Standing time (s) before scenario time 0 (the keyframe's contact transient dies out)."""

ZMP_EXCURSION_TOLERANCE = 0.005
"""Bound (m) on the measured ZMP outside the measured support polygon for
``zmp_within_tolerance`` (3% of NAO's sole; the justification is in tests/sim_mujoco/test_walk.py:
sub-millimetre contact penetration, one period of contact-flag lag at a landing)."""

STOP_PARAMETERS = EmergencyStopParameters(velocity_tolerance=0.01, position_tolerance=0.005)
"""Emergency-stop tolerances on the full body: static balance at |c'| <= 1 cm/s and
|c - z| <= 5 mm of the observed LIP state (the reduced model's 1 mm/s and 1 mm are below the
measured CoM's oscillation on the servos, about 5 mm/s)."""

VIDEO_FPS = 30.0
SNAPSHOTS = 6

EXTRA_ARRAYS = {
    "q": "(n, nq) measured robot configuration: free joint (x, y, z m; quaternion w, x, y, z), "
    "then the hinge joints (rad) in MJCF order",
    "zmp_planned": "(n, 2) m, the IS-MPC's ZMP for the end of the period (plan frame)",
    "com_planned": "(n, 3) m, where the measured CoM should be (FullBodyTick.com_target)",
    "fell": "(n,) 0/1, the robot had fallen by the end of the period (latched)",
    "feet_contact": "(n, 2) 0/1, left and right foot measured in contact",
    "reference": "(n, 3) the velocity command: vx, vy (m/s, robot frame), omega (rad/s)",
    "mpc_status": "(n,) 0 ok, 1 fallback, 2 failed (JVRC-1: of the last replan)",
    "foot_drift": "(n, 3) footstep-drift estimate: the planar motion (x m, y m, yaw rad) taking "
    "the planned footsteps to the real soles",
    "humans": "(n, h, 2) m, people's positions (NaN when absent); only with [[humans]]",
    "d_uo": "(n,) m, perceived distance to the closest unexpected object",
    "d_uo_rate": "(n,) m/s, its rate",
    "object_distance": "(n, o) m, perceived distance to each person then obstacle",
    "unexpected_contact": "(n,) 0 none, 1 lower body, 2 upper body (perceived)",
}


@dataclass(frozen=True)
class FullBodyMetrics:
    """Metrics of a full-body run (SI units; merged into ``metrics.json``).

    Attributes:
        fell: the robot fell; fall_time_s (scenario time) and fall_reason if so.
        max_zmp_excursion_m: largest distance of the measured ZMP outside the measured
            support polygon (0 if always inside); zmp_within_tolerance: it stayed below
            :data:`ZMP_EXCURSION_TOLERANCE`.
        com_tracking_rms_m, com_tracking_max_m: |measured CoM - CoM target| (the IK target
            plus the CoM-offset estimate and the footstep drift).
        mean_speed_m_s: mean measured CoM velocity (vx, vy), robot frame (the torso heading
            in the world);
            mean_reference_m_s: the mean command; mean_turn_rate_rad_s and its reference.
        distance_walked_m: path length of the CoM ground projection.
        mpc_cycles, mpc_fallbacks, mpc_failures: IS-MPC solves and their outcomes;
            mpc_solve_median_ms, mpc_solve_p99_ms: their wall time.
        real_time_factor: simulated / wall time of the closed loop (without rendering);
            cpu_real_time_factor: simulated / process CPU time of the loop (the one-core
            figure on a shared machine); render_time_s: wall time spent rendering (0 without
            video).
        min_distance_m: smallest perceived distance to each person and obstacle (m), by name.
        min_true_distance_m: the same without noise and latency.
        min_d_uo_m: smallest perceived d_uo (None without unexpected objects).
        unexpected_contacts: periods with an unexpected contact; first_contact: "time s:
            body -> object" of the first one (None if none).
        stop_requested_s: time of the final zero command that triggered the emergency stop
            (None: no stop); stop_mode: the stop's final mode; time_to_stop_s: from the
            trigger to static balance on both feet (None if not reached).
        drift: final footstep-drift estimate (x m, y m, yaw rad).
    """

    fell: bool
    fall_time_s: float | None
    fall_reason: str | None
    max_zmp_excursion_m: float
    zmp_within_tolerance: bool
    com_tracking_rms_m: float
    com_tracking_max_m: float
    mean_speed_m_s: tuple[float, float]
    mean_reference_m_s: tuple[float, float]
    mean_turn_rate_rad_s: float
    mean_reference_turn_rate_rad_s: float
    distance_walked_m: float
    mpc_cycles: int
    mpc_fallbacks: int
    mpc_failures: int
    mpc_solve_median_ms: float
    mpc_solve_p99_ms: float
    real_time_factor: float
    cpu_real_time_factor: float
    render_time_s: float
    min_distance_m: dict[str, float]
    min_true_distance_m: dict[str, float]
    min_d_uo_m: float | None
    unexpected_contacts: int
    first_contact: str | None
    stop_requested_s: float | None
    stop_mode: str | None
    time_to_stop_s: float | None
    drift: tuple[float, float, float]

    def to_json(self) -> dict[str, object]:
        return asdict(self)


def fullbody_parameters(section: IsMpcSection, robot: RobotConstants) -> MpcParameters:
    """The IS-MPC parameters of a full-body scenario: the robot's set with the ``[ismpc]``
    overrides (:func:`~coexistence.sim.mpc_metrics.mpc_parameters`), at the robot's gait-level
    LIP height (JVRC-1 walks at its standing 0.80 m), NAO with the 0.03 m swing apex
    (:data:`~coexistence.sim.mujoco.gaits.NAO_SWING_HEIGHT`)."""
    params = mpc_parameters(section, robot)
    changes: dict[str, object] = {"lip": robot.lip}
    if robot.name == "nao":
        changes["swing_height"] = NAO_SWING_HEIGHT
    return params.replace(**changes)


def scene_spec(scenario: Scenario) -> SceneSpec:
    """The MuJoCo scene of the scenario's people and obstacles (module docstring;
    :func:`~coexistence.sim.mujoco.world_scene.world_scene_spec`)."""
    return world_scene_spec(scenario.humans, scenario.obstacles)


def final_stop_time(commands: tuple[VelocityCommand, ...]) -> float | None:
    """Time (s) of the last command if it is zero (a stop), else None."""
    if len(commands) < 2:
        return None
    last = commands[-1]
    if last.vx == 0.0 and last.vy == 0.0 and last.omega == 0.0:
        return last.time
    return None


class _Counted:
    """A generator whose solve outcomes and times are counted (each call is one solve)."""

    def __init__(self, generator: LocomotionGenerator) -> None:
        self.generator = generator
        self.statuses: list[SolveStatus] = []
        self.times: list[float] = []

    def step(self, t: float, state: LipState, reference: VelocityReference) -> LocomotionOutput:
        out = self.generator.step(t, state, reference)
        self.statuses.append(out.status)
        self.times.append(out.solve_time)
        return out


def _support_polygon_margin(sim: FullBodySimulation, zmp: FloatArray, left: bool,
                            right: bool, foot: FootGeometry) -> float:  # fmt: skip
    """Signed distance (m) of ``zmp`` to the polygon of the soles in contact at their
    measured poses (both soles when none is)."""
    robot = sim.scene.robot
    feet = []
    for frames, down in ((robot.left_foot, left), (robot.right_foot, right)):
        if down or not (left or right):
            site = sim.data.site(frames.sole_site)
            rot = site.xmat.reshape(3, 3)
            yaw = float(np.arctan2(rot[1, 0], rot[0, 0]))
            feet.append(Footstep(float(site.xpos[0]), float(site.xpos[1]), yaw, Side.LEFT))
    corners = np.vstack([foot_rectangle(f, foot) for f in feet])
    return float(signed_distance(zmp, convex_hull(corners)))


def run_fullbody(
    scenario: Scenario,
    robot: RobotConstants,
    progress: Callable[[float], None] | None,
    video_dir: Path | None,
) -> tuple[Recording, FullBodyMetrics, list[Path]]:
    """Run a ``model = "fullbody"`` scenario (module docstring); returns the recording, its
    metrics and the files written into ``video_dir`` (``video.mp4``, ``snapshots.png``; none
    when ``video_dir`` is None)."""
    from coexistence.sim.mujoco.render import VideoRecorder

    section = scenario.scenario
    if scenario.is_framework:
        _log.warning("the full-body runner ignores [supervisor]/[evasion]: it runs the IS-MPC")
    body = get_fullbody(robot.name)
    if abs(section.control_period - body.control_period) > 1e-12:
        from coexistence.errors import ScenarioError

        raise ScenarioError(
            scenario.source, "scenario.control_period",
            f"the full body runs at {body.control_period} s, got {section.control_period} s",
        )  # fmt: skip
    scene = build_scene(body, scene_spec(scenario))
    sim = FullBodySimulation(scene)
    controller = KinematicController(body, scene.model)
    crowd = Crowd(scenario.humans)
    names = [h.name for h in scenario.humans]
    place_people(sim, crowd, 0.0)
    settle(sim, controller, duration=SETTLE_TIME)
    t0 = sim.time
    dt = body.control_period

    params = fullbody_parameters(scenario.ismpc or IsMpcSection(), robot)
    mpc: IsMpc = fullbody_ismpc(sim, params)
    stop_time = final_stop_time(scenario.commands)
    estop: EmergencyStop | None = None
    inner: LocomotionGenerator = mpc
    if stop_time is not None:
        estop = EmergencyStop(mpc, STOP_PARAMETERS)
        estop.request_stop(t0 + stop_time)
        inner = estop
    counted = _Counted(inner)
    every = REPLAN_EVERY.get(robot.name, 1)
    generator: LocomotionGenerator = (
        counted if every == 1 else MultiRateGenerator(counted, every=every, delta=params.delta)
    )
    schedule = CommandSchedule(scenario.commands)
    pushes = tuple(dataclasses.replace(p, time=p.time + t0) for p in scenario.pushes)

    perception_section = scenario.perception or PerceptionSection()
    unexpected = frozenset([*names] + [o.name for o in scenario.obstacles if not o.mapped])
    perception = ScenePerception(
        scene, unexpected=unexpected, rate=perception_section.rate,
        latency=perception_section.latency, noise_std=perception_section.noise_std,
        max_distance=perception_section.sensing_range, seed=perception_section.seed,
    )  # fmt: skip
    recorder = snapshots = None
    if video_dir is not None:
        recorder = VideoRecorder(scene.model, fps=VIDEO_FPS)
        # the strip: SNAPSHOTS frames evenly spaced over the run, from the wider camera
        snapshots = VideoRecorder(
            scene.model, camera="overview", width=480, height=400,
            fps=(SNAPSHOTS - 1) / section.duration,
        )  # fmt: skip
    render_time = render_cpu = 0.0
    for r in (recorder, snapshots):
        if r is not None:
            r.capture(sim.data, force=True)

    rows: list[tuple[FullBodyTick, PerceptionSample, float, FloatArray]] = []
    report_every = max(1, round(0.5 / dt))

    def on_tick(tick: FullBodyTick) -> None:
        nonlocal render_time, render_cpu
        t_next = tick.robot.time - t0
        state = tick.robot
        zmp = state.zmp if state.zmp is not None else state.com[:2]
        margin = _support_polygon_margin(sim, zmp, state.feet.left, state.feet.right,
                                         robot.foot)  # fmt: skip
        crowd.step(t_next - dt, dt, state.com[:2])
        positions = place_people(sim, crowd, t_next)
        sample = perception.update(sim.data)
        rows.append((tick, sample, margin, positions))
        if recorder is not None:
            started, cpu_before = time.perf_counter(), time.process_time()
            recorder.capture(sim.data)
            if snapshots is not None:
                snapshots.capture(sim.data)
            render_time += time.perf_counter() - started
            render_cpu += time.process_time() - cpu_before
        if progress is not None and len(rows) % report_every == 0:
            progress(min(1.0, t_next / section.duration))

    started = time.perf_counter()
    cpu_started = time.process_time()
    with single_threaded_blas():  # small matrices: BLAS threads only spin (threads.py)
        ticks = run_fullbody_closed_loop(
            generator, simulation=sim, controller=controller,
            reference=lambda t, s: schedule.at(t - t0), duration=section.duration,
            control_period=dt, pushes=pushes, on_tick=on_tick,
        )  # fmt: skip
    wall = time.perf_counter() - started - render_time
    cpu = time.process_time() - cpu_started - render_cpu
    del ticks
    if progress is not None:
        progress(1.0)

    videos: list[Path] = []
    if recorder is not None and snapshots is not None and video_dir is not None:
        started = time.perf_counter()
        recorder.capture(sim.data, force=True)
        if len(snapshots.frames) < SNAPSHOTS:
            snapshots.capture(sim.data, force=True)
        videos.append(recorder.save_mp4(Path(video_dir) / "video.mp4"))
        strip = Path(video_dir) / "snapshots.png"
        videos.append(snapshots.save_strip(strip, count=SNAPSHOTS, labels=True, time_offset=t0))
        recorder.close()
        snapshots.close()
        render_time += time.perf_counter() - started

    recording = _recording(rows, t0, perception.names, bool(names))
    metrics = _metrics(
        rows,
        recording,
        t0,
        counted,
        estop,
        stop_time,
        (wall, cpu),
        render_time,
        perception.names,
        bool(unexpected),
    )
    return recording, metrics, videos


def _footsteps(rows: list[tuple[FullBodyTick, PerceptionSample, float, FloatArray]],
               t0: float) -> FloatArray:  # fmt: skip
    seen: dict[Footstep, float] = {}
    for tick, *_ in rows:
        for foot in tick.output.phase.support:
            seen.setdefault(foot, max(0.0, tick.t - t0))
    return np.array(
        [(t, f.x, f.y, f.yaw, float(f.side)) for f, t in seen.items()], dtype=float
    ).reshape(-1, 5)


def _recording(
    rows: list[tuple[FullBodyTick, PerceptionSample, float, FloatArray]],
    t0: float,
    objects: tuple[str, ...],
    with_humans: bool,
) -> Recording:
    ticks = [r[0] for r in rows]
    samples = [r[1] for r in rows]
    com = np.array([k.robot.com for k in ticks])
    zmp = np.array([k.robot.zmp if k.robot.zmp is not None else k.robot.com[:2] for k in ticks])
    status = {SolveStatus.OK: 0.0, SolveStatus.FALLBACK: 1.0, SolveStatus.FAILED: 2.0}
    contact = []
    for s in samples:
        level = 0.0
        for c in s.contacts:
            level = max(level, 2.0 if c.upper_body else 1.0)
        contact.append(level)
    zmp_planned = np.array(
        [k.output.zmp_plan[0] if len(k.output.zmp_plan) else k.lip_state.zmp for k in ticks],
        dtype=float,
    )
    extra: dict[str, FloatArray] = {
        "q": np.array([k.robot.qpos for k in ticks]),
        "zmp_planned": zmp_planned.reshape(-1, 2),
        "com_planned": np.array([k.com_target for k in ticks]).reshape(-1, 3),
        "fell": np.array([float(k.fell) for k in ticks]),
        "feet_contact": np.array(
            [(k.robot.feet.left, k.robot.feet.right) for k in ticks], dtype=float
        ).reshape(-1, 2),
        "reference": np.array(
            [(k.reference.vx, k.reference.vy, k.reference.omega) for k in ticks]
        ).reshape(-1, 3),
        "mpc_status": np.array([status[k.output.status] for k in ticks]),
        "foot_drift": np.array([k.foot_drift for k in ticks]).reshape(-1, 3),
        "d_uo": np.array([s.d_uo for s in samples]),
        "d_uo_rate": np.array([s.d_uo_rate for s in samples]),
        "object_distance": np.array([s.distances for s in samples]).reshape(
            len(samples), len(objects)
        ),
        "unexpected_contact": np.array(contact),
    }
    if with_humans:
        extra["humans"] = np.array([r[3] for r in rows])
    return Recording(
        t=np.array([k.robot.time - t0 for k in ticks]),
        com=com,
        com_vel=np.array([k.robot.com_velocity for k in ticks]),
        zmp=zmp,
        zmp_margin=np.array([r[2] for r in rows]),
        footsteps=_footsteps(rows, t0),
        extra=extra,
    )


def _metrics(
    rows: list[tuple[FullBodyTick, PerceptionSample, float, FloatArray]],
    recording: Recording,
    t0: float,
    counted: _Counted,
    estop: EmergencyStop | None,
    stop_time: float | None,
    loop_time: tuple[float, float],
    render_time: float,
    objects: tuple[str, ...],
    has_unexpected: bool,
) -> FullBodyMetrics:
    ticks = [r[0] for r in rows]
    samples = [r[1] for r in rows]
    wall, cpu = loop_time
    last = ticks[-1]
    fell = last.fell
    error = np.linalg.norm(recording.com - recording.extra["com_planned"], axis=1)
    # world heading: the plan's (torso target) turned by the footstep-drift yaw
    heading = np.array([(k.body_reference.torso_yaw or 0.0) + k.foot_drift[2] for k in ticks])
    v = recording.com_vel[:, :2]
    c, s = np.cos(heading), np.sin(heading)
    local = np.column_stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1]])
    reference = recording.extra["reference"]
    duration = recording.t[-1] - recording.t[0] if len(ticks) > 1 else 0.0
    unwrapped = np.unwrap(heading)
    turn = float((unwrapped[-1] - unwrapped[0]) / duration) if duration > 0 else 0.0
    solve_ms = np.array(counted.times) * 1e3 if counted.times else np.zeros(1)
    distances = np.array([p.distances for p in samples]).reshape(len(samples), len(objects))
    true = np.array([p.true_distances for p in samples]).reshape(len(samples), len(objects))
    contacts = [(p.time - t0, p.contacts[0]) for p in samples if p.contacts]
    first = None
    if contacts:
        when, contact = contacts[0]
        first = f"{when:.2f} s: {contact.robot_body} -> {contact.other}"
    report: StopReport | None = estop.report if estop is not None else None
    path = np.linalg.norm(np.diff(recording.com[:, :2], axis=0), axis=1).sum()
    return FullBodyMetrics(
        fell=fell,
        fall_time_s=float(last.robot.time - t0) if fell else None,
        fall_reason=last.robot.fall_reason.value if last.robot.fall_reason else None,
        max_zmp_excursion_m=float(max(0.0, -float(np.min(recording.zmp_margin)))),
        zmp_within_tolerance=bool(np.min(recording.zmp_margin) > -ZMP_EXCURSION_TOLERANCE),
        com_tracking_rms_m=float(np.sqrt(np.mean(error**2))),
        com_tracking_max_m=float(np.max(error)),
        mean_speed_m_s=(float(np.mean(local[:, 0])), float(np.mean(local[:, 1]))),
        mean_reference_m_s=(float(np.mean(reference[:, 0])), float(np.mean(reference[:, 1]))),
        mean_turn_rate_rad_s=turn,
        mean_reference_turn_rate_rad_s=float(np.mean(reference[:, 2])),
        distance_walked_m=float(path),
        mpc_cycles=len(counted.statuses),
        mpc_fallbacks=counted.statuses.count(SolveStatus.FALLBACK),
        mpc_failures=counted.statuses.count(SolveStatus.FAILED),
        mpc_solve_median_ms=float(np.median(solve_ms)),
        mpc_solve_p99_ms=float(np.percentile(solve_ms, 99)),
        real_time_factor=float(recording.t[-1]) / wall if wall > 0 else math.inf,
        cpu_real_time_factor=float(recording.t[-1]) / cpu if cpu > 0 else math.inf,
        render_time_s=render_time,
        min_distance_m={n: float(distances[:, i].min()) for i, n in enumerate(objects)},
        min_true_distance_m={n: float(true[:, i].min()) for i, n in enumerate(objects)},
        min_d_uo_m=float(np.min(recording.extra["d_uo"])) if has_unexpected else None,
        unexpected_contacts=sum(1 for p in samples if p.contacts),
        first_contact=first,
        stop_requested_s=stop_time,
        stop_mode=estop.mode.value if estop is not None else None,
        time_to_stop_s=report.time_to_stop if report is not None else None,
        drift=(float(last.foot_drift[0]), float(last.foot_drift[1]), float(last.foot_drift[2])),
    )
