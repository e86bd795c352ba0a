"""IS-MPC scenarios on the reduced model (thesis sec. 3.3, 7.2).

The IS-MPC plans every control period from the measured LIP state (:mod:`.reduced_model`),
tracking the scripted ``[[commands]]`` under the ``[[pushes]]``. The run stops early once the
CoM has diverged: farther than ``divergence_distance`` from the support feet (the standard MPC
at a short horizon, Fig. 3.5).

Metrics (:class:`MpcMetrics`, SI units): mean tracked velocity against the mean reference, in
the robot frame (the frame of the support foot), and the turning rate; the largest violation of
the ZMP constraint (eq. 3.13, :func:`~coexistence.gait.ismpc.checks.zmp_box_violation`), of the
kinematic constraint (eq. 3.14) and of theta_max; the divergence flag; solver fallbacks and
failures; the MPC iteration time (median, p99).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace

import numpy as np

from coexistence.behaviors.emergency_stop import EmergencyStop, EmergencyStopParameters
from coexistence.behaviors.push_recovery import RecoveryCriteria, assess_recovery
from coexistence.gait.ismpc import Formulation, IsMpc, MpcParameters, TailKind
from coexistence.gait.ismpc.checks import (
    feasibility_violation,
    yaw_step_violation,
    zmp_box_violation,
)
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import SolveStatus, VelocityReference
from coexistence.gait.support import signed_distance, support_polygon
from coexistence.robots import RobotConstants
from coexistence.robots.jvrc1 import HRP4_MPC
from coexistence.robots.nao import NAO_MPC
from coexistence.sim.commands import CommandSchedule
from coexistence.sim.recording import Recording
from coexistence.sim.reduced_model import ClosedLoopTick, run_closed_loop, touched_down_footsteps
from coexistence.sim.scenario import IsMpcSection, Scenario


@dataclass(frozen=True)
class MpcMetrics:
    """IS-MPC closed-loop metrics (see the module docstring)."""

    formulation: str
    tail: str
    horizon_s: float
    mean_velocity_m_s: tuple[float, float]
    mean_reference_m_s: tuple[float, float]
    mean_turn_rate_rad_s: float
    mean_reference_turn_rate_rad_s: float
    max_zmp_constraint_violation_m: float
    max_kinematic_violation_m: float
    max_yaw_step_violation_rad: float
    diverged: bool
    diverged_at_s: float | None
    solver_fallbacks: int
    solver_failures: int
    mpc_iteration_median_us: float
    mpc_iteration_p99_us: float
    push_recovered: bool | None = None
    stop: dict[str, object] | None = None

    def to_json(self) -> dict[str, object]:
        return asdict(self)


def mpc_parameters(section: IsMpcSection, robot: RobotConstants) -> MpcParameters:
    """The robot's IS-MPC parameter set with the section's overrides."""
    name = section.parameter_set or ("hrp4" if robot.name == "jvrc1" else "nao")
    base = HRP4_MPC if name == "hrp4" else NAO_MPC
    changes: dict[str, object] = {
        "formulation": Formulation(section.formulation),
        "tail": TailKind(section.tail),
    }
    for key in ("horizon", "k_x", "k_y", "initial_double_support", "theta_max"):
        value = getattr(section, key)
        if value is not None:
            changes[key] = value
    if section.single_support is not None or section.double_support is not None:
        changes["timing"] = type(base.timing)(
            single_support=section.single_support or base.timing.single_support,
            double_support=section.double_support or base.timing.double_support,
        )
    return base.replace(**changes)


def run_ismpc(
    scenario: Scenario, robot: RobotConstants, progress: Callable[[float], None] | None
) -> tuple[Recording, MpcMetrics, float]:
    """Run an ``ismpc`` scenario; returns the recording, its metrics and the CoM bound (m)."""
    section = scenario.ismpc
    assert section is not None
    params = mpc_parameters(section, robot)
    duration = scenario.scenario.duration
    mpc = IsMpc.standing(params, start_time=section.start_time)
    stop = scenario.emergency_stop
    generator: IsMpc | EmergencyStop = mpc
    if stop is not None:
        generator = EmergencyStop(
            mpc,
            EmergencyStopParameters(
                velocity_tolerance=stop.velocity_tolerance,
                position_tolerance=stop.position_tolerance,
                sole_margin=stop.sole_margin,
            ),
        )
        generator.request_stop(stop.time)
    schedule = CommandSchedule(scenario.commands)
    zero = VelocityReference()
    diverged_at: float | None = None

    def reference(t: float, state: LipState) -> VelocityReference:
        if stop is not None and t >= stop.time - 1e-9:
            return zero  # thesis sec. 5.3: the references are set to zero
        return schedule.at(t)

    def watch(tick: ClosedLoopTick) -> bool:
        nonlocal diverged_at
        centre = np.mean([f.position for f in tick.output.phase.support], axis=0)
        elapsed = tick.t - section.start_time
        if progress is not None and round(elapsed / params.delta) % 50 == 0:
            progress(elapsed / duration)
        if float(np.linalg.norm(tick.state.com - centre)) > section.divergence_distance:
            diverged_at = tick.t
            return True
        return False

    ticks = run_closed_loop(
        generator,
        model=params.lip,
        mass=robot.mass,
        initial_state=LipState.at_rest([0.0, 0.0]),
        reference=reference,
        duration=duration,
        control_period=params.delta,
        pushes=scenario.pushes,
        on_tick=watch,
        start_time=section.start_time,
    )
    recording = _recording(ticks, robot)
    metrics = _metrics(ticks, params, section, mpc, diverged_at)
    if scenario.pushes and diverged_at is None:
        push_time = max(p.time for p in scenario.pushes)
        criteria = RecoveryCriteria()
        if ticks[-1].t >= push_time + criteria.settle_time:
            verdict = assess_recovery(
                ticks, push_time=push_time, parameters=params, criteria=criteria
            )
            metrics = replace(metrics, push_recovered=verdict.recovered)
    elif scenario.pushes:
        metrics = replace(metrics, push_recovered=False)
    if isinstance(generator, EmergencyStop):
        metrics = replace(metrics, stop=_stop_metrics(generator))
    return recording, metrics, section.divergence_distance


def _stop_metrics(stop: EmergencyStop) -> dict[str, object]:
    """The emergency-stop outcome (thesis sec. 5.3): time and steps to stop, the capture-point
    margin at the end, static balance."""
    report = stop.report
    if report is None:
        return {"reached_static_balance": False, "mode": stop.mode.value}
    return {
        "trigger_time_s": report.trigger_time,
        "trigger_phase": report.trigger_phase.value,
        "capture_point_inside_at_trigger": report.capture_point_inside,
        "steps_to_stop": report.steps_taken,
        "stopped_in_single_support": report.swing_held,
        "time_to_stop_s": report.time_to_stop,
        "static_time_s": report.static_time,
        "end_time_s": report.end_time,
        "capture_point_margin_m": report.capture_point_margin,
        "zmp_margin_m": report.zmp_margin,
        "reached_static_balance": report.reached_static_balance,
    }


def _recording(ticks: list[ClosedLoopTick], robot: RobotConstants) -> Recording:
    n = len(ticks)
    com = np.array([k.state.com for k in ticks])
    vel = np.array([k.state.com_velocity for k in ticks])
    zmp = np.array([k.state.zmp for k in ticks])
    margin = np.array(
        [signed_distance(k.state.zmp, support_polygon(k.output.phase, robot.foot)) for k in ticks]
    )
    reference = np.array([(k.reference.vx, k.reference.vy, k.reference.omega) for k in ticks])
    status = np.array([list(SolveStatus).index(k.output.status) for k in ticks], dtype=float)
    return Recording(
        t=np.array([k.t for k in ticks]),
        com=np.hstack([com, np.full((n, 1), robot.lip.com_height)]),
        com_vel=np.hstack([vel, np.zeros((n, 1))]),
        zmp=zmp,
        zmp_margin=margin,
        footsteps=touched_down_footsteps(ticks),
        extra={
            "reference": reference,  # (n, 3): vx (m/s), vy (m/s), omega (rad/s), robot frame
            "solve_time": np.array([k.output.solve_time for k in ticks]),  # (n,) s
            "status": status,  # (n,): 0 ok, 1 fallback, 2 failed
        },
    )


def _metrics(
    ticks: list[ClosedLoopTick],
    params: MpcParameters,
    section: IsMpcSection,
    mpc: IsMpc,
    diverged_at: float | None,
) -> MpcMetrics:
    local_v = []
    for k in ticks:
        heading = k.output.phase.support[0].yaw
        c, s = math.cos(heading), math.sin(heading)
        vx, vy = k.state.com_velocity
        local_v.append((c * vx + s * vy, -s * vx + c * vy))
    feet = [mpc.fixed_footsteps[j] for j in sorted(mpc.fixed_footsteps)]
    kinematic = [feasibility_violation(params, a, b) for a, b in itertools.pairwise(feet[1:])]
    yaw_steps = [yaw_step_violation(params, a, b) for a, b in itertools.pairwise(feet[1:])]
    duration = ticks[-1].t - ticks[0].t if len(ticks) > 1 else 0.0
    turn = (feet[-1].yaw - feet[1].yaw) / duration if len(feet) > 2 and duration > 0 else 0.0
    times = np.array([k.output.solve_time for k in ticks]) * 1e6
    statuses = [k.output.status for k in ticks]
    return MpcMetrics(
        formulation=section.formulation,
        tail=section.tail,
        horizon_s=params.horizon,
        mean_velocity_m_s=tuple(np.mean(local_v, axis=0).tolist()),
        mean_reference_m_s=(
            float(np.mean([k.reference.vx for k in ticks])),
            float(np.mean([k.reference.vy for k in ticks])),
        ),
        mean_turn_rate_rad_s=float(turn),
        mean_reference_turn_rate_rad_s=float(np.mean([k.reference.omega for k in ticks])),
        max_zmp_constraint_violation_m=max(
            zmp_box_violation(params, k.state.zmp, k.output.phase) for k in ticks
        ),
        max_kinematic_violation_m=max(kinematic, default=0.0),
        max_yaw_step_violation_rad=max(yaw_steps, default=0.0),
        diverged=diverged_at is not None,
        diverged_at_s=diverged_at,
        solver_fallbacks=statuses.count(SolveStatus.FALLBACK),
        solver_failures=statuses.count(SolveStatus.FAILED),
        mpc_iteration_median_us=float(np.median(times)),
        mpc_iteration_p99_us=float(np.percentile(times, 99)),
    )
