"""Gait generators set up for a full-body simulation: the IS-MPC and the planned walk, both
starting from the feet where the simulated robot stands.

The gait-level parameter sets are the thesis's (:data:`~coexistence.robots.nao.NAO_MPC`,
:data:`~coexistence.robots.jvrc1.HRP4_MPC`); :func:`fullbody_mpc_parameters` only aligns them
with the full-body model: the LIP height is the robot's gait-level one (``robots/<robot>.py``).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from coexistence.errors import ParameterError, UnknownChoiceError
from coexistence.gait.footsteps import Footstep, Side, plan_along_poses, straight_walk_poses
from coexistence.gait.ismpc import IsMpc, MpcParameters
from coexistence.gait.lipm import LipState
from coexistence.gait.locomotion import LocomotionGenerator, LocomotionOutput, VelocityReference
from coexistence.gait.planned_gait import PlannedGait, PlannedGaitGenerator
from coexistence.gait.timing import GaitTiming
from coexistence.robots import get_robot
from coexistence.robots.jvrc1 import HRP4_MPC
from coexistence.robots.nao import NAO_MPC
from coexistence.sim.mujoco.simulation import FullBodySimulation
from coexistence.world.frames import mean_angle

NAO_SWING_HEIGHT = 0.03
"""Swing apex (m) of the full-body NAO's IS-MPC (see :func:`fullbody_mpc_parameters`)."""


def standing_feet(simulation: FullBodySimulation) -> tuple[Footstep, Footstep]:
    """(left, right) footsteps (m, rad, world) of the sole sites where the robot stands now."""
    robot = simulation.scene.robot
    out = []
    for frames, side in ((robot.left_foot, Side.LEFT), (robot.right_foot, Side.RIGHT)):
        site = simulation.data.site(frames.sole_site)
        rot = site.xmat.reshape(3, 3)
        out.append(
            Footstep(
                float(site.xpos[0]),
                float(site.xpos[1]),
                float(np.arctan2(rot[1, 0], rot[0, 0])),
                side,
            )
        )
    return out[0], out[1]


def fullbody_mpc_parameters(name: str, **overrides: Any) -> MpcParameters:
    """The IS-MPC set of full-body robot ``name`` (``nao``: thesis ch. 7.2; ``jvrc1``: the
    HRP-4 set) with the robot's gait-level LIP height (NAO: swing apex
    :data:`NAO_SWING_HEIGHT`); ``overrides`` as
    :meth:`MpcParameters.replace`."""
    robot = get_robot(name)
    if name == "nao":
        # Swing apex 0.03 m, not the set's 0.02 m: at 0.02 m the toe of the full-body NAO
        # scuffs the floor at mid-swing (servo lag and the swing leg's sag).
        values: dict[str, Any] = {"swing_height": NAO_SWING_HEIGHT, **overrides}
        return NAO_MPC.replace(lip=robot.lip, **values)
    if name == "jvrc1":
        return HRP4_MPC.replace(lip=robot.lip, **overrides)
    raise UnknownChoiceError("full-body robot", name, ("nao", "jvrc1"))


def fullbody_ismpc(
    simulation: FullBodySimulation,
    parameters: MpcParameters | None = None,
    *,
    first_swing: Side = Side.LEFT,
) -> IsMpc:
    """An IS-MPC starting at the simulation's current time from the feet where they stand."""
    params = parameters or fullbody_mpc_parameters(simulation.scene.robot.name)
    left, right = standing_feet(simulation)
    swing, support = (left, right) if first_swing is Side.LEFT else (right, left)
    return IsMpc(params, initial_swing=swing, initial_support=support,
                 start_time=simulation.time)  # fmt: skip


