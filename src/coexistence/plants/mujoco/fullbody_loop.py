"""The full-body closed loop: gait generator -> whole-body IK -> MuJoCo physics, every period.

Each control period ``dt`` (10 ms), in this order (upkie-style fallback order at the end):

1. measure: the simulator's :class:`RobotState` at ``t`` gives the LIP state (CoM position and
   velocity, measured ZMP; :meth:`RobotState.lip_state`), or with ``estimation`` the CoM, its
   velocity, the ZMP and the soles estimated from the IMU and encoders
   (:class:`~coexistence.plants.mujoco.sensors.SensorEstimation`);
2. plan: ``generator.step(t, lip_state, reference(t, lip_state))`` (the IS-MPC replans from the
   measured state, so pushes and model errors are corrected; a planned gait ignores it);
3. map to tasks (:class:`TaskMapper`): CoM at the plan's next sample (``com_plan[0]``, the CoM at
   ``t + dt``) at the constant LIP height, minus the estimated CoM offset (below); support
   feet at their footsteps on the floor; the swing foot on ``output.swing`` at ``t + dt``;
   torso upright at the feet heading; head looking ``gaze_distance`` ahead;
4. IK (:class:`KinematicController`) from its own previous command (the kinematic loop is closed
   on the model, the dynamic loop on the generator through the measured CoM/ZMP);
5. physics over ``[t, t + dt)`` with the pushes due in it; stop if the robot fell.

CoM offset compensation (gravity sag). The position servos sag under load (kp dq = tau), the
support foot rolls on its edge, and the real multibody differs from the IK's own configuration:
the measured CoM c_m sits a few millimetres from the IK model's CoM c_k. Feeding c_m to the
MPC and sending its plan (which starts at c_m) to the IK would add that offset e = c_m - c_k
again every period: the CoM would run away at e / dt. The mapper therefore keeps a low-pass
estimate e_hat of e (time constant ``offset_time_constant``) and asks the IK for
``com_plan[0] - e_hat``, so that the *measured* CoM follows the plan. Fast deviations (a push)
pass the filter and reach the MPC as a state error; the slowly varying sag does not.
The filter is an integrator of the CoM error (gain 1 / tau), so while the robot stands it is
held whenever the measured capture point is more than ``offset_hold_error`` (1 cm) from the
plan's (conditional integration, an anti-windup): a push or a person leaning on the robot is a
disturbance, not sag. Integrated, it moved the CoM target past the stance by centimetres, and
JVRC-1 rocked from one sole edge to the other with a growing amplitude until it fell
(``walk_into_fullbody``: 0.1-0.3 m/s walkers from the side; docs/evasion.md).

State fed to the generator (:class:`LipObserver`). The IS-MPC's constraints are tight (NAO
set: ZMP box 2 cm, the current support foot fixed for the whole single support): a raw
measured state (CoM velocity kicked by every touch-down, the CoP jumping to a sole edge) is
outside what they allow within ~10 ms of the first lift-off, the QP is infeasible and the
generator falls back to its shifted plan every other tick (diagnosed in docs/fullbody.md). The
loop therefore feeds a Luenberger observer of the LIP state, x_hat+ = A x_hat + B zdot + L (y -
(A x_hat + B zdot)), predicted with the generator's own ZMP velocity and corrected towards
the measured CoM and CoM velocity with per-tick gains (time constant dt / L, 0.2 s by
default); the ZMP state is the predicted (planned) one, the standard IS-MPC practice in
simulation. Persistent errors (a push, drift) reach the MPC within a few tenths of a second and
move its footsteps; the touch-down transients do not.

Footstep drift (frame of the plan). The IK runs open loop on its own configuration, so its soles
are exactly on the planned footsteps, but every real touch-down lands a little off (servo lag,
sag): on JVRC-1 the real soles fall about 1.3 mm per step behind the plan, cumulatively (3 cm
after 25 s). The rest of the real robot moves with its soles (the CoM-offset estimate grew with
the drift), so the CoM was kept on the plan while the real feet were 3 cm behind the planned
ones: the real ZMP sat that far towards the toes of the real soles, the IS-MPC (blind to it)
fell back from 23 s and the robot fell at 24.8 s. :class:`FootDrift` estimates the drift d of
the real support soles from their planned footsteps (low-pass, ``drift_time_constant``), and
the loop works in the frame of the plan: the measured CoM, ZMP and capture point are shifted by
-d before the observer, the CoM-offset estimate and the capture-point feedback, so the IS-MPC
plans the CoM relative to where the feet really are (the planned footsteps, moved with them).
The IS-MPC's footsteps themselves are unchanged (its API takes no measured footsteps). The
real soles also turn a little at every step (JVRC-1: +0.06 rad, NAO: -0.05 rad after 30 s of a
straight walk), so the drift is a planar rigid motion (x, y, yaw), and the state is mapped by its
inverse (velocity rotated). Since the robot then walks straight in the frame of the plan but
along a curve in the world (JVRC-1: 0.5 m sideways over 2.6 m), a heading hold corrects the
command: omega_gen = omega + k_psi wrap(psi_goal - psi_measured), psi_goal the integral of the
commanded omega from the initial heading, psi_measured the plan's support-foot heading plus the
drift yaw (``heading_gain`` k_psi = 0.5 1/s), acting with a hysteresis band
(``heading_deadband``, 0.02 rad) so that the footstep yaws stay constant between corrections.

Capture-point feedback (DCM tracking, fast). ``dcm_gain`` k adds
``c_ref = c_plan + k (xi_plan - xi_m) / eta`` with xi = c + c'/eta to the CoM target, which
moves the CoM against a capture-point error within the period (a push forward moves the target
back, the ZMP forward). It is the fast inner loop under the IS-MPC (default 0.5) and the only
feedback of an open-loop generator (the planned gait).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.control.drift import FootDrift, MeasuredSole
from coexistence.control.kinematic_controller import KinematicController
from coexistence.control.loop_settings import LoopSettings, default_settings
from coexistence.control.observer import LipObserver
from coexistence.control.references import (
    ArmPosture,
    HandTargets,
    JointCommand,
    WholeBodyReference,
)
from coexistence.control.task_mapping import TaskMapper
from coexistence.errors import ParameterError, require_positive
from coexistence.gait.footsteps import Side
from coexistence.gait.lipm import GRAVITY, LipState, capture_point
from coexistence.gait.locomotion import LocomotionOutput
from coexistence.plants.disturbances import Push
from coexistence.plants.mujoco.sag import SagFeedForward
from coexistence.plants.mujoco.scene import sole_site_ids
from coexistence.plants.mujoco.sensors import SensorEstimation
from coexistence.plants.mujoco.simulation import FullBodySimulation
from coexistence.plants.mujoco.state import RobotState

FloatArray = NDArray[np.float64]
_ZERO3 = np.zeros(3)
_ZERO3.setflags(write=False)


def _rotation(yaw: float) -> FloatArray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def measured_soles(simulation: FullBodySimulation, state: RobotState) -> dict[Side, MeasuredSole]:
    """The sole sites now (m, rad, world) with the feet's measured contact in ``state``."""
    data = simulation.data
    left, right = sole_site_ids(simulation.scene)
    out = {}
    for site, side, down in ((left, Side.LEFT, state.feet.left),
                             (right, Side.RIGHT, state.feet.right)):  # fmt: skip
        rot = data.site_xmat[site]  # row-major 3 x 3
        yaw = math.atan2(rot[3], rot[0])
        out[side] = MeasuredSole(data.site_xpos[site, :2].copy(), yaw, bool(down))
    return out


