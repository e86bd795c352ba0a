"""The mutable side of a full-body run: MuJoCo data over a static :class:`FullBodyScene`.

One :meth:`FullBodySimulation.step` is one control period (``robot.control_period``, 10 ms):
the physics advances ``control_substeps`` steps of ``model.opt.timestep`` (1 ms) while the
position servos' set points move linearly from the last command to the new one (a set point
held for the whole period would step every 10 ms and kick the servos: +-50 N m on NAO's knee,
whose motor stalls at 7.8 N m); pushes are applied in between. The motors' torque-speed
envelope (:mod:`coexistence.plants.mujoco.actuators`) limits every actuator at every physics
step, and :attr:`FullBodySimulation.load` records the torques and speeds they reach.
"""

from __future__ import annotations

import copy
from collections.abc import Iterable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

import coexistence.plants.mujoco.perception as perception
import coexistence.plants.mujoco.state as state
from coexistence.control.references import JointCommand
from coexistence.errors import ParameterError, require_finite, require_positive
from coexistence.plants.disturbances import ramp
from coexistence.plants.mujoco.actuators import ActuatorLimits, ActuatorLoad, MotorEnvelope
from coexistence.plants.mujoco.scene import FullBodyScene

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Push:
    """A force (3,) (N, world) applied at the torso's CoM from ``start`` to ``end`` (s),
    ramped in linearly over ``rise_time`` (s)."""

    force: FloatArray
    start: float
    end: float
    rise_time: float = 0.0


class _RampTable(dict[int, FloatArray]):
    """``table[n]``: the interpolation fractions (k / n for k = 1..n) as an (n, 1) column."""

    def __missing__(self, n: int) -> FloatArray:
        column = (np.arange(1, n + 1, dtype=float) / n)[:, None]
        self[n] = column
        return column


