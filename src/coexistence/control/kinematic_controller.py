"""Whole-body kinematic controller (thesis sec. 4.5): differential IK over all tasks.

Each control period ``dt`` one quadratic program is solved for the generalized velocity
``v`` (nv,) of the floating-base model (mink's formulation):

    min_v  sum_i || W_i (J_i v + g_i e_i / dt) ||^2 + lambda ||v||^2
    s.t.   q_min <= q + v dt <= q_max          (joint limits, ConfigurationLimit)
           J_c v = -e_c / dt                   (joint couplings, e.g. NAO's hip yaw-pitch)

with the tasks (costs ``W_i`` in :class:`ControllerWeights`): both sole frames (full pose, flat),
the CoM (3D, with velocity feed-forward), the torso upright at the reference heading, the head
gaze, the hand positions (when the manipulation task generator gives targets, sec. 4.5.2), and
the arms/rest posture (a low-cost regularisation of an arm whose hand has a target: the arm
returns to it when the target is removed). ``q`` is then integrated over ``dt``; its joint part
is the set point of the position actuators.

Choice of solver: mink's tasks + DAQP. The QP is small (nv = 30 for NAO, 38 for JVRC-1; box
inequalities only), DAQP is a dual active-set solver that warm-starts poorly but needs no
factorization set-up. The default (``solver="daqp"``) assembles mink's problem in place
(:class:`~coexistence.control.ik_problem.IkProblem`, compiled task rows) and gives DAQP the
joint limits as simple bounds: a step takes about 0.12 ms where mink's own assembly and the
limits as inequality rows took 0.25 ms (warm caches; ``benchmarks/bench_fullbody.py``); any
other qpsolvers name solves mink's problem through :func:`mink.solve_ik` (the reference).

A hierarchical (null-space) scheme would make the feet strictly prior; here the foot and CoM
weights are 100-1000x the others, which keeps their error below 1 mm in practice while the QP
stays one solve with hard joint limits. The hand tasks (100) move their own arm only
(:class:`~coexistence.control.tasks.HandTask`): a reachable target is met to a fraction of a
millimetre, an unreachable one cannot pull the feet or the CoM off.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from coexistence.control.ik_problem import IkProblem
from coexistence.control.references import HandTargets, JointCommand, WholeBodyReference
from coexistence.control.tasks import (
    ArmsAndRestPostureTask,
    CenterOfMassTask,
    FootTask,
    GazeTask,
    HandTask,
    JointCouplingTask,
    TorsoUprightTask,
)
from coexistence.errors import ParameterError, require_positive
from coexistence.gait.swing import FootPose
from coexistence.robots.fullbody import FullBodyConstants


@dataclass(frozen=True)
class ControllerWeights:
    """Task costs of the IK problem (relative weights; units 1/m or 1/rad of each error).

    Attributes:
        foot_position, foot_orientation: sole tasks.
        com: CoM task (per axis).
        torso: torso orientation.
        gaze: head look-at (direction error).
        hand: hand position, for a :class:`~coexistence.control.references.HandTarget`
            without its own cost (1/m), moving its arm only; hand_lm_damping: its
            Levenberg-Marquardt damping (:class:`~coexistence.control.tasks.HandTask`).
        arms: arm posture; reaching_arm: the posture of an arm whose hand has a position
            target (a regularisation, well below ``hand``); head_rest: head posture when
            there is no gaze target;
        rest: every other joint towards the nominal posture.
        damping: Tikhonov damping ``lambda`` of the velocity.
        limit_margin: minimum distance kept from joint limits (rad).
    """

    foot_position: float = 1000.0
    foot_orientation: float = 300.0
    com: float = 1000.0
    torso: float = 10.0
    gaze: float = 5.0
    hand: float = 100.0
    hand_lm_damping: float = 1.0
    arms: float = 1.0
    reaching_arm: float = 0.3
    head_rest: float = 1.0
    rest: float = 0.02
    damping: float = 1e-6
    limit_margin: float = 0.01

    def __post_init__(self) -> None:
        for name in ("foot_position", "foot_orientation", "com", "hand"):
            require_positive(name, getattr(self, name))
        for name in (
            "torso", "gaze", "arms", "reaching_arm", "hand_lm_damping", "head_rest", "rest",
            "damping", "limit_margin",
        ):  # fmt: skip
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0.0:
                raise ParameterError(f"{name} must be a finite number >= 0, got {value!r}")


class KinematicController:
    """Differential IK of one robot. The model is never modified; the controller owns a
    :class:`mink.Configuration` (its workspace).

    Args:
        robot: full-body constants (frames, joints, standing keyframe).
        model: the robot's MuJoCo model (default: loaded from ``robot.model_path``). A scene
            model holding the robot and other bodies works too, provided the robot's free
            joint is the first joint (as :mod:`coexistence.plants.mujoco` builds it).
        weights: task costs.
        solver: ``"daqp"`` (the in-place problem, module docstring) or a qpsolvers solver name
            (:func:`mink.solve_ik`).
    """

    def __init__(
        self,
        robot: FullBodyConstants,
        model: mujoco.MjModel | None = None,
        *,
        weights: ControllerWeights | None = None,
        solver: str = "daqp",
    ) -> None:
        self.robot = robot
        self.model = (
            model if model is not None else mujoco.MjModel.from_xml_path(str(robot.model_path))
        )
        self.weights = weights or ControllerWeights()
        self.solver = solver
        m = self.model
        key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, robot.stand_keyframe)
        if key < 0:
            raise ParameterError(f"model has no keyframe {robot.stand_keyframe!r}")
        self.rest_q = m.key_qpos[key].copy()
        self.configuration = mink.Configuration(m, self.rest_q)
        w = self.weights
        self.left_foot = FootTask(
            robot.left_foot.sole_site,
            position_cost=w.foot_position,
            orientation_cost=w.foot_orientation,
        )
        self.right_foot = FootTask(
            robot.right_foot.sole_site,
            position_cost=w.foot_position,
            orientation_cost=w.foot_orientation,
        )
        self.com = CenterOfMassTask(w.com)
        self.torso = TorsoUprightTask(robot.torso_body, cost=w.torso)
        self.gaze = GazeTask(robot.gaze_site, cost=w.gaze)
        self.left_hand, self.right_hand = (
            HandTask(m, site, joints, default_cost=w.hand, lm_damping=w.hand_lm_damping)
            for site, joints in ((robot.left_hand_site, robot.arm_joints_left),
                                 (robot.right_hand_site, robot.arm_joints_right))
        )  # fmt: skip
        self.posture = ArmsAndRestPostureTask(
            m, robot, self.rest_q, arm_cost=w.arms, head_cost=w.head_rest, rest_cost=w.rest,
            reaching_arm_cost=w.reaching_arm,
        )  # fmt: skip
        self._tasks: list[mink.Task] = [
            self.left_foot.task,
            self.right_foot.task,
            self.com.task,
            self.torso.task,
            self.posture.task,
        ]
        self.constraints: list[mink.Task] = (
            [JointCouplingTask(m, robot.coupled_joints)] if robot.coupled_joints else []
        )
        self.limits: list[mink.Limit] = [
            mink.ConfigurationLimit(m, min_distance_from_limits=w.limit_margin)
        ]
        self._problem = IkProblem(m, limit_margin=w.limit_margin, couplings=self.constraints)
        actuated_joints = m.actuator_trnid[:, 0]
        if np.any(m.actuator_trntype != mujoco.mjtTrn.mjTRN_JOINT):
            raise ParameterError("every actuator must drive a joint")
        self._actuator_qadr = m.jnt_qposadr[actuated_joints].copy()

    def actuator_targets(self, q: np.ndarray) -> np.ndarray:
        """Position-actuator set points (nu,) (rad) of configuration ``q`` (nq,)."""
        return q[self._actuator_qadr].copy()

    def standing_reference(self, q: np.ndarray | None = None) -> WholeBodyReference:
        """The reference that holds configuration ``q`` (default: the standing keyframe):
        its CoM, sole poses and heading, no gaze target, nominal arms."""
        data = mujoco.MjData(self.model)
        data.qpos[:] = self.rest_q if q is None else q
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_comPos(self.model, data)
        root = self.model.body(self.robot.root_body).id
        feet = []
        for foot in (self.robot.left_foot, self.robot.right_foot):
            site = data.site(foot.sole_site)
            rot = site.xmat.reshape(3, 3)
            feet.append(FootPose(site.xpos.copy(), float(np.arctan2(rot[1, 0], rot[0, 0]))))
        return WholeBodyReference(
            com=data.subtree_com[root].copy(),
            com_velocity=np.zeros(3),
            left_foot=feet[0],
            right_foot=feet[1],
        )

    def step(self, q: np.ndarray, reference: WholeBodyReference, dt: float) -> JointCommand:
        """One IK step from configuration ``q`` (nq,) towards ``reference`` over ``dt`` (s).

        ``q`` is normally the previous command's ``q`` (the kinematic loop is closed on the
        model, the dynamic loop on the gait generator through the measured CoM/ZMP); a
        measured configuration works too. Joint limits are enforced on the result.
        """
        start = time.perf_counter()
        require_positive("dt (s)", dt)
        self.configuration.update(q)
        self.left_foot.update(reference.left_foot)
        self.right_foot.update(reference.right_foot)
        self.com.update(reference, dt)
        self.torso.update(reference)
        gaze = self.gaze.update(reference)
        tasks = list(self._tasks)
        if gaze:
            tasks.append(self.gaze.task)
        hands = reference.hands or HandTargets()
        reaching = (self.left_hand.update(hands.left), self.right_hand.update(hands.right))
        for active, hand in zip(reaching, (self.left_hand, self.right_hand), strict=True):
            if active:
                tasks.append(hand)
        self.posture.update(reference, gaze_active=gaze, reaching=reaching)
        if self.solver == "daqp":
            v = self._solve_daqp(tasks, dt)
        else:
            v = mink.solve_ik(
                self.configuration,
                tasks,
                dt,
                self.solver,
                damping=self.weights.damping,
                safety_break=False,
                limits=self.limits,
                constraints=self.constraints,
            )
        q_next = self.configuration.integrate(v, dt)
        return JointCommand(
            q=q_next,
            qvel=v,
            actuator_targets=self.actuator_targets(q_next),
            solve_time=time.perf_counter() - start,
        )

    def _solve_daqp(self, tasks: list[mink.Task], dt: float) -> np.ndarray:
        """:func:`mink.solve_ik`'s problem (:class:`~coexistence.control.ik_problem.IkProblem`:
        assembled in place, the joint limits as DAQP's simple bounds)."""
        self.configuration.check_limits(safety_break=False)
        x = self._problem.solve(self.configuration, tasks, self.weights.damping)
        if x is None:
            raise mink.NoSolutionFound(self.solver)
        v: np.ndarray = x / dt
        return v
