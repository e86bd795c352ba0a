"""The MuJoCo full body as the robot of the framework loop (:class:`~coexistence.framework.loop.
Robot`, thesis Fig. 4.5: task generators -> kinematic control -> robot).

:class:`FullBodyRobot` executes any locomotion output for one control period through the
full-body closed loop's :class:`~coexistence.sim.mujoco.fullbody_loop.FullBodyExecutor`:

- standing (:class:`~coexistence.gait.planned_gait.StandingGenerator`) and the closed-form
  maneuvers (:class:`~coexistence.gait.planned_gait.PlannedGaitGenerator`): the CoM target is
  ``planned_state`` (the plan one period later) with the capture-point feedback on its
  velocity, the observer's ZMP is the planned one;
- the IS-MPC and the emergency stop (no ``planned_state``): the CoM target is ``com_plan[0]``,
  the observer's ZMP is integrated from the commanded ZMP velocity;
- always: support feet from ``output.phase``, swing foot on ``output.swing``, torso upright at
  the feet heading, head at :meth:`FullBodyRobot.set_head_target` (or looking ahead), the
  gravity-sag and servo-velocity feed-forward.

Gaze. The head's target point (frame of the plan; looking ahead: ``gaze_distance`` ahead of
the CoM at the feet heading) is low-pass filtered (:data:`GAZE_TIME_CONSTANT`): the head target
jumps whenever the behaviors change (the idle scan ends, tracking starts or stops), and a step of
the head's set point jerks the whole body (NAO: the CoM velocity by 0.1 m/s in one period when a
walk started with the head turning from the scan to ahead, beyond what the IS-MPC's initial
stance allows: QP infeasible, the robot fell).

Frames and clocks. The generators work in the *frame of the plan* (the footsteps they chain),
which the real soles leave by the footstep drift (``FullBodyExecutor.drift``): :meth:`measure`
returns the observed LIP state in that frame (what the generators must plan from),
:attr:`world_com` the measured CoM in the world (for perception against the people). The loop
clock ``t`` starts at 0 at the end of the standing settle (``time_offset`` of simulated time);
:meth:`apply` checks that it is called once per period, in order.

Fallback order of :meth:`apply`: fallen -> hold the last set points (the robot lies where it
fell; logged once); else place the people, execute the output.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.control import KinematicController
from coexistence.control.references import WholeBodyReference
from coexistence.errors import ParameterError, ScenarioError
from coexistence.gait.footsteps import Footstep
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import LocomotionOutput
from coexistence.robots import RobotConstants
from coexistence.robots.fullbody import FullBodyConstants, get_fullbody
from coexistence.safety import KinematicChain
from coexistence.sim.disturbances import Push
from coexistence.sim.mujoco.fullbody_loop import (
    FullBodyExecutor,
    LoopSettings,
    settle,
    to_world,
)
from coexistence.sim.mujoco.gaits import standing_feet
from coexistence.sim.mujoco.perception import UnexpectedContact
from coexistence.sim.mujoco.scene import build_scene
from coexistence.sim.mujoco.simulation import FullBodySimulation
from coexistence.sim.mujoco.state import FallReason, RobotState
from coexistence.sim.mujoco.world_scene import place_people, world_scene_spec
from coexistence.sim.scenario import Scenario
from coexistence.sim.world_spec import Crowd

FloatArray = NDArray[np.float64]
_log = logging.getLogger(__name__)

SETTLE_TIME = 0.5
"""Standing time (s) before loop time 0 (the keyframe's contact transient dies out)."""

GAZE_TIME_CONSTANT = 0.3
"""Time constant (s) of the gaze point's first-order filter (module docstring, "Gaze")."""


@dataclass(frozen=True)
class ContactReading:
    """The unexpected-contact input of the supervisor (f_uc, the chain touched) from the
    simulator's contacts now.

    Attributes:
        f_uc: some robot geom touches a person, an obstacle, or the floor with a non-foot body.
        chain: the kinematic chain of the first such contact (stop action A2), None if none.
        contacts: all of them (robot body, what it touches, point, upper body).
    """

    f_uc: bool
    chain: KinematicChain | None
    contacts: tuple[UnexpectedContact, ...]


def _chains(model: mujoco.MjModel, robot: FullBodyConstants) -> dict[int, KinematicChain]:
    """Robot body id -> the kinematic chain it belongs to: the bodies moved by each group of
    joints (legs, arms, head); the rest (root, waist, torso) is the torso."""
    groups = (
        (robot.leg_joints_left, KinematicChain.LEFT_LEG),
        (robot.leg_joints_right, KinematicChain.RIGHT_LEG),
        (robot.arm_joints_left, KinematicChain.LEFT_ARM),
        (robot.arm_joints_right, KinematicChain.RIGHT_ARM),
        (robot.head_joints, KinematicChain.HEAD),
    )
    out: dict[int, KinematicChain] = {}
    for joints, chain in groups:
        heads = {int(model.jnt_bodyid[model.joint(j).id]) for j in joints}
        for body in range(model.nbody):
            b = body
            while b > 0 and b not in heads:
                b = int(model.body_parentid[b])
            if b > 0:
                out.setdefault(body, chain)
    return out


class FullBodyRobot:
    """The MuJoCo full body commanded by the framework loop (module docstring). Mutable.

    Args:
        simulation: the simulation, standing (settled) at loop time 0.
        controller: the IK of the simulation's robot.
        settings: the loop's feedback settings (default: the robot's tuned ones).
        crowd: the scenario's people; their capsules follow ``crowd.positions(t)`` (the caller
            steps the crowd, as on the reduced model). None: no people.
        pushes: pushes in loop time (world xy), on the torso's CoM.
        time_offset: simulated time (s) at loop time 0 (default: the simulation's time now).
    """

    def __init__(
        self,
        simulation: FullBodySimulation,
        controller: KinematicController,
        *,
        settings: LoopSettings | None = None,
        crowd: Crowd | None = None,
        pushes: Sequence[Push] = (),
        time_offset: float | None = None,
    ) -> None:
        self.simulation = simulation
        self.controller = controller
        self.crowd = crowd
        self.time_offset = simulation.time if time_offset is None else time_offset
        self.pushes = tuple(dataclasses.replace(p, time=p.time + self.time_offset) for p in pushes)
        self.executor = FullBodyExecutor(simulation, controller, settings)
        self.dt = self.executor.dt
        self._chains = _chains(simulation.model, controller.robot)
        self._body_ids = {simulation.model.body(i).name: i for i in range(simulation.model.nbody)}
        self._head_target: FloatArray | None = None
        self._gaze: FloatArray | None = None
        self._gaze_site = simulation.model.site(controller.robot.gaze_site).id
        self._observed = self.executor.observe()
        self._fall_logged = False
        self.last_reference: WholeBodyReference | None = None
        """What the IK was last asked for (frame of the plan)."""
        self.last_output: LocomotionOutput | None = None
        if crowd is not None:
            place_people(simulation, crowd, self.time)

    # ----------------------------------------------------------------- Robot protocol
    def measure(self) -> LipState:
        """The observed LIP state (m, m/s; frame of the plan) at the start of the current
        period: what the generators plan from (idempotent within a period)."""
        return self._observed

    def apply(self, output: LocomotionOutput, t: float, dt: float) -> None:
        """Advance one control period from loop time ``t`` (s) with ``output``; ``dt`` must be
        the robot's control period and ``t`` the robot's loop time (one call per period)."""
        if abs(dt - self.dt) > 1e-9:
            raise ParameterError(f"dt must be the robot's control period {self.dt} s, got {dt} s")
        if abs(t - self.time) > 0.5 * self.dt:
            raise ParameterError(
                f"apply(t={t:.4f} s) out of step: the robot is at loop time {self.time:.4f} s "
                "(one apply per control period, in order)"
            )
        if self.crowd is not None:
            place_people(self.simulation, self.crowd, t)
        if self.fell:
            if not self._fall_logged:
                _log.warning("t = %.2f s: the robot fell (%s); holding", t, self.fall_reason)
                self._fall_logged = True
            self.executor.hold()
        else:
            head = self._filtered_gaze(output)
            body, _, _ = self.executor.execute(t, output, pushes=self.pushes, head_target=head)
            self.last_reference = body
            self.last_output = output
        self._observed = self.executor.observe()

    def _filtered_gaze(self, output: LocomotionOutput) -> FloatArray:
        """The gaze point (3,) (m, frame of the plan) for this period: the head target or the
        point ahead, through the first-order filter of :data:`GAZE_TIME_CONSTANT`."""
        if self._head_target is not None:
            goal = self._head_target.copy()
            goal[:2] = _to_plan(self.executor.drift, goal[:2])
        else:
            feet = output.phase.support
            heading = math.atan2(sum(math.sin(f.yaw) for f in feet),
                                 sum(math.cos(f.yaw) for f in feet))  # fmt: skip
            ahead = self.executor.settings.gaze_distance
            com = self._observed.com
            goal = np.array([
                com[0] + ahead * math.cos(heading),
                com[1] + ahead * math.sin(heading),
                float(self.simulation.data.site_xpos[self._gaze_site, 2]),
            ])  # fmt: skip
        if self._gaze is None:
            self._gaze = goal
        else:
            self._gaze += (1.0 - math.exp(-self.dt / GAZE_TIME_CONSTANT)) * (goal - self._gaze)
        return self._gaze.copy()

    # ----------------------------------------------------------------- the loop's extras
    def set_head_target(self, point: ArrayLike | None) -> None:
        """Look at ``point`` (3,) (m, world) from the next period on; None: look ahead."""
        if point is None:
            self._head_target = None
            return
        p = np.array(point, dtype=float)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ParameterError(f"head target must be a finite (3,) point, got {p!r}")
        self._head_target = p

    @property
    def head_target(self) -> FloatArray | None:
        """The current head target (3,) (m, world), None when looking ahead."""
        return None if self._head_target is None else self._head_target.copy()

    @property
    def time(self) -> float:
        """Loop time (s): simulated time minus :attr:`time_offset`."""
        return self.simulation.time - self.time_offset

    @property
    def state(self) -> RobotState:
        """The measured robot state now (world)."""
        return self.executor.state

    @property
    def world_com(self) -> FloatArray:
        """Measured CoM (3,) (m, world), e.g. for the perception of people."""
        return self.executor.state.com.copy()

    @property
    def drift(self) -> FloatArray:
        """Footstep drift (x m, y m, yaw rad), (3,): world = R(yaw) plan + (x, y)."""
        return self.executor.drift.copy()

    def to_world(self, xy: ArrayLike) -> FloatArray:
        """A point (2,) (m) of the frame of the plan in the world."""
        return to_world(self.executor.drift, np.asarray(xy, dtype=float))

    def to_plan(self, xy: tuple[float, float]) -> tuple[float, float]:
        """A world point (x, y) (m) in the frame of the plan (under the drift now)."""
        p = _to_plan(self.executor.drift, np.asarray(xy, dtype=float))
        return float(p[0]), float(p[1])

    @property
    def fell(self) -> bool:
        """The robot has fallen (latched)."""
        return self.executor.state.fell

    @property
    def fall_reason(self) -> FallReason | None:
        return self.executor.state.fall_reason

    def contact(self) -> ContactReading:
        """The unexpected contacts now (:meth:`FullBodySimulation.unexpected_contacts`)."""
        contacts = tuple(self.simulation.unexpected_contacts())
        chain = None
        if contacts:
            body = self._body_ids.get(contacts[0].robot_body, 0)
            chain = self._chains.get(body, KinematicChain.TORSO)
        return ContactReading(bool(contacts), chain, contacts)

    def standing_feet(self) -> tuple[Footstep, Footstep]:
        """(left, right) measured soles now, in the frame of the plan (the feet a loop starts
        standing on)."""
        drift = self.executor.drift
        out = []
        for f in standing_feet(self.simulation):
            xy = _to_plan(drift, f.position)
            out.append(Footstep(float(xy[0]), float(xy[1]), f.yaw - float(drift[2]), f.side))
        return out[0], out[1]


def _to_plan(drift: FloatArray, xy: FloatArray) -> FloatArray:
    """World point (2,) (m) in the frame of the plan under ``drift`` (x, y, yaw)."""
    c, s = math.cos(float(drift[2])), math.sin(float(drift[2]))
    d = np.asarray(xy, dtype=float) - drift[:2]
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


def build_framework_robot(
    scenario: Scenario,
    robot: RobotConstants,
    *,
    crowd: Crowd | None = None,
    settings: LoopSettings | None = None,
    settle_time: float = SETTLE_TIME,
) -> FullBodyRobot:
    """The full body of ``robot`` in the scene of ``scenario`` (its ``[[humans]]`` and
    ``[[obstacles]]``, :func:`~coexistence.sim.mujoco.world_scene.world_scene_spec`), settled
    standing for ``settle_time`` (s), at loop time 0; the people follow ``crowd`` (default: a
    :class:`Crowd` of the scenario's humans, :attr:`FullBodyRobot.crowd`), the scenario's
    pushes act in loop time."""
    body = get_fullbody(robot.name)
    period = scenario.scenario.control_period
    if abs(period - body.control_period) > 1e-12:
        raise ScenarioError(
            scenario.source, "scenario.control_period",
            f"the full body runs at {body.control_period} s, got {period} s",
        )  # fmt: skip
    scene = build_scene(body, world_scene_spec(scenario.humans, scenario.obstacles))
    simulation = FullBodySimulation(scene)
    controller = KinematicController(body, scene.model)
    crowd = crowd if crowd is not None else Crowd(scenario.humans)
    place_people(simulation, crowd, 0.0)
    settle(simulation, controller, duration=settle_time)
    return FullBodyRobot(
        simulation, controller, settings=settings, crowd=crowd, pushes=scenario.pushes
    )