class FullBodySimulation:
    """MuJoCo data of one scene; starts standing in the robot's ``stand`` keyframe.

    Args:
        scene: the static scene.
        actuator_limits: apply the motors' torque-speed envelope (False: unlimited servos,
            the model's ``forcerange`` switched off; for comparisons only).
        interpolate: move the set points linearly over the period (False: hold each command
            for the whole period).
    """

    def __init__(
        self, scene: FullBodyScene, *, actuator_limits: bool = True, interpolate: bool = True
    ) -> None:
        self.scene = scene
        # the simulation's own copy: the actuator gains change at run time (stop action A2, the
        # safe fall's compliance), the scene's model stays static
        self.model = copy.deepcopy(scene.model)
        self.data = mujoco.MjData(self.model)
        self.limits = ActuatorLimits.of(self.model)
        """The motors' limits (None: the model has none)."""
        self._envelope = None
        if self.limits is not None and actuator_limits:
            self._envelope = MotorEnvelope(self.model, self.limits)
        elif not actuator_limits:
            self.model.actuator_forcelimited[:] = 0
        self.load = None if self.limits is None else ActuatorLoad(self.limits)
        """Peak and rms torques and speeds of every physics step since the last reset."""
        self._interpolate = interpolate
        self._kp = self.model.actuator_gainprm[:, 0].copy()
        self._kv = -self.model.actuator_biasprm[:, 2].copy()
        self._weight = float(
            self.model.body_subtreemass[scene.root_body] * -self.model.opt.gravity[2]
        )
        self._push: Push | None = None
        self._push_applied = True  # xfrc_applied may hold a force (cleared at the next step)
        self._fall_reason: state.FallReason | None = None
        self._contacts: list[state.FloorContact] | None = None
        self._unexpected: tuple[perception.UnexpectedContact, ...] | None = None
        self._ramp = _RampTable()
        self.reset()

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return float(self.data.time)

    @property
    def weight(self) -> float:
        """The robot's weight (N)."""
        return self._weight

    def reset(self, qpos: np.ndarray | None = None) -> None:
        """Back to ``qpos`` (nq,) (default: standing), at rest, time 0, people at their start."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = self.scene.stand_qpos if qpos is None else qpos
        self.data.ctrl[:] = self.data.qpos[self.model.jnt_qposadr[self.model.actuator_trnid[:, 0]]]
        for p in self.scene.spec.people:
            mocap = self.model.body_mocapid[self.scene.person_bodies[p.name]]
            self.data.mocap_pos[mocap] = [*p.position, 0.0]
        self._push = None
        self._push_applied = True
        self._fall_reason = None
        self._contacts = None
        self._unexpected = None
        self.set_stiffness(None, 1.0)
        if self.load is not None:
            self.load.reset()
        mujoco.mj_forward(self.model, self.data)

    def floor_contacts(self) -> list[state.FloorContact]:
        """The robot-floor contacts now (:func:`state.robot_floor_contacts`), computed once
        per :meth:`step` (or :meth:`reset`) and shared by the fall check and :meth:`state`; do
        not modify them."""
        if self._contacts is None:
            self._contacts = state.robot_floor_contacts(self.scene, self.data)
        return self._contacts

    def step(self, command: JointCommand | np.ndarray) -> None:
        """Move the set points from the last ones to ``command`` (or actuator targets (nu,),
        rad) over one control period (module docstring)."""
        targets = command.actuator_targets if isinstance(command, JointCommand) else command
        m, d = self.model, self.data
        n = self.scene.control_substeps
        end = np.asarray(targets, dtype=float)
        if self._interpolate:
            start = d.ctrl.copy()
            ramp_ = start + self._ramp[n] * (end - start)  # (n, nu): set point of each step
        else:
            ramp_ = np.broadcast_to(end, (n, end.shape[0]))
        envelope, load = self._envelope, self.load
        step = mujoco.mj_step
        ctrl = d.ctrl
        for k in range(n):
            ctrl[:] = ramp_[k]
            if self._push is not None or self._push_applied:
                self._apply_push()
            if envelope is not None:
                envelope.apply(d)
            step(m, d)
            if load is not None:
                load.add(m, d)
        self._contacts = None
        self._unexpected = None
        if self._fall_reason is None:
            self._fall_reason = state.detect_fall(self.scene, self.data, self.floor_contacts())

    def push(
        self, force: np.ndarray, duration: float, *, start: float | None = None,
        rise_time: float = 0.0,
    ) -> None:  # fmt: skip
        """Apply ``force`` (3,) (N, world) at the torso's CoM for ``duration`` (s) from
        ``start`` (s, default: now), reached linearly over ``rise_time`` (s)."""
        force = np.asarray(force, dtype=float)
        if force.shape != (3,):
            raise ParameterError(f"push force must have shape (3,), got {force.shape}")
        require_finite("push force (N)", force)
        require_positive("push duration (s)", duration)
        t0 = self.time if start is None else start
        self._push = Push(force, t0, t0 + duration, rise_time)

    def _apply_push(self) -> None:
        push = self._push
        if push is not None and push.start <= self.data.time < push.end:
            xfrc = self.data.xfrc_applied[self.scene.torso_body]
            xfrc[:3] = ramp(self.data.time - push.start, push.rise_time) * push.force
            self._push_applied = True
        elif self._push_applied:  # clear the force once, not at every step
            self.data.xfrc_applied[self.scene.torso_body, :3] = 0.0
            self._push_applied = False

    def actuators_of(self, joints: Iterable[str], *, strict: bool = True) -> NDArray[np.int64]:
        """Ids of the actuators driving ``joints`` (MuJoCo joint names), in that order;
        ``strict = False`` skips the joints without an actuator (e.g. NAO's coupled
        RHipYawPitch) instead of raising."""
        by_joint = {int(j): a for a, j in enumerate(self.model.actuator_trnid[:, 0])}
        out = []
        for name in joints:
            joint = self.model.joint(name).id
            if joint not in by_joint:
                if not strict:
                    continue
                raise ParameterError(f"joint {name!r} has no actuator")
            out.append(by_joint[joint])
        return np.array(out, dtype=np.int64)

    def set_stiffness(self, actuators: Iterable[int] | None, scale: float) -> None:
        """Scale the position servos' stiffness kp and damping kv of ``actuators`` (ids; None:
        all) to ``scale`` (0 < scale <= 1) times their nominal values (the model's), from the
        next physics step on; ``scale = 1`` restores them. Both gains scale together, so the
        servo's time constant kv / kp (and the velocity feed-forward) is unchanged."""
        if not 0.0 < scale <= 1.0:
            raise ParameterError(f"stiffness scale must be in (0, 1], got {scale!r}")
        ids = (
            np.arange(self.model.nu)
            if actuators is None
            else np.asarray(list(actuators), dtype=np.int64)
        )
        if ids.size and (ids.min() < 0 or ids.max() >= self.model.nu):
            raise ParameterError(f"actuator ids must be in [0, {self.model.nu}), got {ids}")
        self.model.actuator_gainprm[ids, 0] = scale * self._kp[ids]
        self.model.actuator_biasprm[ids, 1] = -scale * self._kp[ids]
        self.model.actuator_biasprm[ids, 2] = -scale * self._kv[ids]

    def stiffness(self) -> FloatArray:
        """The current stiffness scale of every actuator (nu,) (1 = nominal)."""
        return self.model.actuator_gainprm[:, 0] / self._kp

    def set_person_position(self, name: str, position: np.ndarray) -> None:
        """Move person ``name`` kinematically to (x, y) (m, world)."""
        if name not in self.scene.person_bodies:
            from coexistence.errors import UnknownChoiceError

            raise UnknownChoiceError("person", name, self.scene.person_bodies)
        mocap = self.model.body_mocapid[self.scene.person_bodies[name]]
        self.data.mocap_pos[mocap, :2] = position

    def state(self) -> state.RobotState:
        """The measured robot state now (calls ``mj_subtreeVel`` for the CoM velocity)."""
        m, d, sc = self.model, self.data, self.scene
        mujoco.mj_subtreeVel(m, d)
        contacts = self.floor_contacts()
        return state.RobotState(
            time=self.time,
            com=d.subtree_com[sc.root_body].copy(),
            com_velocity=d.subtree_linvel[sc.root_body].copy(),
            zmp=state.measure_zmp(contacts),
            feet=state.foot_contact(sc, contacts, self._weight),
            root_position=d.xpos[sc.root_body].copy(),
            torso_tilt=state.torso_tilt(sc, d),
            fell=self._fall_reason is not None,
            fall_reason=self._fall_reason,
            qpos=d.qpos.copy(),
            qvel=d.qvel.copy(),
        )

    def distances(self) -> dict[str, float]:
        """Robot-to-object distances (m), see :func:`perception.distances`."""
        return perception.distances(self.scene, self.data)

    def unexpected_contacts(self) -> tuple[perception.UnexpectedContact, ...]:
        """Current unexpected contacts, see :func:`perception.unexpected_contacts` (computed
        once per :meth:`step` or :meth:`reset`)."""
        if self._unexpected is None:
            self._unexpected = tuple(perception.unexpected_contacts(self.scene, self.data))
        return self._unexpected