def to_world(drift: FloatArray, xy: FloatArray) -> FloatArray:
    """Plan-frame point (2,) (m) in the world under ``drift`` (x, y, yaw)."""
    return _rotation(float(drift[2])) @ xy + drift[:2]


def shifted(state: RobotState, drift: FloatArray) -> RobotState:
    """``state`` in the frame of the planned footsteps: CoM, CoM velocity and ZMP mapped by
    the inverse of ``drift`` (x, y, yaw) (m, m, rad), shape (3,)."""
    if not drift.any():
        return state
    back = _rotation(-float(drift[2]))
    com = state.com.copy()
    com[:2] = back @ (state.com[:2] - drift[:2])
    velocity = state.com_velocity.copy()
    velocity[:2] = back @ state.com_velocity[:2]
    zmp = None if state.zmp is None else back @ (state.zmp - drift[:2])
    return dataclasses.replace(state, com=com, com_velocity=velocity, zmp=zmp)


class ServoFeedForward:
    """Actuator set points with velocity feed-forward for MuJoCo position servos.

    A position actuator exerts ``kp (u - q) - kv q'``; holding ``u = q_cmd`` makes the joint lag
    a moving command by ``(kv / kp) q'_cmd`` (12.5 ms on NAO's legs, 15 ms on JVRC-1's), which
    delays the CoM and shifts the measured ZMP by several millimetres at every weight transfer.
    ``u = q_cmd + (kv / kp) q'_cmd`` turns the servo into ``kp (q_cmd - q) + kv (q'_cmd - q')``.

    Args:
        model: the scene model (position actuators on hinge joints).
        velocity: apply the feed-forward (False: plain set points).
    """

    def __init__(self, model: mujoco.MjModel, *, velocity: bool = True) -> None:
        kp = model.actuator_gainprm[:, 0]
        kv = -model.actuator_biasprm[:, 2]
        if np.any(kp <= 0.0):
            raise ParameterError("every actuator must be a position servo with kp > 0")
        self.ratio = np.where(velocity, kv / kp, 0.0)
        self.dof = model.jnt_dofadr[model.actuator_trnid[:, 0]].copy()
        """Velocity index (nv) of each actuator's joint, shape (nu,)."""

    def targets(self, command: JointCommand) -> FloatArray:
        """Actuator set points (nu,) (rad) of ``command``."""
        return command.actuator_targets + self.ratio * command.qvel[self.dof]


