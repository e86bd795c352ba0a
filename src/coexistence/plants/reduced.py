"""The reduced model (LIPM) as the robot of the framework loop.

At every control period the loop's generator plans from the *measured* LIP state (so pushes and
model errors are fed back); :meth:`ReducedModelRobot.apply` holds its ZMP velocity over the
period and advances the state by the exact LIP motion (eq. 3.10,
:func:`coexistence.gait.lipm.propagate`), with pushes as exact ZMP shifts / velocity jumps
(:mod:`coexistence.plants.disturbances`). A planned output (a standing robot, a closed-form
evasion maneuver) is followed exactly while nothing disturbs it; once a push has moved the
state off the plan, the plant tracks the plan the way a robot's balance controller would
(:func:`tracking_zmp`: capture-point feedback, the ZMP clipped to the support polygon) until it
is back on it within :data:`BACK_ON_PLAN`, or, with the capture point out of reach of the
support polygon, the CoM diverges: a fall (the runner's ``[ismpc] divergence_distance``).
Before, a push on a standing reduced model was silently ignored.

Contact sensing (issue #15): given the people (:class:`PeopleContact`), the robot senses an
unexpected contact (f_uc, event E2 of the supervisor) whenever a person's footprint disc
overlaps its own disc of ``robot_radius`` around the CoM. The reduced model has no kinematic
chains: the contact names none (stop action A2 then holds the pose).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError
from coexistence.gait.lipm import LipModel, LipState, propagate
from coexistence.gait.locomotion import LocomotionOutput
from coexistence.gait.support import closest_point_on_polygon, support_polygon
from coexistence.gait.timing import FootGeometry
from coexistence.plants.disturbances import Push
from coexistence.safety.inputs import KinematicChain
from coexistence.world.frames import PlanFrame

IDENTITY = PlanFrame()

#: A disturbed state within this of its plan (m for the CoM, m/s for its velocity) is back on
#: it: the plant follows the plan exactly again.
BACK_ON_PLAN = 1e-4

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PeopleContact:
    """The people the reduced model can touch.

    Attributes:
        positions: person centres at a time (s) -> (h, 2) (m, world; NaN rows: absent).
        radii: footprint radii (m), shape (h,).
        robot_radius: the robot's footprint disc around the CoM (m), > 0.
    """

    positions: Callable[[float], FloatArray]
    radii: FloatArray
    robot_radius: float

    def __post_init__(self) -> None:
        if not self.robot_radius > 0.0:
            raise ParameterError(f"robot_radius must be > 0 m, got {self.robot_radius}")
        if np.asarray(self.radii).ndim != 1 or np.any(np.asarray(self.radii) < 0.0):
            raise ParameterError(f"radii must be a (h,) array of radii >= 0 m, got {self.radii}")


@dataclass(frozen=True)
class DiscContact:
    """A contact reading of the reduced model: ``f_uc`` and no chain."""

    f_uc: bool
    chain: KinematicChain | None = None


def tracking_zmp(
    state: LipState, plan: LipState, eta: float, gain: float, polygon: FloatArray
) -> FloatArray:
    """The ZMP (m, world, shape (2,)) that steers ``state`` back to ``plan``: capture-point
    feedback z = z_p + (1 + gain / eta) (xi - xi_p), xi = c + c' / eta, which makes the
    capture-point error decay as exp(-gain t) (xi' = eta (xi - z)), clipped to the support
    ``polygon`` (CCW, (m, 2)). A capture point outside the polygon cannot be brought back."""
    error = state.com + state.com_velocity / eta - (plan.com + plan.com_velocity / eta)
    wanted = plan.zmp + (1.0 + gain / eta) * error
    return closest_point_on_polygon(wanted, polygon)


def step_lip(
    state: LipState,
    model: LipModel,
    zmp_velocity: FloatArray,
    t: float,
    dt: float,
    pushes: Sequence[Push],
    mass: float,
) -> LipState:
    """Advance the LIP over [t, t + dt) with the pushes acting in that interval."""
    force = sum((p.force_at(t) for p in pushes), np.zeros(2))
    shift = force / (mass * model.eta**2)
    shifted = LipState(state.com, state.com_velocity, state.zmp - shift)
    nxt = propagate(shifted, model, zmp_velocity, dt)
    jump = sum((p.velocity_jump(t, t + dt, mass) for p in pushes), np.zeros(2))
    return LipState(nxt.com, nxt.com_velocity + jump, nxt.zmp + shift)


class ReducedModelRobot:
    """The reduced model as the robot of the framework loop (mutable state).

    :meth:`apply` advances one control period: a planned output (``planned_state`` set) is
    followed exactly, the closed form being the LIP solution, unless a push moved the state off
    it (then :func:`tracking_zmp` with ``tracking_gain`` (1/s; default eta) on the sole
    rectangles ``foot``, module docstring); otherwise the ZMP velocity is integrated with the
    exact LIP motion under the pushes (:func:`step_lip`).
    """

    def __init__(
        self,
        model: LipModel,
        mass: float,
        state: LipState,
        pushes: Sequence[Push] = (),
        people: PeopleContact | None = None,
        start_time: float = 0.0,
        *,
        foot: FootGeometry | None = None,
        tracking_gain: float | None = None,
    ) -> None:
        self.model = model
        self.mass = mass
        self.state = state
        self.pushes = tuple(pushes)
        self.people = people
        self._time = start_time
        if self.pushes and foot is None:
            raise ParameterError("pushes on the reduced model need its foot geometry (foot)")
        self.foot = foot
        self.tracking_gain = model.eta if tracking_gain is None else tracking_gain
        if not self.tracking_gain > 0.0:
            raise ParameterError(f"tracking_gain must be > 0 1/s, got {self.tracking_gain}")
        self.off_plan = False
        """A push moved the state off the planned output: the plant is tracking it."""

    def measure(self) -> LipState:
        """The measured LIP state (exact on the reduced model)."""
        return self.state

    @property
    def world_com(self) -> FloatArray:
        """CoM ground position (m, world), shape (2,)."""
        return self.state.com

    def contact(self) -> DiscContact | None:
        """f_uc now: a person's disc overlaps the robot's (module docstring); None without
        people to touch (contacts are then scripted events only)."""
        people = self.people
        if people is None or not people.radii.size:
            return None
        cx, cy = self.state.com.tolist()
        reach = people.robot_radius
        centres = people.positions(self._time).tolist()  # NaN rows (absent people) never touch
        return DiscContact(
            any(
                math.hypot(x - cx, y - cy) - r - reach < 0.0
                for (x, y), r in zip(centres, people.radii.tolist(), strict=True)
            )
        )

    def set_head_target(self, point: FloatArray | None) -> None:
        """The reduced model has no head."""

    def balance(self) -> None:
        """No r_fall estimate on the reduced model (its fall is the LIPM diverging, which ends
        the run: the runner's ``[ismpc] divergence_distance``)."""
        return None

    def camera_view(self, t: float) -> None:
        """The reduced model has no camera."""
        return None

    def arms(self) -> None:
        """The reduced model has no arms."""
        return None

    def command_body(self, command: object) -> None:
        """The reduced model has no upper body: head, hand and stop/fall postures are ignored."""

    @property
    def plan_frame(self) -> PlanFrame:
        """The identity: the LIP's feet are where they are planned."""
        return IDENTITY

    def apply(self, output: LocomotionOutput, t: float, dt: float) -> None:
        """Advance from ``t`` by ``dt`` (s) with the locomotion output."""
        self._time = t + dt
        plan = output.planned_state
        if plan is not None:
            pushed = any(
                p.force_at(t).any() or p.velocity_jump(t, t + dt, self.mass).any()
                for p in self.pushes
            )
            if not (pushed or self.off_plan):
                self.state = plan
                return
            assert self.foot is not None  # pushes need it (__init__)
            polygon = support_polygon(output.phase, self.foot)
            zmp = tracking_zmp(self.state, plan, self.model.eta, self.tracking_gain, polygon)
            velocity = (zmp - self.state.zmp) / dt
            self.state = step_lip(self.state, self.model, velocity, t, dt, self.pushes, self.mass)
            self.off_plan = not (
                pushed is False
                and float(np.max(np.abs(self.state.com - plan.com))) < BACK_ON_PLAN
                and float(np.max(np.abs(self.state.com_velocity - plan.com_velocity)))
                < BACK_ON_PLAN
            )
            if not self.off_plan:
                self.state = plan
        else:
            self.state = step_lip(
                self.state, self.model, output.zmp_velocity, t, dt, self.pushes, self.mass
            )
