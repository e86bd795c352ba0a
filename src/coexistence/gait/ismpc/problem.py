"""The data of one MPC cycle in the planning frame, and the extension hooks (eq. 5.13/5.14).

Planning frame: origin at the centre of the support foot of the step in progress, x axis along
its yaw. Every array below is expressed in it (m, m/s, rad); the generator converts world-frame
inputs once per cycle.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError, require_finite
from coexistence.gait.ismpc.footstep_timing import HorizonStructure

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FootstepHalfPlane:
    """Extra linear footstep constraint n^T (f_j - B) >= 0 (eq. 5.14), world frame.

    Attributes:
        footstep: index 0..M-1 of the decision footstep in the horizon.
        normal: n_obs, unit normal pointing to the allowed side, shape (2,).
        point: B, a point of the boundary line (m), shape (2,).
    """

    footstep: int
    normal: FloatArray
    point: FloatArray

    def __post_init__(self) -> None:
        for name in ("normal", "point"):
            value = np.array(getattr(self, name), dtype=float)
            if value.shape != (2,):
                raise ParameterError(f"FootstepHalfPlane.{name} must have shape (2,)")
            require_finite(f"FootstepHalfPlane.{name}", value)
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def in_frame(self, rotation: FloatArray, origin: FloatArray) -> FootstepHalfPlane:
        """The same constraint in a frame with ``rotation`` (2, 2) from this plane's frame and
        ``origin`` (2,) m in it: normal R n, point R (B - origin). Not validated again: the
        image of a checked plane under a rotation (finite, shape (2, 2)) is one (the
        generator calls this every cycle)."""
        plane = object.__new__(FootstepHalfPlane)
        normal, point = rotation @ self.normal, rotation @ (self.point - origin)
        normal.setflags(write=False)
        point.setflags(write=False)
        object.__setattr__(plane, "footstep", self.footstep)
        object.__setattr__(plane, "normal", normal)
        object.__setattr__(plane, "point", point)
        return plane


def half_plane(footstep: int, normal: ArrayLike, point: ArrayLike) -> FootstepHalfPlane:
    """Convenience constructor of :class:`FootstepHalfPlane`."""
    return FootstepHalfPlane(footstep, np.asarray(normal, float), np.asarray(point, float))


@dataclass(frozen=True)
class StageInput:
    """Everything the position stage (eq. 3.12-3.15) needs, planning frame.

    Attributes:
        structure: horizon pattern (which footsteps, moving-constraint weights).
        state: (x_c, x_c', x_z) per axis, shape (2, 3): row 0 x axis, row 1 y axis.
        fixed_positions: touched-down footsteps of ``structure.fixed`` (m), shape (F, 2).
        yaws: yaws of the footsteps ``fixed + free`` (rad), shape (F + M,); in the single
            stage the free ones are only the nominal yaws used by the regularisation.
        free_sides: side (+1 left, -1 right) of each decision footstep, shape (M,).
        velocity_reference: reference CoM velocity at predicted samples 1..N (m/s), shape
            (N, 2): (v_x cos(i omega delta) - v_y sin(.), v_x sin(.) + v_y cos(.)) (eq. 3.12).
        nominal_steps: d_j^nom = (v_x T_s, s_j ell + v_y T_s) per decision footstep in the
            previous foot's frame (m), shape (M, 2) (regularisation target, docs/ismpc.md).
        omega: reference angular velocity (rad/s), single stage only.
        tail: the tail term of the stability constraint (m), shape (2,) (zero unless
            anticipative).
        half_planes: extra footstep constraints (eq. 5.14) in the planning frame.
        stance_half_width: half the distance between the two initial feet (m): the ZMP box of
            the initial stance is widened by it laterally (:mod:`.footstep_timing`).
        stance_half_length: half their offset along the stance's mean yaw (m), at most what
            keeps the box on the soles: the box is lengthened by it (a stance an emergency
            stop left with one foot ahead; 0 for side-by-side feet).
        planar_velocity: (v_x, v_y) (m/s, robot frame) that ``velocity_reference`` and
            ``nominal_steps`` were built from with ``omega`` (as :meth:`IsMpc.stage_input`
            does), shape (2,); None if they were given directly. The fast path uses it for its
            affine solution map; the dense QP never reads it.
    """

    structure: HorizonStructure
    state: FloatArray
    fixed_positions: FloatArray
    yaws: FloatArray
    free_sides: FloatArray
    velocity_reference: FloatArray
    nominal_steps: FloatArray
    omega: float = 0.0
    tail: FloatArray = field(default_factory=lambda: np.zeros(2))
    half_planes: tuple[FootstepHalfPlane, ...] = ()
    stance_half_width: float = 0.0
    stance_half_length: float = 0.0
    planar_velocity: FloatArray | None = None