def sag_offsets(
    sag: SagFeedForward, q: FloatArray, output: LocomotionOutput, state: RobotState
) -> FloatArray:
    """The sag feed-forward (nu,) (rad) of the commanded ``q`` with the weight shared as the
    generator's phase says: all on the support foot in single support, split by the planned
    ZMP's position between the feet in double support."""
    zmp = np.array(output.zmp_plan[0] if len(output.zmp_plan) else state.com[:2], dtype=float)
    support = output.phase.support
    if len(support) == 1:
        left = support[0].side is Side.LEFT
        return sag.offsets(q, zmp, 1.0 if left else 0.0, left, not left)
    feet = {f.side: f.position for f in support}
    axis = feet[Side.LEFT] - feet[Side.RIGHT]
    length2 = max(float(axis @ axis), 1e-12)
    share = float(np.clip(float((zmp - feet[Side.RIGHT]) @ axis) / length2, 0.0, 1.0))
    return sag.offsets(q, zmp, share, True, True)


def _apply_pushes(
    simulation: FullBodySimulation,
    pushes: Sequence[Push],
    t: float,
    dt: float,
    settings: LoopSettings,
) -> None:
    """Start on the simulator the pushes whose start time falls in ``[t, t + dt)``."""
    for p in pushes:
        if not t <= p.time < t + dt:
            continue
        rise = 0.0
        if p.force:
            force, duration, rise = np.array([*p.force, 0.0]), p.duration, p.rise_time
        else:
            duration = settings.impulse_duration
            force = np.array([*p.impulse, 0.0]) / duration
        simulation.push(force, duration, start=p.time, rise_time=rise)


