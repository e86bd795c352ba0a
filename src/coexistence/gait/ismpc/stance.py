"""IS-MPC with the gait clock held: stopping on the current support (thesis sec. 5.3).

When an emergency stop finds the capture point (eq. 5.15) inside the current support, the gait
clock is held: no footstep enters the horizon any more and every predicted ZMP must stay in one
fixed convex *stance region*: the support polygon (sole of the support foot in single support,
convex hull of the two soles in double support) shrunk by a margin, or optionally the walking
ZMP boxes of eq. 3.13 (:class:`StanceRegionKind`). The cycle's QP is the position stage of the
IS-MPC with zero reference velocity and no footstep variables:

    min  sum_(i=1)^N (x_z'^i)^2 + (y_z'^i)^2 + k_x (x_c'^i)^2 + k_y (y_c'^i)^2       (eq. 3.12)
    s.t. a_e^T z^i <= b_e  for every edge e of the region, i = 1..N                    (eq. 3.13)
         sum_i w_i x_z'^i = x_c + x_c'/eta - x_z   (per axis, truncated tail)          (eq. 3.15)

The truncated tail (the ZMP stops at the end of the horizon) is the one that describes a stop:
the bounded CoM then converges onto the final ZMP. The QP is feasible essentially when the
capture point can be kept in the region, i.e. when it is there already (0-step capturability).

The swing foot of a stop in single support is held where it was (:class:`HeldSwingTrajectory`)
and, once the robot is static, brought back down to its lift-off placement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from numpy.typing import ArrayLike, NDArray
from qpsolvers import solve_qp

from coexistence.errors import ParameterError, require_finite
from coexistence.gait.footsteps import Footstep
from coexistence.gait.ismpc.parameters import MpcParameters, TailKind
from coexistence.gait.ismpc.prediction import Prediction
from coexistence.gait.ismpc.stability import stability_row
from coexistence.gait.lipm import LipState
from coexistence.gait.support import convex_hull
from coexistence.gait.swing import SwingTrajectory
from coexistence.world.frames import wrap_angle

FloatArray = NDArray[np.float64]


class StanceRegionKind(Enum):
    """Which part of the support polygon the held-clock ZMP may use."""

    SOLE = "sole"  # the support polygon (soles) shrunk by a margin (thesis: "support polygon")
    ZMP_BOX = "zmp_box"  # the walking ZMP boxes of eq. 3.13 (d_x^z x d_y^z per foot)


def zmp_box(foot: Footstep, parameters: MpcParameters) -> FloatArray:
    """Corners of the ZMP box (d_x^z x d_y^z, eq. 3.13) of ``foot`` (m, world), CCW, (4, 2)."""
    return _rectangle(foot, 0.5 * parameters.zmp_box_x, 0.5 * parameters.zmp_box_y)


def _rectangle(foot: Footstep, hx: float, hy: float) -> FloatArray:
    return foot.local_to_world(np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]))


def stance_region(
    feet: tuple[Footstep, ...],
    parameters: MpcParameters,
    *,
    kind: StanceRegionKind = StanceRegionKind.SOLE,
    margin: float = 0.01,
) -> FloatArray:
    """The stance region (m, world), CCW vertices (m, 2): per foot on the ground the sole
    shrunk by ``margin`` (m) on every side (``SOLE``) or its ZMP box (``ZMP_BOX``); the convex
    hull of the two in double support."""
    if not feet:
        raise ParameterError("a stance region needs at least one foot on the ground")
    if kind is StanceRegionKind.SOLE:
        hx = 0.5 * parameters.foot.length - margin
        hy = 0.5 * parameters.foot.width - margin
        if hx <= 0.0 or hy <= 0.0:
            raise ParameterError(
                f"sole margin {margin} m leaves no region in the sole "
                f"{parameters.foot.length} x {parameters.foot.width} m"
            )
    else:
        hx, hy = 0.5 * parameters.zmp_box_x, 0.5 * parameters.zmp_box_y
    boxes = [_rectangle(f, hx, hy) for f in feet]
    return boxes[0] if len(boxes) == 1 else convex_hull(np.vstack(boxes))


def halfspaces(polygon: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """(A (m, 2), b (m,)) with A z <= b exactly inside a convex CCW polygon (m, 2)."""
    v = np.asarray(polygon, dtype=float)
    edge = np.roll(v, -1, axis=0) - v
    length = np.linalg.norm(edge, axis=1)
    keep = length > 1e-12
    v, edge, length = v[keep], edge[keep], length[keep]
    outward = np.stack([edge[:, 1], -edge[:, 0]], axis=1) / length[:, None]
    return outward, np.einsum("ij,ij->i", outward, v)


@dataclass(frozen=True)
class StancePlan:
    """One held-clock cycle (world frame).

    Attributes:
        zmp_velocities: planned ZMP velocities (m/s), shape (N, 2).
        com_plan, zmp_plan: predicted CoM and ZMP (m), shape (N, 2).
    """

    zmp_velocities: FloatArray
    com_plan: FloatArray
    zmp_plan: FloatArray


class StanceStage:
    """The held-clock QP (module docstring) for one parameter set; the Hessian is built once.

    Args:
        parameters: the IS-MPC parameters (N, delta, eta, k_x, k_y).
        prediction: their prediction matrices (:func:`.prediction.prediction_matrices`).
    """

    def __init__(self, parameters: MpcParameters, prediction: Prediction) -> None:
        p = parameters
        n = p.n_samples
        self.parameters = p
        self.prediction = prediction
        self._row = stability_row(p.eta, p.delta, n, TailKind.TRUNCATED)
        pv = prediction.vel_u
        blocks = [np.eye(n) + k * pv.T @ pv for k in (p.k_x, p.k_y)]
        self._hessian = 2.0 * np.block(
            [[blocks[0], np.zeros((n, n))], [np.zeros((n, n)), blocks[1]]]
        )
        a = np.zeros((2, 2 * n))
        a[0, :n] = self._row
        a[1, n:] = self._row
        self._equality = a
        self._region_key: bytes | None = None
        self._g = np.zeros((0, 2 * n))
        self._edges = (np.zeros((0, 2)), np.zeros(0))
        self._previous: FloatArray | None = None

    def _constraints(self, region: FloatArray) -> None:
        key = region.tobytes()
        if key == self._region_key:
            return
        a, b = halfspaces(region)
        pz = self.prediction.zmp_u
        self._g = np.vstack([np.hstack([ax * pz, ay * pz]) for ax, ay in a])
        self._edges = (a, b)
        self._region_key = key

    def solve(self, state: LipState, region: ArrayLike) -> StancePlan | None:
        """Plan from the measured ``state`` with the ZMP kept in ``region`` (convex CCW, (m, 2),
        m, world); None if infeasible."""
        p, pr = self.parameters, self.prediction
        n = p.n_samples
        v = np.asarray(region, dtype=float)
        require_finite("stance region", v)
        self._constraints(v)
        st = np.stack((state.com, state.com_velocity, state.zmp), axis=1)  # (2, 3)
        zs = pr.zmp_s @ st.T  # (N, 2) free ZMP response
        vs = pr.vel_s @ st.T
        q = 2.0 * np.concatenate([p.k_x * pr.vel_u.T @ vs[:, 0], p.k_y * pr.vel_u.T @ vs[:, 1]])
        a, b = self._edges
        h = np.concatenate([b[e] - zs @ a[e] for e in range(len(b))])
        rhs = st[:, 0] + st[:, 1] / p.eta - st[:, 2]
        x = solve_qp(
            self._hessian,
            q,
            self._g,
            h,
            self._equality,
            rhs,
            solver="daqp",
            initvals=self._previous,
        )
        if x is None or not np.isfinite(x).all():
            return None
        self._previous = np.asarray(x, dtype=float)
        u = np.asarray(x, dtype=float).reshape(2, n).T  # (N, 2)
        com = pr.com_s @ st.T + pr.com_u @ u
        zmp = zs + pr.zmp_u @ u
        return StancePlan(u, com, zmp)


def _quintic(tau: FloatArray) -> tuple[FloatArray, FloatArray]:
    """s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 and ds/dtau."""
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2), 30.0 * tau**2 * (1.0 - tau) ** 2


@dataclass(frozen=True)
class HeldSwingTrajectory(SwingTrajectory):
    """A swing foot held in the air by an emergency stop, then brought back down.

    The foot stays at ``held_position`` / ``held_yaw`` until ``release_time`` (inf while held),
    then moves in ``descent_duration`` to its lift-off placement (horizontal position and yaw
    along the quintic of :mod:`coexistence.gait.swing`, height ``z_held (1 - s)``), where it
    stays. ``lift_off`` and ``touch_down`` are both the lift-off footstep; ``t_touch`` is the
    landing time (inf while held).

    Attributes:
        held_position: (x, y, z) of the foot when the clock was held (m, world), shape (3,).
        held_yaw: its yaw (rad).
        release_time: start of the descent (s), inf while held.
        descent_duration: duration of the descent (s), > 0.
    """

    held_position: FloatArray = field(default_factory=lambda: np.zeros(3))
    held_yaw: float = 0.0
    release_time: float = math.inf
    descent_duration: float = 1.0

    def __post_init__(self) -> None:
        position = np.array(self.held_position, dtype=float)
        if position.shape != (3,):
            raise ParameterError(f"held_position must have shape (3,), got {position.shape}")
        require_finite("held_position (m)", position)
        position.setflags(write=False)
        object.__setattr__(self, "held_position", position)
        if not self.descent_duration > 0.0 or not math.isfinite(self.descent_duration):
            raise ParameterError(f"descent_duration must be > 0 s, got {self.descent_duration}")
        if self.lift_off.side != self.touch_down.side:
            raise ParameterError("a swing must lift off and touch down with the same foot")

    @classmethod
    def hold(
        cls, swing: SwingTrajectory, t: float, *, descent_duration: float
    ) -> HeldSwingTrajectory:
        """Hold ``swing`` where it is at time ``t`` (s)."""
        if isinstance(swing, HeldSwingTrajectory):
            return swing
        position, yaw = swing.evaluate(t)
        return cls(
            lift_off=swing.lift_off,
            touch_down=swing.lift_off,
            t_lift=swing.t_lift,
            t_touch=math.inf,
            apex=swing.apex,
            held_position=position,
            held_yaw=float(yaw),
            release_time=math.inf,
            descent_duration=descent_duration,
        )

    def released(self, t: float) -> HeldSwingTrajectory:
        """The same hold with the descent starting at ``t`` (s)."""
        return HeldSwingTrajectory(
            lift_off=self.lift_off,
            touch_down=self.touch_down,
            t_lift=self.t_lift,
            t_touch=t + self.descent_duration,
            apex=self.apex,
            held_position=self.held_position,
            held_yaw=self.held_yaw,
            release_time=t,
            descent_duration=self.descent_duration,
        )

    @property
    def landing_time(self) -> float:
        """Time (s) the foot is back on its lift-off placement (inf while held)."""
        return self.release_time + self.descent_duration

    def _tau(self, t: ArrayLike) -> FloatArray:
        tt = np.asarray(t, dtype=float)
        if not math.isfinite(self.release_time):
            return np.zeros_like(tt)
        return np.clip((tt - self.release_time) / self.descent_duration, 0.0, 1.0)

    def evaluate(self, t: ArrayLike) -> tuple[FloatArray, FloatArray]:
        s, _ = _quintic(self._tau(t))
        start = self.held_position
        end = np.array([self.lift_off.x, self.lift_off.y, 0.0])
        xy = start[:2] + s[..., None] * (end[:2] - start[:2])
        z = start[2] * (1.0 - s)
        dyaw = float(wrap_angle(self.lift_off.yaw - self.held_yaw))
        return np.concatenate([xy, z[..., None]], axis=-1), self.held_yaw + s * dyaw

    def velocity(self, t: ArrayLike) -> tuple[FloatArray, FloatArray]:
        tau = self._tau(t)
        _, ds = _quintic(tau)
        ds = np.where((tau > 0.0) & (tau < 1.0), ds / self.descent_duration, 0.0)
        start = self.held_position
        end = np.array([self.lift_off.x, self.lift_off.y, 0.0])
        dxy = ds[..., None] * (end[:2] - start[:2])
        dz = -start[2] * ds
        dyaw = float(wrap_angle(self.lift_off.yaw - self.held_yaw))
        return np.concatenate([dxy, dz[..., None]], axis=-1), ds * dyaw
