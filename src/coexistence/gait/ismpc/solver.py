"""The fast solver path of the position stage.

Structure exploited (thesis sec. 3.3, see docs/ismpc.md):

- The Hessian H (eq. 3.12 plus the footstep regularisation) is block diagonal, one block per
  group of the :class:`DecisionLayout` (x and y ZMP velocities, x and y footsteps, yaws in the
  single stage), and does not depend on the state, the reference or the yaws: only on the
  horizon pattern (M and the footstep predecessors). Its blockwise Cholesky factor H = R^T R
  is computed for every pattern when the solver is built (:class:`_Transform`).
- The QP is solved in LDP form: with x = R^-1 v it reads ``min 1/2 |v|^2 + f^T v`` subject to
  ``lower <= M v <= upper``, ``f = R^-T q``, ``M = A R^-1``. The rotation of each ZMP box
  (eq. 3.13) only scales rows of A, so the ZMP rows of M are the prepared ``Pz_u R_z^-1``
  scaled by cos/sin of the box yaws (:func:`constraints.zmp_rows`). The active-set steps
  (:mod:`.active_set_kernel`, compiled) never form M: its products and the Gram entries of
  its ZMP rows come from the prepared ``Pz_u R_z^-1``, their Gram matrices and the footstep
  weights, so new footstep yaws cost nothing ahead of the solve. DAQP (a dual active-set
  method, exact; the last fallback) takes the LDP with the identity Hessian, so its setup is
  cheap (no factorisation of H inside DAQP); M is written for it into one scratch buffer.
- In the planning frame (the support foot of the step in progress) M only depends on the
  horizon pattern (the phase offset within the step) and the footstep yaws relative to the
  support foot; the state, the fixed footsteps and the reference only move the bounds and the
  linear term. Per phase offset and side of the next footstep (one gait period apart the
  active sets repeat) a small workspace keeps the last optimal active set and its affine
  solution map. When the yaws change (a turning rate that varies, footstep adaptation) the
  workspace is rebuilt: its rows other than the ZMP rows, the cycle's f and bounds and x = T v
  are then written by compiled kernels (:mod:`.cycle_data_kernel`), the yaw-free parts of the
  ZMP rows kept from the workspace it replaces.
- For a fixed workspace, omega and active set the optimum is affine in the cycle's data theta
  = (state, fixed footsteps, v_x, v_y, tail) (:meth:`FastSolver._theta`): q and the bounds
  are affine in theta (:meth:`FastSolver.data_map`, written out and tested against the bound
  and linear-term code), hence so are the KKT solution, the slacks of every row and the
  multipliers. :class:`_AffineSolution` stacks all three into one matrix (computed by the
  compiled kernel for the 10 + 2F columns at once): a cycle on a cached active set is one
  matrix-vector product and one comparison. The map is built once the
  active set has held on a revisit of the workspace (under measurement noise active sets
  change often and the map would be built for nothing).

Fallback order of :meth:`FastSolver.solve` (every path returns the exact optimum, checked by
primal feasibility of every row and the signs of the multipliers): the affine map of the
workspace's active set, once confirmed; the previous cycle's active set shifted by one sample
and repaired by compiled primal-dual active-set steps (``cached`` when it ends on the
workspace's own active set, which confirms it, else ``shifted``); DAQP started from the
repaired working set. Which path served the last cycle is
:attr:`FastSolver.last_path` (:class:`SolvePath`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from enum import Enum

import daqp
import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from coexistence.gait.ismpc.active_set_kernel import OPTIMAL, ZmpRows, affine_map, repair
from coexistence.gait.ismpc.constraints import (
    box_yaws,
    half_plane_rows,
    kinematic_bounds,
    stability_rhs,
    zmp_rows,
)
from coexistence.gait.ismpc.cycle_data_kernel import (
    ETA,
    FEASIBILITY_X,
    FEASIBILITY_Y,
    HALF_X,
    HALF_Y,
    LATERAL,
    N_SCALARS,
    STANCE_HALF_LENGTH,
    STANCE_HALF_WIDTH,
    cycle_data,
    other_rows,
    shift_active,
    to_decision,
)
from coexistence.gait.ismpc.footstep_timing import GaitClock, HorizonStructure, horizon_structure
from coexistence.gait.ismpc.layout import DecisionLayout
from coexistence.gait.ismpc.parameters import Formulation, MpcParameters
from coexistence.gait.ismpc.prediction import Prediction
from coexistence.gait.ismpc.problem import StageInput
from coexistence.gait.ismpc.qp import cost_hessian, regularisation_target
from coexistence.gait.ismpc.single_stage import kinematic_bounds as single_kinematic_bounds
from coexistence.gait.ismpc.single_stage import kinematic_matrix as single_kinematic_matrix
from coexistence.gait.ismpc.single_stage import reduced_zmp_half_sides

FloatArray = NDArray[np.float64]

_INF = 1e30
_SENSE_EQUALITY = 5  # DAQP: active + immutable
_PRIMAL_TOL = 1e-9  # m (or m/s): feasibility tolerance of the active-set checks
_DUAL_TOL = 1e-10  # sign tolerance of the multipliers
#: primal-dual active-set steps of the compiled repair before DAQP finishes (measured:
#: docs/ismpc.md; a step costs 10-40 us, the first cycle from rest needs up to about 25)
_REPAIR_STEPS = 60


class SolvePath(Enum):
    """Which path solved a cycle (:attr:`FastSolver.last_path`)."""

    AFFINE = "affine"  # cached active set, one product with its affine solution map
    CACHED = "cached"  # the shifted/repaired active set is the workspace's cached one
    SHIFTED = "shifted"  # the previous cycle's active set shifted by one sample, repaired
    DAQP = "daqp"  # DAQP, warm-started from the shifted active set
    FAILED = "failed"  # DAQP found the QP infeasible (or failed)


@dataclass(frozen=True)
class _Transform:
    """The change of variables x = T v, T = R^-1 with H = R^T R blockwise, for one horizon
    pattern (layout and footstep predecessors); ``blocks`` pairs each slice of the layout
    with its T block (upper triangular)."""

    layout: DecisionLayout
    blocks: tuple[tuple[slice, FloatArray], ...]
    zmp_x: FloatArray  # Pz_u T_zx, (N, N)
    zmp_y: FloatArray  # Pz_u T_zy
    gram_x: FloatArray  # zmp_x zmp_x^T, (N, N): the compiled repair's Gram entries
    gram_y: FloatArray  # zmp_y zmp_y^T (each plus U U^T per workspace: :class:`ZmpRows`)
    foot: FloatArray  # T of the footstep block (M, M), both axes
    row_x: FloatArray  # stability row times T_zx, (N,)
    row_y: FloatArray
    identity: FloatArray  # DAQP's Hessian in LDP form (n, n)
    #: f = T^T q in products prepared for :func:`.cycle_data_kernel.cycle_data` (two-stage):
    #: T_zx^T 2 k_x V_u^T V_s (N, 3) and -T_zx^T 2 k_x V_u^T (N, N), the same for y, and
    #: -2 beta T_f^T D^T (M, M) for both axes
    state_x: FloatArray
    state_y: FloatArray
    reference_x: FloatArray
    reference_y: FloatArray
    foot_target: FloatArray

    def to_x(self, v: FloatArray) -> FloatArray:
        """x = T v (n,), or (n, p) for columns v."""
        x = np.empty_like(v)
        if v.ndim == 1 and not self.layout.with_yaw:  # two-stage: compiled
            to_decision(np.ascontiguousarray(v), self.blocks[0][1], self.blocks[1][1], self.foot, x)
            return x
        for sl, t in self.blocks:
            x[sl] = t @ v[sl]
        return x

    def linear(self, q: FloatArray) -> FloatArray:
        """f = T^T q (n,) or (n, p)."""
        f = np.empty_like(q)
        for sl, t in self.blocks:
            f[sl] = t.T @ q[sl]
        return f

    def right(self, a: FloatArray) -> FloatArray:
        """A T for rows ``a`` (r, n)."""
        out = np.empty_like(a)
        for sl, t in self.blocks:
            out[:, sl] = a[:, sl] @ t
        return out


def _touched(shape: tuple[int, int]) -> FloatArray:
    """A zero array whose pages are written now (``np.zeros`` maps them lazily: the first
    cycle writing them would take the page faults)."""
    out = np.empty(shape)
    out.fill(0.0)
    return out


def _inverse_factor(h: FloatArray) -> FloatArray:
    """T = R^-1 for H = R^T R (R upper triangular; T upper triangular)."""
    lower = np.linalg.cholesky(h)  # H = L L^T, R = L^T
    inv_l = scipy.linalg.solve_triangular(lower, np.eye(len(h)), lower=True)
    return np.ascontiguousarray(inv_l.T)


@dataclass(frozen=True)
class _DataMap:
    """The cycle's QP data as affine functions of theta (:meth:`FastSolver._theta`), for one
    workspace and one omega, the constant term as a last column: ``f = F [theta; 1]`` (LDP
    linear term), ``lower = BL [theta; 1]``, ``upper = BU [theta; 1]``."""

    omega: float
    f: FloatArray  # (n, p + 1)
    lower: FloatArray  # (m, p + 1)
    upper: FloatArray  # (m, p + 1)


@dataclass(frozen=True)
class _AffineSolution:
    """For one active set and one :class:`_DataMap`: ``v = S theta + s0`` stacks the solution x
    (first n rows), the slacks ``upper - A x`` and ``A x - lower`` and the signed multipliers
    (scaled by the primal/dual tolerance ratio); the active set is optimal iff every row after
    the first n is >= -tolerance. One matrix-vector product per cycle."""

    data: _DataMap
    s: FloatArray  # (n + 2m + |W|, p)
    s0: FloatArray
    n: int


@dataclass
class _Workspace:
    """What is kept of one phase offset (mutable: the solver's workspace, not a value): the
    horizon pattern, the yaws it was built for (``key``), the bound buffers (shared by the
    workspaces of the same row count, :meth:`FastSolver._row_arrays`: a cycle writes them
    before it reads them), the last optimal active set and its affine solution map."""

    layout: DecisionLayout
    transform: _Transform
    key: tuple[float, ...]
    d: FloatArray
    n_rows: int
    lower: FloatArray = field(repr=False)
    upper: FloatArray = field(repr=False)
    sense: NDArray[np.int32] = field(repr=False)
    equality: NDArray[np.bool_] = field(repr=False)
    cos: FloatArray = field(repr=False)
    sin: FloatArray = field(repr=False)
    active: FloatArray | None = None  # last optimal active set (+1/-1/0 per row)
    data_map: _DataMap | None = None
    affine: _AffineSolution | None = None
    rebuilds: int = 0  # times this offset's workspace was rebuilt for new yaws
    confirmed: bool = False  # ``active`` was optimal again on a later visit (affine map pays)
    #: the compiled repair's form of M (its ZMP rows and its other rows), built on first use
    rows: tuple[ZmpRows, FloatArray] | None = field(default=None, repr=False)
    #: the parts of the ZMP rows that do not depend on the yaws, kept when the yaws rebuild
    #: the workspace: W_free, U = W_free T_f and the Gram matrices Z_x Z_x^T + U U^T and
    #: Z_y Z_y^T + U U^T
    yaw_free: tuple[FloatArray, FloatArray, FloatArray, FloatArray] | None = field(
        default=None, repr=False
    )


@dataclass(frozen=True)
class SolveResult:
    """Outcome of one fast solve: the decision vector (None on failure) and DAQP's exit flag
    (1 when an active-set check proved the optimum) and iterations."""

    x: FloatArray | None
    exitflag: int
    iterations: int


#: the half-plane arguments of :func:`.cycle_data_kernel.other_rows` without half-planes
_NO_PLANE_STEPS = np.zeros(0, dtype=np.int64)
_NO_PLANE_NORMALS = np.zeros((0, 2))

#: Per parameter set (and stability rows), what every generator of this process shares: the
#: changes of variables (immutable) and the optimal active set of the first cycle from rest.
_PREPARED: dict[tuple[MpcParameters, bytes], _Prepared] = {}


@dataclass
class _Prepared:
    transforms: dict[tuple[DecisionLayout, bytes], _Transform]
    initial_active: tuple[FloatArray, int, int] | None = None


class FastSolver:
    """Cached, warm-started solver of the position stage (see the module docstring).

    Args:
        params: the parameter set (its formulation selects the constraint set).
        pred: prediction matrices for ``params``.
        stability_row: weights of the stability constraint (eq. 3.15) for the tail, (N,) for
            both axes or (2, N) per axis.
        clock: the gait clock; when given, the change of variables of every horizon pattern
            it produces is computed here (the build time is :attr:`build_time`), so that no
            cycle computes one.
    """

    def __init__(
        self,
        params: MpcParameters,
        pred: Prediction,
        stability_row: FloatArray,
        clock: GaitClock | None = None,
    ):
        started = time.perf_counter()
        self._params = params
        self._pred = pred
        self._rows = self._rows_of(stability_row, params)
        self._single = params.formulation is Formulation.SINGLE_STAGE
        self._stability = params.formulation is not Formulation.STANDARD
        self._spaces: dict[int, _Workspace] = {}
        key = (params, np.ascontiguousarray(self._rows_of(stability_row, params)).tobytes())
        prepared = _PREPARED.get(key)
        if prepared is None:
            prepared = _Prepared({})
            if len(_PREPARED) < 64:  # a bounded cache (parameter sweeps build many sets)
                _PREPARED[key] = prepared
        self._prepared = prepared
        self._transforms = prepared.transforms
        self._seeded = False
        self._scratch: dict[tuple[int, int], FloatArray] = {}
        self._scratch_owner: dict[tuple[int, int], tuple[int, tuple[float, ...]]] = {}
        #: the change of variables and D per footstep pattern (:meth:`_transform_for`)
        self._patterns: dict[tuple[int, bytes], tuple[_Transform, FloatArray]] = {}
        #: bound, sense and equality arrays per (rows, half-planes) (:meth:`_row_arrays`)
        self._rows_of_shape: dict[
            tuple[int, int], tuple[FloatArray, FloatArray, NDArray[np.int32], NDArray[np.bool_]]
        ] = {}
        #: scratch arrays of the compiled repair per (rows, other rows) of M: (factor, columns)
        self._repair_work: dict[tuple[int, ...], tuple[FloatArray, FloatArray]] = {}
        #: cycles solved by a cached or shifted active set / by DAQP (diagnostics)
        self.cached_solves = 0
        self.daqp_solves = 0
        #: the path of the last :meth:`solve`
        self.last_path = SolvePath.FAILED
        self._last_active: tuple[FloatArray, int, int] | None = None
        n = params.n_samples
        vu = pred.vel_u
        self._qx_state = 2.0 * params.k_x * vu.T @ pred.vel_s  # (N, 3)
        self._qy_state = 2.0 * params.k_y * vu.T @ pred.vel_s
        self._qx_ref = -2.0 * params.k_x * vu.T  # (N, N)
        self._qy_ref = -2.0 * params.k_y * vu.T
        self._zero_theta = np.zeros(n)
        self._times = np.arange(1, n + 1, dtype=float) * params.delta
        self._same_k = params.k_x == params.k_y
        self._zmp_half = (
            reduced_zmp_half_sides(params)
            if self._single
            else (0.5 * params.zmp_box_x, 0.5 * params.zmp_box_y)
        )
        #: the scalars of :func:`.cycle_data_kernel.cycle_data`, at its named positions
        scalars = np.zeros(N_SCALARS)
        scalars[ETA], scalars[LATERAL] = params.eta, params.lateral_distance
        scalars[HALF_X], scalars[HALF_Y] = self._zmp_half
        scalars[FEASIBILITY_X], scalars[FEASIBILITY_Y] = params.feasibility_x, params.feasibility_y
        self._scalars = scalars  # the stance widening is the stage input's, set per cycle
        if clock is not None:
            self.prepare(clock)
        #: time spent building the solver (s), the prepared patterns included
        self.build_time = time.perf_counter() - started

    @staticmethod
    def _rows_of(stability_row: FloatArray, params: MpcParameters) -> FloatArray:
        return np.broadcast_to(stability_row, (2, params.n_samples))

    @property
    def initial_active(self) -> tuple[FloatArray, int, int] | None:
        """The optimal active set of the first cycle from rest (pattern, first footstep,
        number of footsteps), shared by the generators of this parameter set (None until
        one was computed: :meth:`keep_initial_active`)."""
        return self._prepared.initial_active

    def keep_initial_active(self) -> None:
        """Keep the last cycle's active set as :attr:`initial_active` for every generator of
        this parameter set."""
        self._prepared.initial_active = self._last_active

    def seed(self, active: tuple[FloatArray, int, int]) -> None:
        """Start the next cycle's guess from ``active``, taken as that cycle's own (not
        shifted): the first cycle of a generator starts from :attr:`initial_active`."""
        self._last_active = active
        self._seeded = True

    def reset(self) -> None:
        """Drop every cached workspace (the prepared changes of variables are kept)."""
        self._spaces.clear()
        self._scratch_owner.clear()
        self._last_active = None
        self._seeded = False

    def prepare(self, clock: GaitClock) -> None:
        """Compute the change of variables of every horizon pattern of ``clock`` (one per
        distinct M and footstep-predecessor pattern) and allocate the scratch buffers."""
        for sample in range(clock.n_initial + 2 * clock.n_step):
            structure = horizon_structure(clock, sample)
            tr, _ = self._transform_for(structure)
            n_rows = self._row_count(tr.layout, structure.n_free, 0)
            self._buffer(n_rows, tr.layout.size).fill(0.0)  # touch its pages now
            self._work(n_rows, n_rows - 2 * tr.layout.n_samples)

    # ----------------------------------------------------------------------------------------
    def _transform_for(self, structure: HorizonStructure) -> tuple[_Transform, FloatArray]:
        """The change of variables of ``structure``'s pattern and its footstep difference
        operator D (M, M), from the pattern's key (number of fixed footsteps, predecessors)."""
        n_fixed = len(structure.fixed)
        pattern = (n_fixed, structure.previous.tobytes())
        found = self._patterns.get(pattern)
        if found is not None:
            return found
        m = structure.n_free
        d = np.eye(m)
        for j in range(m):
            if structure.previous[j] >= n_fixed:
                d[j, structure.previous[j] - n_fixed] = -1.0
        layout = DecisionLayout(self._params.n_samples, m, with_yaw=self._single)
        key = (layout, d.tobytes())
        tr = self._transforms.get(key)
        if tr is None:
            tr = self._build_transform(layout, d)
            self._transforms[key] = tr
        d.setflags(write=False)
        self._patterns[pattern] = (tr, d)
        return tr, d

    def _build_transform(self, layout: DecisionLayout, d: FloatArray) -> _Transform:
        h = cost_hessian(self._params, self._pred, layout, d)
        groups = [layout.zmp_velocity_x, layout.zmp_velocity_y, layout.footstep_x]
        groups.append(layout.footstep_y)
        if layout.with_yaw:
            groups.append(layout.footstep_yaw)
        blocks = [(sl, _inverse_factor(h[sl, sl])) for sl in groups if sl.stop > sl.start]
        assert np.count_nonzero(h) == sum(np.count_nonzero(h[sl, sl]) for sl, _ in blocks), (
            "the Hessian must be block diagonal over the layout's groups"
        )
        t = {sl.start: b for sl, b in blocks}
        zu = self._pred.zmp_u
        tzx, tzy = t[layout.zmp_velocity_x.start], t[layout.zmp_velocity_y.start]
        foot = t.get(layout.footstep_x.start, np.zeros((0, 0)))
        zmp_x, zmp_y = np.ascontiguousarray(zu @ tzx), np.ascontiguousarray(zu @ tzy)
        scale = -2.0 * self._params.footstep_cost_weight
        return _Transform(
            layout,
            tuple(blocks),
            zmp_x,
            zmp_y,
            zmp_x @ zmp_x.T,
            zmp_y @ zmp_y.T,
            foot,
            self._rows[0] @ tzx,
            self._rows[1] @ tzy,
            np.eye(layout.size),
            np.ascontiguousarray(tzx.T @ self._qx_state),
            np.ascontiguousarray(tzy.T @ self._qy_state),
            np.ascontiguousarray(tzx.T @ self._qx_ref),
            np.ascontiguousarray(tzy.T @ self._qy_ref),
            np.ascontiguousarray(scale * foot.T @ d.T),
        )

    def _row_count(self, layout: DecisionLayout, m: int, n_planes: int) -> int:
        kin = (3 if self._single else 2) * m
        return 2 * layout.n_samples + kin + (2 if self._stability else 0) + n_planes

    def _work(self, n_rows: int, n_other: int) -> tuple[FloatArray, FloatArray]:
        """The compiled repair's scratch arrays for M of n_rows rows, n_other of them not ZMP
        rows: the Cholesky factor (n_rows, n_rows) and the Gram columns of the other rows
        (n_other, n_rows), pages written."""
        work = self._repair_work.get((n_rows, n_other))
        if work is None:
            work = (_touched((n_rows, n_rows)), _touched((n_other, n_rows)))
            self._repair_work[(n_rows, n_other)] = work
        return work

    def _buffer(self, n_rows: int, size: int) -> FloatArray:
        buf = self._scratch.get((n_rows, size))
        if buf is None:
            buf = np.zeros((n_rows, size))
            self._scratch[(n_rows, size)] = buf
        return buf

    # ----------------------------------------------------------------------------------------
    def _matrix(self, offset: int, space: _Workspace, inp: StageInput) -> FloatArray:
        """M = A T of ``space`` (in the scratch buffer of its shape), for DAQP: the ZMP rows by
        row scaling of the prepared products, the others from :meth:`_kernel_rows`."""
        shape = (space.n_rows, space.layout.size)
        out = self._buffer(*shape)
        owner = (offset, space.key)
        if self._scratch_owner.get(shape) == owner:
            return out
        self._scratch_owner[shape] = owner
        return self._build_matrix(space, inp, out)

    def _build_matrix(self, space: _Workspace, inp: StageInput, out: FloatArray) -> FloatArray:
        """Write M of ``space`` into ``out`` (n_rows, n)."""
        layout, tr = space.layout, space.transform
        zmp, other = self._kernel_rows(space, inp)
        theta = np.arctan2(space.sin, space.cos)
        zmp_rows(layout, tr.zmp_x, tr.zmp_y, zmp.weights, theta, out=out[: 2 * layout.n_samples])
        out[2 * layout.n_samples :] = other
        return out

    def _kernel_rows(self, space: _Workspace, inp: StageInput) -> tuple[ZmpRows, FloatArray]:
        """M of ``space`` in the compiled repair's form (built once per workspace): its ZMP
        rows (the prepared products and their Gram matrices, the footstep weights
        U = W_free T_f, the box yaws' cos and sin) and its other rows (kinematic, stability,
        half-planes), (n_rows - 2N, n)."""
        if space.rows is not None:
            return space.rows
        layout, tr = space.layout, space.transform
        other = np.empty((space.n_rows - 2 * layout.n_samples, layout.size))
        if self._single:
            other[:] = 0.0
            kin = single_kinematic_matrix(self._params, layout, inp)
            n_kin = kin.shape[0]
            other[:n_kin] = tr.right(kin)
            r = n_kin
            if self._stability:
                other[r, layout.zmp_velocity_x] = tr.row_x
                other[r + 1, layout.zmp_velocity_y] = tr.row_y
                r += 2
            if inp.half_planes:
                other[r:] = tr.right(half_plane_rows(layout, inp.half_planes)[0])
        else:
            planes = inp.half_planes
            structure = inp.structure
            other_rows(
                structure.previous, len(structure.fixed), inp.yaws, tr.foot, tr.row_x,
                tr.row_y, self._stability,
                np.array([plane.footstep for plane in planes], dtype=np.int64)
                if planes else _NO_PLANE_STEPS,
                np.array([plane.normal for plane in planes]) if planes else _NO_PLANE_NORMALS,
                layout.n_samples, other,
            )  # fmt: skip
        w_free = inp.structure.weight_free
        kept = space.yaw_free
        if kept is None or not (kept[0] is w_free or np.array_equal(kept[0], w_free)):
            weights = np.ascontiguousarray(w_free @ tr.foot)
            feet = weights @ weights.T
            kept = space.yaw_free = (w_free, weights, tr.gram_x + feet, tr.gram_y + feet)
        _, weights, gram_x, gram_y = kept
        zmp = ZmpRows(tr.zmp_x, tr.zmp_y, gram_x, gram_y, weights, space.cos, space.sin)
        space.rows = (zmp, other)
        return space.rows

    def _key(self, inp: StageInput) -> tuple[float, ...]:
        planes = tuple(
            float(v) for p in inp.half_planes for v in (p.footstep, p.normal[0], p.normal[1])
        )
        if self._single:
            return (*inp.free_sides.tolist(), -1.0, *planes)
        return (*inp.yaws.tolist(), -1.0, *planes)

    def _workspace(self, offset: int, inp: StageInput) -> _Workspace:
        """The workspace of ``offset`` for ``inp``'s yaws (rebuilt when they changed)."""
        key = self._key(inp)
        space = self._spaces.get(offset)
        if space is not None and space.key == key:
            return space
        theta = self._zero_theta if self._single else box_yaws(inp)
        tr, d = self._transform_for(inp.structure)
        layout = tr.layout
        n_rows = self._row_count(layout, inp.structure.n_free, len(inp.half_planes))
        lower, upper, sense, equality = self._row_arrays(n_rows, len(inp.half_planes))
        rebuilds = 0 if space is None else space.rebuilds + 1
        yaw_free = space.yaw_free if space is not None and space.transform is tr else None
        space = _Workspace(
            layout,
            tr,
            key,
            d,
            n_rows,
            lower,
            upper,
            sense,
            equality,
            np.cos(theta),
            np.sin(theta),
            rebuilds=rebuilds,
            yaw_free=yaw_free,
        )
        self._spaces[offset] = space
        return space

    def _row_arrays(
        self, n_rows: int, n_planes: int
    ) -> tuple[FloatArray, FloatArray, NDArray[np.int32], NDArray[np.bool_]]:
        """Per row count: the bound arrays (scratch: every cycle writes them before it reads
        them) and DAQP's row senses with the equality mask (the stability rows; never
        written: numba and DAQP take them as writable buffers), shared by the workspaces of
        that shape."""
        arrays = self._rows_of_shape.get((n_rows, n_planes))
        if arrays is None:
            sense = np.zeros(n_rows, dtype=np.int32)
            n_eq = 2 if self._stability else 0
            first_eq = n_rows - n_eq - n_planes
            sense[first_eq : first_eq + n_eq] = _SENSE_EQUALITY
            equality = sense == _SENSE_EQUALITY
            arrays = (np.full(n_rows, -_INF), np.full(n_rows, _INF), sense, equality)
            self._rows_of_shape[(n_rows, n_planes)] = arrays
        return arrays

    def _shifted_active(self, inp: StageInput, space: _Workspace) -> FloatArray | None:
        """The previous cycle's active set (+1 upper, -1 lower, 0 inactive per row) moved to
        this cycle's rows: ZMP rows one sample earlier (the entering sample as the one before
        it), footstep rows by the footsteps that touched down since; None without a previous
        cycle."""
        last = self._last_active
        if last is None:
            return None
        pattern, first_prev, m_prev = last
        if self._seeded:  # a seed is this cycle's own guess: no shift
            self._seeded = False
            if pattern.size == space.n_rows:
                out = pattern.copy()
                out[space.equality] = 1.0
                return out
        out = np.empty(space.n_rows)
        first = inp.structure.step + inp.structure.free[0]
        shift_active(
            pattern, self._params.n_samples, 3 if self._single else 2, m_prev,
            space.layout.n_footsteps, first - first_prev, out,
        )  # fmt: skip
        out[space.equality] = 1.0
        return out

    def _remember(self, inp: StageInput, space: _Workspace, active: FloatArray) -> None:
        first = inp.structure.step + inp.structure.free[0]
        self._last_active = (active, first, space.layout.n_footsteps)

    # ----------------------------------------------------------------------------------------
    def solve(self, offset: int, inp: StageInput) -> tuple[SolveResult, DecisionLayout]:
        """Solve the position stage of ``inp``; ``offset`` is the phase-offset cache key
        (:meth:`GaitClock.offset_key`). The fallback order is in the module docstring."""
        # left and right steps mirror each other's active sets (and, in the single stage, the
        # translated regions depend on the sides): one workspace per side of the next footstep
        offset = 2 * offset + (1 if inp.free_sides[0] > 0 else 0)
        space = self._workspace(offset, inp)
        layout = space.layout
        tr = space.transform
        theta = self._theta(inp)
        active = space.active
        if theta is not None and active is not None and space.confirmed:
            # 0. affine map of the cached active set, once that set has held on a revisit
            affine = space.affine
            if affine is None or affine.data.omega != inp.omega:
                affine = self._affine(space, inp)
            if affine is not None:
                v = affine.s @ theta
                v += affine.s0
                if v[affine.n :].min() >= -_PRIMAL_TOL:
                    self.cached_solves += 1
                    self.last_path = SolvePath.AFFINE
                    self._remember(inp, space, active)
                    return SolveResult(v[: affine.n], 1, 0), layout
            active = None  # the same active set would fail the explicit check too
            space.confirmed = False
        f, lower, upper = self._cycle_data(space, inp, theta)
        shifted = self._shifted_active(inp, space)
        guess = shifted if shifted is not None else active
        if guess is not None:
            # 1./2. the previous cycle's active set shifted by one sample (or, without a
            # previous cycle, the workspace's own), repaired and checked; when it ends on the
            # workspace's cached active set, that set is confirmed (its affine map pays)
            v_found, pattern = self._repair(space, inp, guess, f, lower, upper)
            if v_found is not None:
                self.cached_solves += 1
                if active is not None and np.array_equal(pattern, active):
                    self.last_path = SolvePath.CACHED
                    space.confirmed = True
                    self._remember(inp, space, active)
                else:
                    self.last_path = SolvePath.SHIFTED
                    self._adopt(space, inp, pattern)
                return SolveResult(tr.to_x(v_found), 1, 0), layout
            shifted = pattern
        # 3. DAQP (identity Hessian: the LDP), its working set started from the repaired one
        a = self._matrix(offset, space, inp)
        v_daqp, exitflag, iterations, lam = self._daqp(a, space, f, shifted)
        self.daqp_solves += 1
        if v_daqp is None:
            self.last_path = SolvePath.FAILED
            return SolveResult(None, exitflag, iterations), layout
        self.last_path = SolvePath.DAQP
        pattern = np.sign(lam)
        pattern[space.equality] = 1.0
        # DAQP stops at its primal tolerance (rows violated by ~1e-7 may be left out of its
        # active set): the KKT solution of that active set, repaired, is the exact optimum
        # when it passes the same check as the other paths
        v_polished, polished = self._repair(space, inp, pattern, f, space.lower, space.upper)
        if v_polished is not None:
            v_daqp, pattern = v_polished, polished
        self._adopt(space, inp, pattern)
        return SolveResult(tr.to_x(v_daqp), exitflag, iterations), layout

    def _adopt(self, space: _Workspace, inp: StageInput, active: FloatArray) -> None:
        """Keep ``active`` as the workspace's optimal active set (its affine map is built
        once the set is optimal again on a later visit)."""
        space.active = active
        space.affine = None
        space.confirmed = False
        self._remember(inp, space, active)

    def _repair(
        self,
        space: _Workspace,
        inp: StageInput,
        guess: FloatArray,
        f: FloatArray,
        lower: FloatArray,
        upper: FloatArray,
    ) -> tuple[FloatArray | None, FloatArray]:
        """Primal-dual active-set steps from ``guess`` (+1/-1/0 per row), compiled
        (:mod:`.active_set_kernel`): solve the equality-constrained LDP on the working set,
        drop the rows whose multipliers have the wrong sign, add the violated rows; at most
        :data:`_REPAIR_STEPS` times. Returns (v, active set) when the optimality check passes
        (exact), else (None, the last working set: DAQP's start)."""
        zmp, other = self._kernel_rows(space, inp)
        factor, columns = self._work(space.n_rows, other.shape[0])
        status, _, v, pattern = repair(
            zmp, other, space.equality, guess, f, lower, upper,
            max_steps=_REPAIR_STEPS, primal_tol=_PRIMAL_TOL, dual_tol=_DUAL_TOL,
            work_factor=factor, work_columns=columns,
        )  # fmt: skip
        if status == OPTIMAL:
            return v, pattern
        return None, pattern

    def _daqp(
        self, a: FloatArray, space: _Workspace, f: FloatArray, start: FloatArray | None
    ) -> tuple[FloatArray | None, int, int, FloatArray]:
        """Solve the LDP with DAQP (identity Hessian), from the working set ``start``."""
        model = daqp.Model()
        tr = space.transform
        args = (tr.identity, f, a, space.upper, space.lower, space.sense)
        if start is not None:
            model.setup(*args, dual_start=start)
        else:
            model.setup(*args)
        v, _, exitflag, info = model.solve()
        iterations = int(info["iterations"])
        if exitflag < 1:
            return None, int(exitflag), iterations, np.zeros(0)
        return np.asarray(v), int(exitflag), iterations, np.asarray(info["lam"])

    def _theta(self, inp: StageInput) -> FloatArray | None:
        """The cycle's data that the QP depends on affinely, for a fixed workspace and omega:
        ``(state (6), fixed footsteps (2F), v_x, v_y, tail (2))``; None when the input has
        extra constraints, is single-stage, or does not say which (v_x, v_y) built it."""
        if self._single or inp.half_planes or inp.planar_velocity is None:
            return None
        return np.concatenate(
            (inp.state.ravel(), inp.fixed_positions.ravel(), inp.planar_velocity, inp.tail)
        )

    def _affine(self, space: _Workspace, inp: StageInput) -> _AffineSolution | None:
        """The affine solution of the workspace's active set for ``inp.omega`` (its data map
        built or reused), kept in the workspace; None if the active set is degenerate."""
        assert space.active is not None
        data = space.data_map
        tr = space.transform
        if data is None or data.omega != inp.omega:
            qm, q0, bl, l0, bu, u0 = self.data_map(space, inp)
            f = np.ascontiguousarray(tr.linear(np.column_stack((qm, q0))))
            data = _DataMap(inp.omega, f, np.column_stack((bl, l0)), np.column_stack((bu, u0)))
            space.data_map = data
        zmp, other = self._kernel_rows(space, inp)
        factor, columns = self._work(space.n_rows, other.shape[0])
        found = affine_map(
            zmp, other, space.equality, space.active, data.f, data.lower, data.upper,
            work_factor=factor, work_columns=columns,
        )  # fmt: skip
        if found is None:
            return None
        v, mv, lam, rows, upper_side = found
        sign = np.where(space.equality[rows], 0.0, np.where(upper_side, 1.0, -1.0))
        scale = _PRIMAL_TOL / _DUAL_TOL
        full = np.vstack(
            (tr.to_x(v), data.upper - mv, mv - data.lower, (scale * sign)[:, None] * lam)
        )
        affine = _AffineSolution(data, np.ascontiguousarray(full[:, :-1]), full[:, -1], len(v))
        space.affine = affine
        return affine

    def _probe(self, inp: StageInput, theta: FloatArray) -> StageInput:
        """``inp`` with the data of ``theta`` (the generator's construction of the velocity
        reference and the nominal steps, see :meth:`IsMpc.stage_input`)."""
        params = self._params
        n_fixed = len(inp.structure.fixed)
        vx, vy = theta[6 + 2 * n_fixed], theta[7 + 2 * n_fixed]
        ang = inp.omega * self._times
        ca, sa = np.cos(ang), np.sin(ang)
        vref = np.stack([vx * ca - vy * sa, vx * sa + vy * ca], axis=1)
        nominal = np.empty((inp.structure.n_free, 2))
        nominal[:, 0] = vx * params.step_duration
        nominal[:, 1] = inp.free_sides * params.lateral_distance + vy * params.step_duration
        return replace(
            inp,
            state=theta[:6].reshape(2, 3),
            fixed_positions=theta[6 : 6 + 2 * n_fixed].reshape(n_fixed, 2),
            velocity_reference=vref,
            nominal_steps=nominal,
            tail=theta[8 + 2 * n_fixed :],
            planar_velocity=theta[6 + 2 * n_fixed : 8 + 2 * n_fixed],
        )

    def data_map(
        self, space: _Workspace, inp: StageInput
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """(Q, q0, BL, l0, BU, u0): q, lower and upper of :meth:`_data` as affine functions of
        :meth:`_theta` for the workspace's yaws and ``inp.omega``, written out from eq.
        3.12-3.15 and the regularisation (two-stage only; tested against :meth:`_data`)."""
        params = self._params
        layout = space.layout
        n, m = layout.n_samples, layout.n_footsteps
        structure = inp.structure
        n_fixed = len(structure.fixed)
        p = 10 + 2 * n_fixed
        iv = 6 + 2 * n_fixed  # index of v_x in theta
        qm = np.zeros((layout.size, p))
        q0 = np.zeros(layout.size)
        zx, zy = layout.zmp_velocity_x, layout.zmp_velocity_y
        qm[zx, 0:3] = self._qx_state
        qm[zy, 3:6] = self._qy_state
        ang = inp.omega * self._times
        ca, sa = np.cos(ang), np.sin(ang)
        qm[zx, iv] = self._qx_ref @ ca
        qm[zx, iv + 1] = -(self._qx_ref @ sa)
        qm[zy, iv] = self._qy_ref @ sa
        qm[zy, iv + 1] = self._qy_ref @ ca
        # regularisation target e_j = R(theta_p) d_j^nom + f_p (fixed p), see qp.py
        ts, ell = params.step_duration, params.lateral_distance
        ex, ey = np.zeros((m, p)), np.zeros((m, p))
        ex0, ey0 = np.zeros(m), np.zeros(m)
        for j, prev in enumerate(structure.previous.tolist()):
            c, s = np.cos(inp.yaws[prev]), np.sin(inp.yaws[prev])
            side = float(inp.free_sides[j]) * ell
            ex[j, iv], ex[j, iv + 1], ex0[j] = c * ts, -s * ts, -s * side
            ey[j, iv], ey[j, iv + 1], ey0[j] = s * ts, c * ts, c * side
            if prev < n_fixed:
                ex[j, 6 + 2 * prev] = 1.0
                ey[j, 7 + 2 * prev] = 1.0
        scale = -2.0 * params.footstep_cost_weight
        dt = space.d.T
        qm[layout.footstep_x] = scale * dt @ ex
        qm[layout.footstep_y] = scale * dt @ ey
        q0[layout.footstep_x] = scale * dt @ ex0
        q0[layout.footstep_y] = scale * dt @ ey0
        rows = space.n_rows
        bm = np.zeros((rows, p))
        l0, u0 = np.zeros(rows), np.zeros(rows)
        # ZMP rows (eq. 3.13): bound = +-h - R_i^T (x_z - W_fixed f_fixed)
        c, s = space.cos, space.sin
        wf = structure.weight_fixed
        bm[:n, 2], bm[:n, 5] = -c, -s
        bm[n : 2 * n, 2], bm[n : 2 * n, 5] = s, -c
        for k in range(n_fixed):
            bm[:n, 6 + 2 * k] = c * wf[:, k]
            bm[:n, 7 + 2 * k] = s * wf[:, k]
            bm[n : 2 * n, 6 + 2 * k] = -s * wf[:, k]
            bm[n : 2 * n, 7 + 2 * k] = c * wf[:, k]
        hx, hy = self._zmp_half
        hys = np.where(structure.in_stance, hy + inp.stance_half_width, hy)
        hxs = np.where(structure.in_stance, hx + inp.stance_half_length, hx)
        l0[:n], u0[:n] = -hxs, hxs
        l0[n : 2 * n], u0[n : 2 * n] = -hys, hys
        # kinematic rows (eq. 3.14), fixed predecessors on the right-hand side
        r = 2 * n
        for j, prev in enumerate(structure.previous.tolist()):
            centre = float(inp.free_sides[j]) * params.lateral_distance
            l0[r + j], u0[r + j] = -params.feasibility_x, params.feasibility_x
            l0[r + m + j] = centre - params.feasibility_y
            u0[r + m + j] = centre + params.feasibility_y
            if prev < n_fixed:
                c1, s1 = np.cos(inp.yaws[prev]), np.sin(inp.yaws[prev])
                bm[r + j, 6 + 2 * prev], bm[r + j, 7 + 2 * prev] = c1, s1
                bm[r + m + j, 6 + 2 * prev], bm[r + m + j, 7 + 2 * prev] = -s1, c1
        r += 2 * m
        if self._stability:  # eq. 3.15: x_c + x_c'/eta - x_z - tail
            for axis in range(2):
                bm[r + axis, 3 * axis : 3 * axis + 3] = (1.0, 1.0 / params.eta, -1.0)
                bm[r + axis, 8 + 2 * n_fixed + axis] = -1.0
        return qm, q0, bm, l0, bm, u0

    def _cycle_data(
        self, space: _Workspace, inp: StageInput, theta: FloatArray | None
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The LDP's f and the bounds of ``inp`` (written into the workspace's bound arrays):
        three products with the workspace's data map when it has one for ``inp.omega``
        (:meth:`data_map`, equal to :meth:`_data` to rounding), else the compiled
        :meth:`_compiled_data` (two-stage) or :meth:`_data` (single stage)."""
        data = space.data_map
        if theta is None or data is None or data.omega != inp.omega:
            if self._single:
                q, lower, upper = self._data(space, inp)
                return space.transform.linear(q), lower, upper
            return self._compiled_data(space, inp)
        p = theta.size
        np.matmul(data.lower[:, :p], theta, out=space.lower)
        space.lower += data.lower[:, p]
        np.matmul(data.upper[:, :p], theta, out=space.upper)
        space.upper += data.upper[:, p]
        return data.f[:, :p] @ theta + data.f[:, p], space.lower, space.upper

    def _compiled_data(
        self, space: _Workspace, inp: StageInput
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """f and the bounds of a two-stage ``inp`` (the workspace's bound arrays written), by
        the compiled :func:`.cycle_data_kernel.cycle_data`: equal to :meth:`_data` and
        ``_Transform.linear`` to rounding."""
        tr, structure = space.transform, inp.structure
        f = np.empty(space.layout.size)
        lower, upper = space.lower, space.upper
        self._scalars[STANCE_HALF_WIDTH] = inp.stance_half_width
        self._scalars[STANCE_HALF_LENGTH] = inp.stance_half_length
        cycle_data(
            inp.state, inp.tail, self._scalars, self._stability, structure.weight_fixed,
            inp.fixed_positions, space.cos, space.sin, structure.in_stance, structure.previous,
            len(structure.fixed), inp.yaws, inp.free_sides, tr.state_x, tr.state_y,
            tr.reference_x, tr.reference_y, inp.velocity_reference, inp.nominal_steps,
            tr.foot_target, f, lower, upper,
        )  # fmt: skip
        r = space.n_rows - len(inp.half_planes)
        for plane in inp.half_planes:
            lower[r] = float(plane.normal @ plane.point)
            r += 1
        return f, lower, upper

    def _data(
        self, space: _Workspace, inp: StageInput
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """q and the bounds of ``inp`` in the workspace (its bound arrays are overwritten)."""
        params = self._params
        layout = space.layout
        n = layout.n_samples
        lower, upper = space.lower, space.upper
        # ZMP bounds (eq. 3.13) with the cached cos/sin of the box yaws
        fixed_c = inp.structure.weight_fixed @ inp.fixed_positions
        px = inp.state[0, 2] - fixed_c[:, 0]
        py = inp.state[1, 2] - fixed_c[:, 1]
        c, sn = space.cos, space.sin
        hx, hy = self._zmp_half
        stance = inp.structure.in_stance
        lx = c * px + sn * py
        ly = c * py - sn * px
        if stance[0]:
            hxs = np.where(stance, hx + inp.stance_half_length, hx)
            np.subtract(hxs, lx, out=upper[:n])
            np.subtract(-hxs, lx, out=lower[:n])
            hys = np.where(stance, hy + inp.stance_half_width, hy)
            np.subtract(hys, ly, out=upper[n : 2 * n])
            np.subtract(-hys, ly, out=lower[n : 2 * n])
        else:
            np.subtract(hx, lx, out=upper[:n])
            np.subtract(-hx, lx, out=lower[:n])
            np.subtract(hy, ly, out=upper[n : 2 * n])
            np.subtract(-hy, ly, out=lower[n : 2 * n])
        r = 2 * n
        if self._single:
            kl, ku = single_kinematic_bounds(params, layout, inp)
        else:
            kl, ku = kinematic_bounds(params, inp, layout)
        lower[r : r + kl.size] = kl
        upper[r : r + kl.size] = ku
        r += kl.size
        if self._stability:
            rhs = stability_rhs(params.eta, inp)
            lower[r : r + 2] = rhs
            upper[r : r + 2] = rhs
            r += 2
        for plane in inp.half_planes:
            lower[r] = float(plane.normal @ plane.point)
            r += 1
        return self._linear(layout, inp, space.d), lower, upper

    def _linear(self, layout: DecisionLayout, inp: StageInput, d: FloatArray) -> FloatArray:
        params = self._params
        q = np.empty(layout.size)
        n, m = layout.n_samples, layout.n_footsteps
        v = inp.velocity_reference
        zq = q[: 2 * n].reshape(2, n)
        zq[0] = self._qx_state @ inp.state[0]
        zq[1] = self._qy_state @ inp.state[1]
        if self._same_k:
            zq += (self._qx_ref @ v).T
        else:
            zq[0] += self._qx_ref @ v[:, 0]
            zq[1] += self._qy_ref @ v[:, 1]
        e = regularisation_target(inp)
        q[2 * n : 2 * n + 2 * m] = ((-2.0 * params.footstep_cost_weight) * (d.T @ e)).T.reshape(-1)
        if layout.with_yaw:
            n_fixed = len(inp.structure.fixed)
            prev = inp.structure.previous
            e0 = np.where(prev < n_fixed, inp.yaws[prev], 0.0) + inp.omega * params.step_duration
            w = 2.0 * params.orientation_weight / params.step_duration**2
            q[layout.footstep_yaw] = -w * (d.T @ e0)
        return q