class FullBodyExecutor:
    """The full-body side of the closed loop (module docstring, steps 1 and 3-5), inside
    :class:`~coexistence.plants.mujoco.framework_robot.FullBodyRobot`: it observes the LIP state a
    generator plans from and executes one :class:`LocomotionOutput` for one control period
    (task mapping with the CoM-offset estimate and capture-point feedback, IK, servo and sag
    feed-forward, physics, footstep-drift update). Mutable.

    Each period: :meth:`observe` once (the state at the start of the period, plan frame),
    then :meth:`execute` once.

    Args:
        simulation: the simulation, at the start of the first period.
        controller: the IK; its robot's control period is one :meth:`execute`.
        settings: default :func:`default_settings` of the robot.
        estimation: the sensors and odometry the controller reads its CoM, CoM velocity, ZMP
            and soles from (None: the simulator's ground truth).
    """

    def __init__(
        self,
        simulation: FullBodySimulation,
        controller: KinematicController,
        settings: LoopSettings | None = None,
        estimation: SensorEstimation | None = None,
    ) -> None:
        self.simulation = simulation
        self.controller = controller
        self.settings = settings or default_settings(controller.robot)
        self.dt = controller.robot.control_period
        s = self.settings
        self.mapper = TaskMapper(controller, s, eta=math.sqrt(GRAVITY / s.com_height))
        self._servo = ServoFeedForward(simulation.model, velocity=s.velocity_feedforward)
        self._sag = (
            SagFeedForward(simulation.model, controller.robot) if s.sag_feedforward else None
        )
        self.observer = LipObserver(s, com_height=s.com_height, dt=self.dt)
        tau = s.drift_time_constant
        self._drift = None if tau is None else FootDrift(time_constant=tau)
        self.q = simulation.data.qpos.copy()
        """The IK's configuration (nq,): the last command (the kinematic loop's state)."""
        self.estimation = estimation
        self.state = simulation.state()
        """The simulator's state at the start of the period (end of the last one)."""
        self.measured = self._measured(self.state)
        """What the controller reads of it: :attr:`state`, or with :attr:`estimation` its CoM,
        CoM velocity and ZMP estimated from the sensors."""
        self.drift = _ZERO3
        """The footstep-drift estimate (x m, y m, yaw rad), shape (3,) (zero without it)."""
        self.targets: FloatArray = simulation.data.ctrl.copy()
        """The last actuator set points (nu,) (rad)."""
        self._planned = shifted(self.measured, self.drift)
        self._zmp_velocity: FloatArray | None = None
        self._plan: LipState | None = None

    @property
    def has_drift(self) -> bool:
        """The footstep-drift compensation is on (``settings.drift_time_constant``)."""
        return self._drift is not None

    def observe(self) -> LipState:
        """The observed LIP state (m, m/s; frame of the plan) at the start of the period
        (:class:`LipObserver` of the measured state mapped by the inverse drift)."""
        self._planned = shifted(self.measured, self.drift)
        return self.observer.update(
            self._planned.lip_state(), self._zmp_velocity, planned=self._plan
        )

    def execute(
        self,
        t: float,
        output: LocomotionOutput,
        *,
        pushes: Sequence[Push] = (),
        head_target: FloatArray | None = None,
        hands: HandTargets | None = None,
        arm_posture: ArmPosture | None = None,
    ) -> tuple[WholeBodyReference, JointCommand, RobotState]:
        """Execute ``output`` over ``[t, t + dt]`` (``t`` on the generator's clock, s; the
        pushes on the simulator's); ``head_target`` (3,) (m, frame of the plan) overrides the
        gaze; ``hands`` (frame of the plan) are the hand-position targets (manipulation task
        generator). Returns the IK reference, the command and the state at the end of the
        period."""
        dt = self.dt
        sim = self.simulation
        self.mapper.update_offset(self._planned.com, self.q, dt, hold=self._disturbed(output))
        body = self.mapper.reference(
            t,
            dt,
            self._planned,
            output,
            head_target=head_target,
            hands=hands,
            arm_posture=arm_posture,
        )
        command = self.controller.step(self.q, body, dt)
        self.q = command.q
        self._zmp_velocity = np.asarray(output.zmp_velocity, dtype=float)
        self._plan = output.planned_state
        _apply_pushes(sim, pushes, sim.time, dt, self.settings)
        targets = self._servo.targets(command)
        if self._sag is not None:
            # the feet and the planned ZMP are in the frame of the plan: so is the CoM (a
            # standing output has no ZMP plan and falls back on it)
            targets = targets + sag_offsets(self._sag, command.q, output, self._planned)
        sim.step(targets)
        self.targets = targets
        after = sim.state()
        self.measured = self._measured(after, update=True)
        if self._drift is not None:
            soles = measured_soles(sim, after) if self.estimation is None else (
                self.estimation.soles()
            )  # fmt: skip
            self.drift = self._drift.update(soles, output, dt).copy()
        self.state = after
        return body, command, after

    def _disturbed(self, output: LocomotionOutput) -> bool:
        """The robot stands (``output`` has no swing foot and a phase without end) and its
        measured capture point (eq. 5.15, plan frame) is more than ``offset_hold_error`` (m)
        from the plan's: the CoM-offset estimate is held (``LoopSettings.offset_hold_error``)."""
        bound = self.settings.offset_hold_error
        plan = output.planned_state
        standing = output.swing is None and not math.isfinite(output.phase.end)
        if bound is None or plan is None or not standing:
            return False
        eta = self.mapper.eta
        measured = capture_point(self._planned.com[:2], self._planned.com_velocity[:2], eta)
        planned = capture_point(plan.com, plan.com_velocity, eta)
        return math.dist(measured, planned) > bound

    def _measured(self, truth: RobotState, *, update: bool = False) -> RobotState:
        """``truth`` with the CoM, CoM velocity and ZMP of the estimation (after one more
        sensor sample when ``update``); ``truth`` itself without estimation."""
        if self.estimation is None:
            return truth
        e = self.estimation.update() if update else self.estimation.estimate
        return dataclasses.replace(truth, com=e.com.copy(), com_velocity=e.com_velocity.copy(),
                                   zmp=e.zmp.copy())  # fmt: skip

    def hold(self, targets: FloatArray | None = None) -> RobotState:
        """One period of physics holding the last set points (a fallen robot) or ``targets``
        (nu,) (rad, e.g. the safe fall's, which become the last ones); returns the state at
        its end."""
        if targets is not None:
            self.targets = np.array(targets, dtype=float)
        self.simulation.step(self.targets)
        self.state = self.simulation.state()
        self.measured = self._measured(self.state, update=True)
        return self.state


def settle(
    simulation: FullBodySimulation, controller: KinematicController, *, duration: float = 0.5
) -> None:
    """Hold the standing reference of the current configuration for ``duration`` (s), so
    that the contact transient of the initial keyframe has died out before a gait starts."""
    require_positive("duration (s)", duration)
    reference = controller.standing_reference(simulation.data.qpos)
    q = simulation.data.qpos.copy()
    for _ in range(round(duration / controller.robot.control_period)):
        command = controller.step(q, reference, controller.robot.control_period)
        q = command.q
        simulation.step(command)
