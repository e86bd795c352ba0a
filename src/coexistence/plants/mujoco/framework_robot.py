"""The MuJoCo full body as the robot of the framework loop (:class:`~coexistence.framework.loop.
Robot`, thesis Fig. 4.5: task generators -> kinematic control -> robot).

:class:`FullBodyRobot` executes any locomotion output for one control period through the
full-body closed loop's :class:`~coexistence.plants.mujoco.fullbody_loop.FullBodyExecutor`:

- standing (:class:`~coexistence.gait.planned_gait.StandingGenerator`) and the closed-form
  maneuvers (:class:`~coexistence.gait.planned_gait.PlannedGaitGenerator`): the CoM target is
  ``planned_state`` (the plan one period later) with the capture-point feedback on its
  velocity, the observer's ZMP is the planned one;
- the IS-MPC and the emergency stop (no ``planned_state``): the CoM target is ``com_plan[0]``,
  the observer's ZMP is integrated from the commanded ZMP velocity;
- always: support feet from ``output.phase``, swing foot on ``output.swing``, torso upright at
  the feet heading, head at :meth:`FullBodyRobot.set_head_target` (or looking ahead), the
  gravity-sag and servo-velocity feed-forward.

Gaze. The head looks at the head target (or ahead: ``gaze_distance`` ahead of the CoM at the
feet heading) through :class:`~coexistence.control.gaze.GazeFilter` (first-order filter, the
neck's yaw range from the model's joint range).

Frames and clocks. The generators work in the *frame of the plan* (the footsteps they chain),
which the real soles leave by the footstep drift (``FullBodyExecutor.drift``): :meth:`measure`
returns the observed LIP state in that frame (what the generators must plan from),
:attr:`world_com` the measured CoM in the world (for perception against the people). The loop
clock ``t`` starts at 0 at the end of the standing settle (``time_offset`` of simulated time);
:meth:`apply` checks that it is called once per period, in order.

Chapter 6 (:class:`~coexistence.framework.body.BodyCommand` of the period, from
:meth:`command_body`): the hand targets go to the IK's hand tasks; stop action A1 folds the arms
(``FullBodyConstants.folded_arms_*`` through the arm posture task), A2 scales the stiffness of
the touched chain's servos to ``a2_stiffness`` while the rest holds its pose (restored when the
stop ends); the safe-fall plan hands the body to the :class:`FallController`. Sensing: the head
camera (:class:`~coexistence.plants.mujoco.head_camera.HeadCamera`, rendered at its rate) with
the unexpected objects as detection candidates, the balance sample of r_fall
(:func:`~coexistence.plants.mujoco.balance.balance_sample`: the hand contacts in place count as
extra support) and the arms (shoulders, hands, hand contact forces).

Fallback order of :meth:`apply`: safe fall -> the fall controller's set points (also after the
fall is detected, until the end of the run); fallen -> hold the last set points (the robot lies
where it fell; logged once); else place the people, execute the output with the body command.
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.control import KinematicController
from coexistence.control.gait_phase import FootForces
from coexistence.control.gaze import GazeFilter, GazeParameters, point_ahead
from coexistence.control.loop_settings import LoopSettings
from coexistence.control.references import (
    ArmPosture,
    HandTarget,
    HandTargets,
    WholeBodyReference,
)
from coexistence.control.stop_actions import (
    A2_STIFFNESS,
    ArmFold,
    check_a2_stiffness,
    compliant_chains,
)
from coexistence.errors import ParameterError
from coexistence.framework.body import NO_COMMAND, ArmSensing, BodyCommand, Hand
from coexistence.gait.footsteps import Footstep
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import LocomotionOutput
from coexistence.perception.fall_risk import BalanceSample
from coexistence.plants.disturbances import Push
from coexistence.plants.mujoco.balance import balance_sample, next_touchdown
from coexistence.plants.mujoco.fall_controller import FallController
from coexistence.plants.mujoco.fullbody_loop import FullBodyExecutor
from coexistence.plants.mujoco.gaits import standing_feet
from coexistence.plants.mujoco.hand_contact import hand_contact_force
from coexistence.plants.mujoco.head_camera import CameraFrame, HeadCamera, ImageDetection
from coexistence.plants.mujoco.perception import UnexpectedContact
from coexistence.plants.mujoco.person_bodies import (
    People,
    PersonBodies,
    PersonDynamics,
    place_people,
)
from coexistence.plants.mujoco.sensors import SensorEstimation
from coexistence.plants.mujoco.simulation import FullBodySimulation
from coexistence.plants.mujoco.state import FallReason, RobotState
from coexistence.robots import get_robot
from coexistence.robots.fullbody import FullBodyConstants
from coexistence.safety import KinematicChain, StopAction
from coexistence.world.frames import PlanFrame, mean_angle

FloatArray = NDArray[np.float64]
_log = logging.getLogger(__name__)

SETTLE_TIME = 0.5
"""Standing time (s) before loop time 0 (the keyframe's contact transient dies out)."""

CONTACT_DCM_GAIN = 0.25
"""Capture-point feedback gain with hand tasks: with the default 0.5 a hand pressing on a
table makes the loop oscillate at the control period (NAO: the force alternates 1.8 / 3.6 N;
tests/manipulation/test_nao_table.py pins it)."""

REACH_MARGIN = 0.9
"""The usable reach is this fraction of the straight arm's (the hand cannot get there bent)."""

FOREARM_JOINT = 3
"""Index in the arm joints of the joint moving the forearm: the hand's contact forces are read
on that body's subtree (forearm, wrist and hand)."""

HAND_CONTACT_FORCE = 1.0
"""A hand contact counts as extra support in the balance sample above this force (N)."""


@dataclass(frozen=True)
class CameraSettings:
    """The head camera: image ``width`` x ``height`` (px) rendered every 1 / ``rate`` s (Hz),
    detections of at least ``min_pixels`` px."""

    width: int = 160
    height: int = 120
    rate: float = 15.0
    min_pixels: int = 10


@dataclass(frozen=True)
class HeadCameraView:
    """The head camera's latest image as the head task generator reads it
    (:class:`~coexistence.framework.body.CameraView`): time (s, loop time), the detections of
    unexpected objects (closest first), the camera pose (world), the image size and focal
    length (px) and the frame itself (for the video inset)."""

    time: float
    detections: tuple[ImageDetection, ...]
    position: FloatArray
    rotation: FloatArray
    width: int
    height: int
    focal: float
    frame: CameraFrame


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
        crowd: the scenario's people; their capsules follow ``crowd.positions(t)`` and push
            the robot as bodies of bounded force once they touch it (the caller steps the
            crowd, as on the reduced model; :mod:`~coexistence.plants.mujoco.person_bodies`).
            None: no people.
        person_dynamics: each person's body by name (default
            :class:`~coexistence.plants.mujoco.person_bodies.PersonDynamics`).
        pushes: pushes in loop time (world xy), on the torso's CoM.
        time_offset: simulated time (s) at loop time 0 (default: the simulation's time now).
        camera: the head camera (None: no camera, no image-based tracking).
        candidates: the geoms the camera reports (geom id -> name): the unexpected objects.
        surfaces: geom names of the known contact surfaces (an arm touching one is expected).
        a2_stiffness: the servo stiffness of a chain made compliant by stop action A2.
        a1_fold_arms: stop action A1 folds the arms (False: it holds the pose).
        estimation: the sensors and odometry :meth:`measure` and the footstep drift read
            (None: the simulator's ground truth).
    """

    def __init__(
        self,
        simulation: FullBodySimulation,
        controller: KinematicController,
        *,
        settings: LoopSettings | None = None,
        crowd: People | None = None,
        pushes: Sequence[Push] = (),
        time_offset: float | None = None,
        camera: CameraSettings | None = None,
        candidates: Mapping[int, str] | None = None,
        surfaces: frozenset[str] = frozenset(),
        a2_stiffness: float = A2_STIFFNESS,
        a1_fold_arms: bool = True,
        estimation: SensorEstimation | None = None,
        person_dynamics: Mapping[str, PersonDynamics] | None = None,
    ) -> None:
        check_a2_stiffness(a2_stiffness)
        self.simulation = simulation
        self.controller = controller
        self.crowd = crowd
        self.people = PersonBodies(simulation, person_dynamics)
        """The people's capsules (kinematic until they touch the robot)."""
        self.time_offset = simulation.time if time_offset is None else time_offset
        self.pushes = tuple(dataclasses.replace(p, time=p.time + self.time_offset) for p in pushes)
        self.executor = FullBodyExecutor(simulation, controller, settings, estimation)
        self.dt = self.executor.dt
        self._chains = _chains(simulation.model, controller.robot)
        self._body_ids = {simulation.model.body(i).name: i for i in range(simulation.model.nbody)}
        self._head_target: FloatArray | None = None
        self._gaze_site = simulation.model.site(controller.robot.gaze_site).id
        yaw = simulation.model.joint(controller.robot.head_joints[0]).range
        # the neck's yaw range (rad, +-) about the torso (the first head joint is the yaw),
        # within the robot's gaze limit
        neck = float(min(abs(yaw[0]), abs(yaw[1])))
        limit = min(controller.robot.gaze_yaw_max or neck - 0.1, neck - 0.1)
        self._gaze = GazeFilter(GazeParameters(neck_yaw=neck, neck_margin=neck - limit))
        self._frame: tuple[FloatArray, PlanFrame] | None = None
        """(the executor's drift array, the frame of the plan built from it)"""
        self._observed = self.executor.observe()
        self._fall_logged = False
        self.last_reference: WholeBodyReference | None = None
        """What the IK was last asked for (frame of the plan)."""
        self.last_output: LocomotionOutput | None = None
        robot = controller.robot
        self._foot = get_robot(robot.name).foot
        self._camera_settings = camera
        self._camera = (
            HeadCamera(simulation, robot.head_camera, width=camera.width,
                       height=camera.height, min_pixels=camera.min_pixels)
            if camera is not None else None
        )  # fmt: skip
        self._candidates = dict(candidates or {})
        self._surfaces = surfaces
        self.camera_view_now: HeadCameraView | None = None
        """The head camera's latest view (None before the first image or without camera)."""
        self._body = NO_COMMAND
        self.a2_stiffness = a2_stiffness
        self._compliant: frozenset[KinematicChain] = frozenset()
        self._chain_actuators = {
            chain: simulation.actuators_of(joints, strict=False)
            for chain, joints in chain_joints(robot)
        }
        m, rest = simulation.model, controller.rest_q
        nominal = ArmPosture(
            np.array([rest[m.jnt_qposadr[m.joint(j).id]] for j in robot.arm_joints_left]),
            np.array([rest[m.jnt_qposadr[m.joint(j).id]] for j in robot.arm_joints_right]),
        )
        folds = a1_fold_arms and robot.folded_arms_left and robot.folded_arms_right
        self._fold = (
            ArmFold(nominal, ArmPosture(np.array(robot.folded_arms_left),
                                        np.array(robot.folded_arms_right)))
            if folds
            else None
        )  # fmt: skip
        model = simulation.model
        self._hand_sites = {
            Hand.LEFT: model.site(robot.left_hand_site).id,
            Hand.RIGHT: model.site(robot.right_hand_site).id,
        }
        self._shoulders = {
            Hand.LEFT: int(model.jnt_bodyid[model.joint(robot.arm_joints_left[0]).id]),
            Hand.RIGHT: int(model.jnt_bodyid[model.joint(robot.arm_joints_right[0]).id]),
        }
        self.reach = REACH_MARGIN * _arm_reach(model, robot)
        """The arm's usable reach (m): :data:`REACH_MARGIN` of the shoulder-to-hand-site
        distance with the arm straight."""
        self._forearms = {
            Hand.LEFT: model.body(int(model.jnt_bodyid[model.joint(
                robot.arm_joints_left[FOREARM_JOINT]).id])).name,
            Hand.RIGHT: model.body(int(model.jnt_bodyid[model.joint(
                robot.arm_joints_right[FOREARM_JOINT]).id])).name,
        }  # fmt: skip
        self._fall: FallController | None = None
        self._arms: ArmSensing | None = None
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
            self.people.place(self.crowd, t, dt)
        command = self._body
        if command.safe_fall is not None or self._fall is not None:
            # once it has taken over, the fall controller keeps the body (getting up again
            # is not part of the behavior)
            if self._fall is None:
                assert command.safe_fall is not None
                self._fall = FallController(self.simulation, self.controller.robot)
                self._fall.start(command.safe_fall, self.executor.targets)
            self.executor.hold(self._fall.step())
        elif self.fell:
            if not self._fall_logged:
                _log.warning("t = %.2f s: the robot fell (%s); holding", t, self.fall_reason)
                self._fall_logged = True
            self.executor.hold()
        else:
            self._set_compliance(command)
            head = self._filtered_gaze(output)
            body, _, _ = self.executor.execute(
                t, output, pushes=self.pushes, head_target=head, hands=self._hand_targets(),
                arm_posture=self._arm_posture(t, command),
            )  # fmt: skip
            self.last_reference = body
            self.last_output = output
        self._observed = self.executor.observe()
        self._arms = None  # the next period senses them again

    # ----------------------------------------------------------------- chapter 6
    def command_body(self, command: BodyCommand) -> None:
        """The non-locomotion commands for the next :meth:`apply` (module docstring)."""
        self._body = command

    def _arm_posture(self, t: float, command: BodyCommand) -> ArmPosture | None:
        """Stop action A1: the folding arms (:class:`~coexistence.control.stop_actions.ArmFold`);
        None otherwise (the nominal posture)."""
        return None if self._fold is None else self._fold.target(t, command.stop_action)

    def _hand_targets(self) -> HandTargets | None:
        """The hand commands (world) as IK hand targets in the frame of the plan."""
        if not self._body.hands:
            return None
        frame = self.plan_frame
        targets: dict[Hand, HandTarget] = {}
        for hand in self._body.hands:
            p = hand.position.copy()
            p[:2] = frame.to_plan(p[:2])
            targets[hand.hand] = HandTarget(p)
        return HandTargets(left=targets.get(Hand.LEFT), right=targets.get(Hand.RIGHT))

    def _set_compliance(self, command: BodyCommand) -> None:
        """Stop action A2: the touched chains compliant while it lasts
        (:func:`~coexistence.control.stop_actions.compliant_chains`), restored after."""
        touched = (
            (self._chain_of(c) for c in self.contact().contacts)
            if command.stop_action is StopAction.A2
            else ()
        )
        chains = frozenset(
            c  # a chain without actuators (NAO's torso: no waist joint) cannot yield
            for c in compliant_chains(
                command.stop_action, command.compliant_chain, touched, self._compliant
            )
            if len(self._chain_actuators[c])
        )
        if chains == self._compliant:
            return
        for chain in sorted(self._compliant - chains, key=lambda c: c.value):
            self.simulation.set_stiffness(self._chain_actuators[chain], 1.0)
            _log.info("t = %.2f s: %s stiffness restored", self.time, chain.value)
        for chain in sorted(chains - self._compliant, key=lambda c: c.value):
            self.simulation.set_stiffness(self._chain_actuators[chain], self.a2_stiffness)
            _log.warning("t = %.2f s: stop A2, %s compliant (stiffness x %.2f)", self.time,
                         chain.value, self.a2_stiffness)  # fmt: skip
        self._compliant = chains

    @property
    def compliant_chains(self) -> frozenset[KinematicChain]:
        """The chains made compliant by stop action A2 now (empty: all stiff)."""
        return self._compliant

    @property
    def fall_controller(self) -> FallController | None:
        """The safe-fall controller once it took over (None before)."""
        return self._fall

    def camera_view(self, t: float) -> HeadCameraView | None:
        """The head camera's latest view at loop time ``t`` (s): a new image every
        1 / rate s, the last one in between; None without a camera."""
        camera, settings = self._camera, self._camera_settings
        if camera is None or settings is None:
            return None
        last = self.camera_view_now
        if last is not None and t < last.time + 1.0 / settings.rate - 1e-9:
            return last
        frame = camera.render()
        view = HeadCameraView(
            time=t,
            detections=camera.detect(frame, self._candidates),
            position=frame.position,
            rotation=frame.rotation,
            width=frame.intrinsics.width,
            height=frame.intrinsics.height,
            focal=frame.intrinsics.focal,
            frame=frame,
        )
        self.camera_view_now = view
        return view

    def arms(self) -> ArmSensing:
        """Shoulders and hands now (m, world) and the hands' contact forces (N); sensed once
        per period (the loop, the balance sample and the recorder all read it)."""
        if self._arms is None:
            self._arms = self._sense_arms()
        return self._arms

    def _sense_arms(self) -> ArmSensing:
        data = self.simulation.data
        contacts = {
            hand: hand_contact_force(self.simulation, body) for hand, body in self._forearms.items()
        }
        force = {hand: c.normal_force for hand, c in contacts.items()}
        return ArmSensing(
            load={hand: c.force.copy() for hand, c in contacts.items()},
            shoulder={h: data.xpos[b].copy() for h, b in self._shoulders.items()},
            hand={h: data.site_xpos[s].copy() for h, s in self._hand_sites.items()},
            force=force,
            reach=self.reach,
            contact_offset=self.controller.robot.hand_contact_offset,
        )

    def balance(self) -> BalanceSample:
        """The balance sample of r_fall now (world): measured state, soles in contact, the
        swing foot's planned touch-down, the hand contacts in place (above
        :data:`HAND_CONTACT_FORCE`)."""
        output = self.last_output
        state = self.executor.state
        touchdown = (
            next_touchdown(output, state.feet, self.executor.drift) if output is not None else None
        )
        arms = self.arms()
        extra = [arms.hand[h][:2] for h in Hand if arms.force[h] >= HAND_CONTACT_FORCE]
        return balance_sample(
            state, self.simulation.scene, self._foot,
            next_touchdown=touchdown, extra_contacts=np.array(extra).reshape(-1, 2),
        )  # fmt: skip

    def close(self) -> None:
        """Free the head camera's GL context."""
        if self._camera is not None:
            self._camera.close()

    def _filtered_gaze(self, output: LocomotionOutput) -> FloatArray:
        """The gaze point (3,) (m, frame of the plan) for this period
        (:class:`~coexistence.control.gaze.GazeFilter`): the head target, or the point ahead."""
        heading = mean_angle([f.yaw for f in output.phase.support])
        head = self.simulation.data.site_xpos[self._gaze_site]
        ahead = point_ahead(self._observed.com, heading, self.executor.settings.gaze_distance,
                            float(head[2]))  # fmt: skip
        frame = self.plan_frame
        target = None
        if self._head_target is not None:
            target = self._head_target.copy()
            target[:2] = frame.to_plan(target[:2])
        return self._gaze.step(self.dt, ahead, target, frame.to_plan(head[:2]), heading)

    # ----------------------------------------------------------------- the loop's extras
    def set_head_target(self, point: ArrayLike | None) -> None:
        """Look at ``point`` (3,) (m, world) from the next period on; None: look ahead."""
        if point is None:
            self._head_target = None
            return
        p = np.array(point, dtype=float)
        if p.shape != (3,) or not np.isfinite(p).all():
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

    @property
    def plan_frame(self) -> PlanFrame:
        """The frame of the plan in the world: the footstep-drift estimate (built once per
        estimate: the executor replaces its drift array when it updates it)."""
        drift = self.executor.drift
        if self._frame is None or self._frame[0] is not drift:
            self._frame = (drift, PlanFrame.from_array(drift))
        return self._frame[1]

    def to_world(self, xy: ArrayLike) -> FloatArray:
        """A point (2,) (m) of the frame of the plan in the world."""
        return self.plan_frame.to_world(np.asarray(xy, dtype=float))

    def to_plan(self, xy: tuple[float, float]) -> tuple[float, float]:
        """A world point (x, y) (m) in the frame of the plan (under the drift now)."""
        p = self.plan_frame.to_plan(np.asarray(xy, dtype=float))
        return float(p[0]), float(p[1])

    @property
    def fell(self) -> bool:
        """The robot has fallen (latched)."""
        return self.executor.state.fell

    @property
    def fall_reason(self) -> FallReason | None:
        return self.executor.state.fall_reason

    def foot_forces(self) -> FootForces:
        """The normal force (N) under each sole now, from the simulator's contacts (what the
        sole sensors of a real robot give): the input of the contact-based gait phase
        (:class:`~coexistence.control.gait_phase.GaitPhaseDetector`)."""
        return self.executor.state.feet.forces

    @property
    def weight(self) -> float:
        """The robot's weight (N)."""
        return self.simulation.weight

    def contact(self) -> ContactReading:
        """The unexpected contacts now (:meth:`FullBodySimulation.unexpected_contacts`), less
        the expected ones: an arm on a known contact surface (the manipulation task and add
        contact put the hands there)."""
        contacts = tuple(
            c for c in self.simulation.unexpected_contacts()
            if not (c.other in self._surfaces and self._chain_of(c) in _ARMS)
        )  # fmt: skip
        chain = self._chain_of(contacts[0]) if contacts else None
        return ContactReading(bool(contacts), chain, contacts)

    def _chain_of(self, contact: UnexpectedContact) -> KinematicChain:
        """The kinematic chain of the robot body a contact touches (the torso if the body
        belongs to no limb)."""
        return self._chains.get(self._body_ids.get(contact.robot_body, 0), KinematicChain.TORSO)

    def standing_feet(self) -> tuple[Footstep, Footstep]:
        """(left, right) measured soles now, in the frame of the plan (the feet a loop starts
        standing on)."""
        frame = self.plan_frame
        out = []
        for f in standing_feet(self.simulation):
            xy = frame.to_plan(f.position)
            out.append(Footstep(float(xy[0]), float(xy[1]), f.yaw - frame.yaw, f.side))
        return out[0], out[1]


_ARMS = (KinematicChain.LEFT_ARM, KinematicChain.RIGHT_ARM)


def chain_joints(robot: FullBodyConstants) -> tuple[tuple[KinematicChain, tuple[str, ...]], ...]:
    """The joints of each kinematic chain (the torso's: the waist)."""
    return (
        (KinematicChain.LEFT_LEG, robot.leg_joints_left),
        (KinematicChain.RIGHT_LEG, robot.leg_joints_right),
        (KinematicChain.LEFT_ARM, robot.arm_joints_left),
        (KinematicChain.RIGHT_ARM, robot.arm_joints_right),
        (KinematicChain.HEAD, robot.head_joints),
        (KinematicChain.TORSO, robot.waist_joints),
    )


def _arm_reach(model: mujoco.MjModel, robot: FullBodyConstants) -> float:
    """Shoulder-to-hand distance (m) of the left arm straight (all arm joints at 0)."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    shoulder = int(model.jnt_bodyid[model.joint(robot.arm_joints_left[0]).id])
    hand = data.site_xpos[model.site(robot.left_hand_site).id]
    return float(np.linalg.norm(hand - data.xpos[shoulder]))