def planned_walk(
    simulation: FullBodySimulation,
    *,
    steps: int,
    step_length: float,
    turn_per_step: float = 0.0,
    lateral_step: float = 0.0,
    settle_time: float = 0.5,
    first_support: Side = Side.RIGHT,
    preview_samples: int = 2,
    timing: GaitTiming | None = None,
    swing_height: float | None = None,
) -> PlannedGaitGenerator:
    """The planned (open-loop) walk of sec. 3.2 from where the robot stands: ``steps`` steps of
    ``step_length`` (m) and ``turn_per_step`` (rad), ``timing`` and ``swing_height`` (m)
    (default: the robot's walk timing and swing height), the ZMP held at the feet midpoint for
    ``settle_time`` (s) first."""
    robot = get_robot(simulation.scene.robot.name)
    left, right = standing_feet(simulation)
    mid = 0.5 * (left.position + right.position)
    yaw = mean_angle([left.yaw, right.yaw])
    width = float(np.linalg.norm(left.position - right.position))
    poses = straight_walk_poses(
        steps, step_length, turn_per_step=turn_per_step, lateral_step=lateral_step,
        start=(float(mid[0]), float(mid[1]), yaw),
    )  # fmt: skip
    start = simulation.time + settle_time
    plan = plan_along_poses(
        poses, first_support=first_support, step_width=width, timing=timing or robot.walk_timing,
        start_time=start,
    )  # fmt: skip
    gait = PlannedGait.from_plan(
        plan, eta=robot.lip.eta, foot=robot.foot, settle_time=settle_time, initial_com=mid,
        swing_height=swing_height or robot.step.swing_height,
    )  # fmt: skip
    return PlannedGaitGenerator(gait, preview_samples=preview_samples)


class MultiRateGenerator:
    """Runs a generator every ``every``-th control period and plays its plan back in between
    (implements :class:`LocomotionGenerator`).

    On the HRP-4 set (N = 100) one IS-MPC cycle takes about 20 ms on one core, twice the
    10 ms control period. Replanning every ``every`` periods keeps the model (delta = 10 ms,
    T_h = 1 s) and the feedback (each replan starts from the observed state) and divides the
    cost; in between, the output is the last plan shifted by the elapsed samples (CoM and ZMP
    plans, ZMP velocity from the ZMP plan). ``every`` must divide the generator's single,
    double and initial double support samples, so that every gait-phase change falls on a
    replanning period (the phase and swing of a played-back tick are the last replan's).

    Args:
        generator: the generator to run (e.g. :class:`IsMpc`).
        every: replanning period in control periods (1 = every period).
        delta: the generator's sampling time (s) = the control period.
    """

    def __init__(self, generator: LocomotionGenerator, *, every: int, delta: float) -> None:
        if every < 1:
            raise ParameterError(f"every must be a positive number of periods, got {every}")
        self.generator = generator
        self.every = every
        self.delta = delta
        self._last: LocomotionOutput | None = None
        self._age = 0

    def step(self, t: float, state: LipState, reference: VelocityReference) -> LocomotionOutput:
        """Replan (every ``every``-th call, or without a usable plan) or play back."""
        last = self._last
        if last is None or self._age + 1 >= self.every or len(last.zmp_plan) <= self._age + 2:
            self._last = self.generator.step(t, state, reference)
            self._age = 0
            return self._last
        self._age += 1
        s = self._age
        zmp = last.zmp_plan
        return dataclasses.replace(
            last,
            zmp_velocity=(zmp[s] - zmp[s - 1]) / self.delta,
            com_plan=last.com_plan[s:],
            zmp_plan=zmp[s:],
            solve_time=0.0,
        )


def fullbody_generator(
    simulation: FullBodySimulation,
    parameters: MpcParameters | None = None,
    *,
    first_swing: Side = Side.LEFT,
) -> LocomotionGenerator:
    """The IS-MPC of the robot (:func:`fullbody_ismpc`), replanned every
    :data:`REPLAN_EVERY` periods (:class:`MultiRateGenerator`; NAO: every period)."""
    mpc = fullbody_ismpc(simulation, parameters, first_swing=first_swing)
    every = REPLAN_EVERY.get(simulation.scene.robot.name, 1)
    if every == 1:
        return mpc
    return MultiRateGenerator(mpc, every=every, delta=mpc.parameters.delta)


REPLAN_EVERY = {"nao": 1, "jvrc1": 5}
"""Replanning period (control periods) of the full-body IS-MPC per robot: NAO's set (N = 60)
solves in about 1.5 ms, every period; the HRP-4 set (N = 100) in about 20 ms, every 50 ms."""
