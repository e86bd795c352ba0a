"""What the MuJoCo full body measured in a run, and its walking metrics (``metrics.json``).

Recorded after every tick of the loop (:class:`~coexistence.framework.loop.LoopTick`), from
the simulation (world frame, measured, at the *end* of each period):

- the :class:`~coexistence.framework.recording.Recording`: ``com`` (n, 3) and ``com_vel`` (n, 3)
  measured; ``zmp`` (n, 2) the *measured* ZMP (the CoM ground projection when no foot touches
  the floor); ``zmp_margin`` (n,) its signed distance to the polygon of the feet measured in
  contact at their measured sole poses (m, positive inside; against both soles when none is;
  the poses are logged every tick, the distances computed once the run is over);
  ``footsteps`` (k, 5) the planned footsteps in the order they touched down; the extra arrays
  of :data:`EXTRA_ARRAYS`;
- :class:`FullBodyMetrics`.

The centre of pressure computed from contact forces lies inside the contact area by
construction: ``zmp_margin`` only shows contact-model and contact-flag effects (sub-millimetre
penetration, one period of flag lag at a landing), not balance; the balance figures that can
fail are :class:`~coexistence.sim.foot_balance.BalanceFigures` (CoP against the planned ZMP,
CoP on a sole edge, slip, friction-cone use, tilt), the CoM tracking and the actuator load
(:class:`~coexistence.plants.mujoco.actuators.ActuatorLoad`: per-joint peak and rms torque and
peak speed against the motors' limits, over every physics step of the run).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import cast

import numpy as np
from numpy.typing import NDArray

from coexistence.framework.loop import LoopTick
from coexistence.framework.recording import Recording
from coexistence.gait.footsteps import Footstep, Side
from coexistence.gait.locomotion import SolveStatus
from coexistence.gait.support import convex_hull, foot_rectangle, signed_distance
from coexistence.gait.timing import FootGeometry
from coexistence.plants.mujoco.framework_robot import FullBodyRobot
from coexistence.plants.mujoco.scene import sole_site_ids
from coexistence.plants.mujoco.simulation import FullBodySimulation
from coexistence.safety import RobotState
from coexistence.sim.collect import behavior_flags, touched_down_footsteps
from coexistence.sim.estimation_metrics import EstimationRecorder
from coexistence.sim.foot_balance import BalanceFigures, FootBalance
from coexistence.world.frames import PlanFrame

FloatArray = NDArray[np.float64]

ZMP_EXCURSION_TOLERANCE = 0.005
"""Bound (m) on the measured ZMP outside the measured support polygon for
``zmp_within_tolerance`` (3% of NAO's sole; module docstring)."""

EXTRA_ARRAYS = {
    "q": "(n, nq) measured robot configuration: free joint (x, y, z m; quaternion w, x, y, z), "
    "then the hinge joints (rad) in MJCF order",
    "zmp_planned": "(n, 2) m, the IS-MPC's ZMP for the end of the period (plan frame)",
    "zmp_planned_world": "(n, 2) m, the same in the world (the CoP's reference)",
    "com_planned": "(n, 3) m, where the measured CoM should be (IK target + CoM-offset estimate, "
    "world)",
    "fell": "(n,) 0/1, the robot had fallen by the end of the period (latched)",
    "feet_contact": "(n, 2) 0/1, left and right foot measured in contact",
    "reference": "(n, 3) the velocity command: vx, vy (m/s, robot frame), omega (rad/s)",
    "mpc_status": "(n,) 0 ok, 1 fallback, 2 failed (JVRC-1: of the last replan)",
    "foot_drift": "(n, 3) the plan frame in the world (footstep-drift estimate): x m, y m, yaw rad",
    "humans": "(n, h, 2) m, people's positions (NaN when absent); only with [[humans]]",
    "d_uo": "(n,) m, perceived distance to the closest unexpected object",
    "object_distance": "(n, o) m, true (geometric) distance to each person then obstacle",
    "unexpected_contact": "(n,) 0 none, 1 lower body, 2 upper body (sensed)",
    "r_fall": "(n,) the filtered r_fall the supervisor reads (sec. 6.1)",
    "behaviors": "(n, 7) 0/1, the active behaviors in coexistence.safety.Behavior order",
    "state": "(n,) the robot state's index in coexistence.safety.RobotState",
    "scale_factor": "(n,) the supervisor's velocity/force scale factor (1 unless scaling)",
    "r_fall_raw": "(n,) the raw r_fall estimate",
    "capture_risk": "(n,) its capture-point term",
    "zmp_risk": "(n,) its ZMP term",
    "tilt_risk": "(n,) its tilt term",
    "capture_margin": "(n,) m, the capture point's signed distance to the viable region",
}


@dataclass(frozen=True)
class FullBodyMetrics:
    """Metrics of a full-body run (SI units; merged into ``metrics.json``).

    Attributes:
        fell: the robot fell; fall_time_s and fall_reason if so.
        max_zmp_excursion_m: largest distance of the measured ZMP outside the measured
            support polygon (0 if always inside); zmp_within_tolerance: it stayed below
            :data:`ZMP_EXCURSION_TOLERANCE` (module docstring: a contact-model check).
        com_tracking_rms_m, com_tracking_max_m: |measured CoM - CoM target|.
        mean_speed_m_s: mean measured CoM velocity (vx, vy) in the torso's world heading;
            mean_reference_m_s: the mean command; mean_turn_rate_rad_s and its reference.
        distance_walked_m: path length of the CoM ground projection.
        mpc_cycles, mpc_fallbacks, mpc_failures: IS-MPC solves and their outcomes;
            mpc_solve_median_ms, mpc_solve_p99_ms, mpc_solve_max_ms: their wall time.
        real_time_factor, cpu_real_time_factor: simulated / wall and / process CPU time of
            the loop (without rendering).
        min_true_distance_m: smallest geometric robot-to-object distance per person and
            obstacle (m), by name; min_d_uo_m: smallest perceived d_uo (None without
            unexpected objects).
        unexpected_contacts: periods with an unexpected contact; first_contact: "time s:
            body -> object" of the first one (None if none).
        stop_requested_s: time of the emergency stop (None: no stop); stop_mode: the stop's
            final mode; time_to_stop_s: from the trigger to static balance (None if not).
        drift: final plan frame in the world (x m, y m, yaw rad).
        balance: :class:`BalanceFigures` (its fields flattened into metrics.json).
        max_com_cop_distance_m: max per-axis |CoM - measured CoP| (what ``com_bounded`` of
            the gait metrics read on the full body before: the CoP jumps to the sole edges,
            so it exceeded the 0.1 m divergence distance on normal walks; ``com_bounded`` is
            now judged against the planned ZMP, as on the reduced model).
        actuators: per actuator, :meth:`ActuatorLoad.summary` (peak and rms torque against
            the peak and rated torque, share of the steps at the envelope, peak speed against
            the no-load speed); empty for a model without limits.
        max_torque_ratio, max_rms_torque_ratio, max_speed_ratio: the largest peak / peak
            limit (at most 1: the envelope clamps), rms / rated and peak speed / no-load speed
            over the actuators; max_torque_joint, max_speed_joint: where they occur;
            max_saturated_share: the largest share of the physics steps an actuator spent at
            its envelope, saturated_joint: which.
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
    mpc_solve_max_ms: float
    real_time_factor: float
    cpu_real_time_factor: float
    min_true_distance_m: dict[str, float]
    min_d_uo_m: float | None
    unexpected_contacts: int
    first_contact: str | None
    stop_requested_s: float | None
    stop_mode: str | None
    time_to_stop_s: float | None
    drift: tuple[float, float, float]
    balance: BalanceFigures
    max_com_cop_distance_m: float
    actuators: dict[str, dict[str, float]]
    max_torque_ratio: float
    max_rms_torque_ratio: float
    max_speed_ratio: float
    max_torque_joint: str | None
    max_speed_joint: str | None
    max_saturated_share: float
    saturated_joint: str | None

    def to_json(self) -> dict[str, object]:
        out = asdict(self)
        out.update(out.pop("balance"))
        return out


def _actuator_figures(
    summary: dict[str, dict[str, float]],
) -> tuple[float, float, float, str | None, str | None]:
    """(max peak ratio, max rms ratio, max speed ratio, joint of the first, of the third)."""
    if not summary:
        return 0.0, 0.0, 0.0, None, None
    torque = max(summary, key=lambda n: summary[n]["peak_ratio"])
    speed = max(summary, key=lambda n: summary[n]["speed_ratio"])
    rms = max(v["rms_ratio"] for v in summary.values())
    return summary[torque]["peak_ratio"], rms, summary[speed]["speed_ratio"], torque, speed


def sole_poses(sim: FullBodySimulation) -> FloatArray:
    """(left, right) measured sole sites now, rows (x m, y m, yaw rad) (world), shape (2, 3)."""
    data = sim.data
    out = np.empty((2, 3))
    for row, site in enumerate(sole_site_ids(sim.scene)):
        rot = data.site_xmat[site]  # row-major 3 x 3
        out[row, :2] = data.site_xpos[site, :2]
        out[row, 2] = float(np.arctan2(rot[3], rot[0]))
    return out


def support_margin(
    zmp: FloatArray, soles: FloatArray, left: bool, right: bool, foot: FootGeometry
) -> float:
    """Signed distance (m) of ``zmp`` (2,) to the polygon of the soles in contact at the poses
    ``soles`` (2, 3) (:func:`sole_poses`; both soles when none is in contact)."""
    feet = [
        Footstep(float(soles[i, 0]), float(soles[i, 1]), float(soles[i, 2]), Side.LEFT)
        for i, down in enumerate((left, right))
        if down or not (left or right)
    ]
    if len(feet) == 1:  # a sole rectangle is convex and counter-clockwise already
        return float(signed_distance(zmp, foot_rectangle(feet[0], foot)))
    corners = np.vstack([foot_rectangle(f, foot) for f in feet])
    return float(signed_distance(zmp, convex_hull(corners)))


def measured_support_margin(
    sim: FullBodySimulation, zmp: FloatArray, left: bool, right: bool, foot: FootGeometry
) -> float:
    """Signed distance (m) of ``zmp`` to the polygon of the soles in contact at their
    measured poses (both soles when none is)."""
    return support_margin(zmp, sole_poses(sim), left, right, foot)


class WalkRecorder:
    """Records the measured walk of a full-body run (module docstring). Mutable."""

    def __init__(self, robot: FullBodyRobot, foot: FootGeometry, objects: Sequence[str]) -> None:
        self.robot = robot
        self.foot = foot
        self.objects = tuple(objects)
        self._rows: dict[str, list[object]] = {
            k: []
            for k in (
                "com", "com_vel", "zmp", "margin", "q", "fell", "feet", "com_target", "drift",
                "distances", "contact", "contact_text", "heading", "zmp_planned_world",
            )
        }  # fmt: skip
        self._fall: tuple[float, str | None] | None = None
        self.estimation = EstimationRecorder(robot)
        """The state estimate against the truth (``metrics.json``'s ``estimation_*``)."""
        self._balance = FootBalance(robot.simulation)
        if robot.simulation.load is not None:
            robot.simulation.load.reset()  # the run from here on, without the settle

    def record(self, tick: LoopTick) -> None:
        """Fold in one tick (after the robot applied it)."""
        self.estimation.record()
        robot, r = self.robot, self._rows
        state = robot.state
        zmp = state.zmp if state.zmp is not None else state.com[:2]
        r["com"].append(state.com.copy())
        r["com_vel"].append(state.com_velocity.copy())
        r["zmp"].append(np.asarray(zmp, dtype=float).copy())
        # the margin itself is computed after the run (recording()), from what it needs
        r["margin"].append((sole_poses(robot.simulation), state.feet.left, state.feet.right))
        r["q"].append(state.qpos.copy())
        r["fell"].append(float(state.fell))
        r["feet"].append((float(state.feet.left), float(state.feet.right)))
        frame = robot.plan_frame
        r["drift"].append(frame.pose)
        planned = (
            frame.to_world(np.asarray(tick.output.zmp_plan[0], dtype=float))
            if len(tick.output.zmp_plan)
            else None
        )
        r["zmp_planned_world"].append(
            planned if planned is not None else np.asarray(zmp, dtype=float).copy()
        )
        self._balance.record(planned, state.zmp, state.torso_tilt)
        reference = robot.last_reference
        target = state.com.copy() if reference is None else _com_target(robot, frame)
        r["com_target"].append(target)
        torso = reference.torso_yaw if reference is not None else None
        r["heading"].append((torso or 0.0) + frame.yaw)
        distances = robot.simulation.distances()
        r["distances"].append([distances.get(name, math.inf) for name in self.objects])
        sensed = robot.contact()
        level = 0.0
        for c in sensed.contacts:
            level = max(level, 2.0 if c.upper_body else 1.0)
        r["contact"].append(level)
        r["contact_text"].append(
            f"{tick.t:.2f} s: {sensed.contacts[0].robot_body} -> {sensed.contacts[0].other}"
            if sensed.contacts
            else None
        )
        if state.fell and self._fall is None:
            reason = state.fall_reason.value if state.fall_reason else None
            self._fall = (tick.t, reason)

    def recording(self, ticks: Sequence[LoopTick], humans: FloatArray) -> Recording:
        """The measured recording of the ticks (module docstring)."""
        r = self._rows
        n = len(ticks)
        status = {SolveStatus.OK: 0.0, SolveStatus.FALLBACK: 1.0, SolveStatus.FAILED: 2.0}
        zmp_planned = np.array(
            [k.output.zmp_plan[0] if len(k.output.zmp_plan) else k.state.zmp for k in ticks],
            dtype=float,
        )
        extra: dict[str, FloatArray] = {
            "q": np.array(r["q"]),
            "zmp_planned": zmp_planned.reshape(n, 2),
            "zmp_planned_world": np.array(r["zmp_planned_world"], dtype=float).reshape(n, 2),
            "com_planned": np.array(r["com_target"]).reshape(n, 3),
            "fell": np.array(r["fell"], dtype=float),
            "feet_contact": np.array(r["feet"], dtype=float).reshape(n, 2),
            "reference": np.array(
                [(k.reference.vx, k.reference.vy, k.reference.omega) for k in ticks]
            ).reshape(n, 3),
            "mpc_status": np.array([status[k.output.status] for k in ticks]),
            "foot_drift": np.array(r["drift"]).reshape(n, 3),
            "d_uo": np.array([k.d_uo for k in ticks]),
            "object_distance": np.array(r["distances"], dtype=float).reshape(n, len(self.objects)),
            "unexpected_contact": np.array(r["contact"], dtype=float),
            "r_fall": np.array([k.r_fall for k in ticks]),
            "behaviors": behavior_flags(ticks),
            "state": np.array([list(RobotState).index(k.supervisor.state) for k in ticks], float),
            "scale_factor": np.array([k.supervisor.scale_factor for k in ticks]),
        }
        if humans.shape[1]:
            extra["humans"] = humans
        return Recording(
            t=np.array([k.t + self.robot.dt for k in ticks]),
            com=np.array(r["com"]).reshape(n, 3),
            com_vel=np.array(r["com_vel"]).reshape(n, 3),
            zmp=np.array(r["zmp"]).reshape(n, 2),
            zmp_margin=self._margins(),
            footsteps=touched_down_footsteps(ticks),
            extra=extra,
        )

    def _margins(self) -> FloatArray:
        """(n,) :func:`support_margin` of every tick's measured ZMP (m)."""
        zmps = cast(list[FloatArray], self._rows["zmp"])
        rows = cast(list[tuple[FloatArray, bool, bool]], self._rows["margin"])
        return np.array(
            [support_margin(z, soles, left, right, self.foot)
             for z, (soles, left, right) in zip(zmps, rows, strict=True)],
            dtype=np.float64,
        )  # fmt: skip

    def metrics(
        self,
        ticks: Sequence[LoopTick],
        recording: Recording,
        *,
        loop_time: tuple[float, float],
        stop: tuple[float | None, str | None, float | None],
        has_unexpected: bool,
    ) -> FullBodyMetrics:
        """:class:`FullBodyMetrics` of the run; ``loop_time`` (wall, CPU) s of the loop,
        ``stop`` (requested time, final mode, time to stop)."""
        r = self._rows
        wall, cpu = loop_time
        error = np.linalg.norm(recording.com - recording.extra["com_planned"], axis=1)
        heading = np.array(r["heading"], dtype=float)
        v = recording.com_vel[:, :2]
        c, s = np.cos(heading), np.sin(heading)
        local = np.column_stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1]])
        reference = recording.extra["reference"]
        duration = recording.t[-1] - recording.t[0] if len(ticks) > 1 else 0.0
        unwrapped = np.unwrap(heading)
        turn = float((unwrapped[-1] - unwrapped[0]) / duration) if duration > 0 else 0.0
        solves = [k.output for k in ticks if k.output.solve_time > 0.0]
        solve_ms = np.array([o.solve_time for o in solves]) * 1e3 if solves else np.zeros(1)
        statuses = [o.status for o in solves]
        true = recording.extra["object_distance"]
        texts = [x for x in r["contact_text"] if x is not None]
        path = np.linalg.norm(np.diff(recording.com[:, :2], axis=0), axis=1).sum()
        simulated = float(recording.t[-1] - recording.t[0]) + self.robot.dt
        drift = r["drift"][-1]
        assert isinstance(drift, np.ndarray)
        requested, mode, time_to_stop = stop
        load = self.robot.simulation.load
        summary = load.summary() if load is not None else {}
        torque, rms, speed, torque_joint, speed_joint = _actuator_figures(summary)
        saturated = max(summary, key=lambda n: summary[n]["saturated_share"], default=None)
        com_cop = np.abs(recording.com[:, :2] - recording.zmp)
        return FullBodyMetrics(
            fell=self._fall is not None,
            fall_time_s=self._fall[0] if self._fall is not None else None,
            fall_reason=self._fall[1] if self._fall is not None else None,
            max_zmp_excursion_m=float(max(0.0, -float(np.min(recording.zmp_margin)))),
            zmp_within_tolerance=bool(np.min(recording.zmp_margin) > -ZMP_EXCURSION_TOLERANCE),
            com_tracking_rms_m=float(np.sqrt(np.mean(error**2))),
            com_tracking_max_m=float(np.max(error)),
            mean_speed_m_s=(float(np.mean(local[:, 0])), float(np.mean(local[:, 1]))),
            mean_reference_m_s=(float(np.mean(reference[:, 0])), float(np.mean(reference[:, 1]))),
            mean_turn_rate_rad_s=turn,
            mean_reference_turn_rate_rad_s=float(np.mean(reference[:, 2])),
            distance_walked_m=float(path),
            mpc_cycles=len(solves),
            mpc_fallbacks=statuses.count(SolveStatus.FALLBACK),
            mpc_failures=statuses.count(SolveStatus.FAILED),
            mpc_solve_median_ms=float(np.median(solve_ms)),
            mpc_solve_p99_ms=float(np.percentile(solve_ms, 99)),
            mpc_solve_max_ms=float(np.max(solve_ms)),
            real_time_factor=simulated / wall if wall > 0 else math.inf,
            cpu_real_time_factor=simulated / cpu if cpu > 0 else math.inf,
            min_true_distance_m={n: float(true[:, i].min()) for i, n in enumerate(self.objects)},
            min_d_uo_m=float(np.min(recording.extra["d_uo"])) if has_unexpected else None,
            unexpected_contacts=sum(1 for x in r["contact"] if x),
            first_contact=str(texts[0]) if texts else None,
            stop_requested_s=requested,
            stop_mode=mode,
            time_to_stop_s=time_to_stop,
            drift=(float(drift[0]), float(drift[1]), float(drift[2])),
            balance=self._balance.figures(),
            max_com_cop_distance_m=float(np.max(com_cop)) if com_cop.size else 0.0,
            actuators=summary,
            max_torque_ratio=torque,
            max_rms_torque_ratio=rms,
            max_speed_ratio=speed,
            max_torque_joint=torque_joint,
            max_speed_joint=speed_joint,
            max_saturated_share=summary[saturated]["saturated_share"] if saturated else 0.0,
            saturated_joint=saturated,
        )


def _com_target(robot: FullBodyRobot, frame: PlanFrame) -> FloatArray:
    """Where the measured CoM should be at the end of the period (m, world), (3,): the IK
    target plus the CoM-offset estimate (plan frame), in the world."""
    assert robot.last_reference is not None
    plan = robot.last_reference.com + robot.executor.mapper.offset
    return np.array([*frame.to_world(plan[:2]), plan[2]])
