"""The fast solver path of the position stage.

Structure exploited (thesis sec. 3.3, see docs/ismpc.md):

- The Hessian (eq. 3.12 plus the footstep regularisation) is block diagonal in x and y and does
  not depend on the state, the reference or the yaws: it only depends on the horizon pattern.
- In the planning frame (the support foot of the step in progress), the constraint matrix only
  depends on the horizon pattern (the phase offset within the step) and the footstep yaws
  relative to the support foot; the state, the fixed footsteps and the reference only move the
  bounds and the linear cost term. In a straight or a steady turning walk the relative yaws
  repeat every step.
- Each workspace also caches the KKT factorisation of the last optimal active set (range-space
  form, :class:`_ActiveSetKkt`); a new cycle first tries that active set: a few matrix-vector
  products and an optimality check (primal feasibility of every row, signs of the
  multipliers). If the check passes the result is the exact optimum; otherwise DAQP solves.
- For a fixed workspace, omega and active set the optimum is affine in the cycle's data theta
  = (state, fixed footsteps, v_x, v_y, tail) (:meth:`FastSolver._theta`): q and the bounds
  are affine in theta (their maps are probed once per workspace and omega, exactly, from the
  same bound/linear-term code), hence so are the KKT solution, the slacks of every row and the
  multipliers. :class:`_AffineSolution` stacks all three into one matrix: a cycle on a cached
  active set is one matrix-vector product and one comparison (no bounds or q assembled).
  Single-stage inputs and inputs with extra half-planes use the explicit check instead.
- So one DAQP workspace (:class:`daqp.Model`) is kept per phase offset, set up once with its
  Hessian factorised and its constraint matrix transformed; every cycle only the linear term
  and the bounds are updated. DAQP is a dual active-set method (exact); the workspace keeps
  the active set of its last solve. Workspaces are kept per phase offset *and* side of the next
  footstep, so that this is the same phase two steps (one gait period) earlier, the periodic
  shift of the current active set: the warm start. When the relative yaws change (a new omega, the
  first stage clipping, extra constraints), only the matrix of that phase is refreshed.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from coexistence.gait.ismpc import constraints, single_stage
from coexistence.gait.ismpc.layout import DecisionLayout
from coexistence.gait.ismpc.parameters import Formulation, MpcParameters
from coexistence.gait.ismpc.prediction import Prediction
from coexistence.gait.ismpc.problem import StageInput
from coexistence.gait.ismpc.qp import (
    cost_hessian,
    difference_operator,
    regularisation_target,
)

FloatArray = NDArray[np.float64]

_INF = 1e30
_SENSE_EQUALITY = 5  # DAQP: active + immutable
_PRIMAL_TOL = 1e-9  # m (or m/s): feasibility tolerance of the cached active-set check
_DUAL_TOL = 1e-10  # sign tolerance of the multipliers


def _factorise(space: _Workspace, lam: FloatArray) -> _ActiveSetKkt | None:
    """Factorise the KKT system of the active set given by DAQP's multipliers ``lam``."""
    active = (lam != 0.0) | space.equality
    rows = np.flatnonzero(active)
    if rows.size == 0:
        return None
    a_w = space.a[rows]
    g = space.hinv @ a_w.T
    try:
        k: FloatArray = np.asarray(np.linalg.inv(a_w @ g), dtype=np.float64)
    except np.linalg.LinAlgError:  # degenerate active set: let DAQP handle every cycle
        return None
    if not np.all(np.isfinite(k)):
        return None
    eq = space.equality[rows]
    upper_side = lam[rows] > 0.0
    sign = np.where(eq, 0.0, np.where(upper_side, 1.0, -1.0))
    return _ActiveSetKkt(rows, upper_side | eq, sign, g, k, space.a @ g)


@dataclass(frozen=True)
class _ActiveSetKkt:
    """KKT system of one active set W, factorised once (range-space form).

    With G = H^-1 A_W^T and K = (A_W G)^-1, the equality-constrained optimum for any (q, b) is
    ``lambda = -K (b_W + A_W H^-1 q)``, ``x = -H^-1 q - G lambda``; it is the QP optimum iff
    every row is feasible and the multipliers of the inequalities have the right sign.
    """

    rows: NDArray[np.int64]
    upper_side: NDArray[np.bool_]  # bound of each active row: upper (True) or lower
    sign: FloatArray  # +1 upper-active, -1 lower-active, 0 equality (free sign)
    g: FloatArray  # (n, |W|)
    k: FloatArray  # (|W|, |W|)
    ag: FloatArray  # A G, (m, |W|)


@dataclass(frozen=True)
class _DataMap:
    """The cycle's QP data as affine functions of theta (:meth:`FastSolver._theta`), for one
    workspace and one omega: ``q = Q theta + q0``, ``lower = BL theta + l0``, ``upper = BU theta
    + u0``; ``hq = H^-1 Q``, ``ahq = A H^-1 Q`` (and their constant parts)."""

    omega: float
    q: FloatArray  # (n, p)
    q0: FloatArray
    bl: FloatArray  # (m, p)
    l0: FloatArray
    bu: FloatArray
    u0: FloatArray
    hq: FloatArray  # (n, p)
    hq0: FloatArray
    ahq: FloatArray  # (m, p)
    ahq0: FloatArray


@dataclass(frozen=True)
class _AffineSolution:
    """For one active set and one :class:`_DataMap`: ``v = S theta + s0`` stacks the solution x
    (first n rows), the slacks ``upper - A x`` and ``A x - lower`` and the signed multipliers
    (scaled by the primal/dual tolerance ratio); the active set is optimal iff every row after
    the first n is >= -tolerance. One matrix-vector product per cycle."""

    kkt: _ActiveSetKkt
    data: _DataMap
    s: FloatArray  # (n + 2m + |W|, p)
    s0: FloatArray
    n: int


@dataclass
class _Workspace:
    """Cached data of one phase offset (mutable: the solver's workspace, not a value)."""

    layout: DecisionLayout
    model: object
    key: tuple[float, ...]
    d: FloatArray
    n_rows: int
    lower: FloatArray = field(repr=False)
    upper: FloatArray = field(repr=False)
    a: FloatArray = field(repr=False)
    hinv: FloatArray = field(repr=False)
    equality: NDArray[np.bool_] = field(repr=False)
    cos: FloatArray = field(repr=False, default_factory=lambda: np.zeros(0))
    sin: FloatArray = field(repr=False, default_factory=lambda: np.zeros(0))
    kkt: _ActiveSetKkt | None = None
    data_map: _DataMap | None = None
    affine: _AffineSolution | None = None


@dataclass(frozen=True)
class SolveResult:
    """Outcome of one fast solve: the decision vector (None on failure) and DAQP's exit flag."""

    x: FloatArray | None
    exitflag: int
    iterations: int


class FastSolver:
    """Cached, warm-started DAQP solver of the position stage (see the module docstring).

    Args:
        params: the parameter set (its formulation selects the constraint set).
        pred: prediction matrices for ``params``.
        stability_row: weights of the stability constraint (eq. 3.15) for the tail.
    """

    def __init__(self, params: MpcParameters, pred: Prediction, stability_row: FloatArray):
        self._params = params
        self._pred = pred
        self._row = stability_row
        self._single = params.formulation is Formulation.SINGLE_STAGE
        self._stability = params.formulation is not Formulation.STANDARD
        self._spaces: dict[int, _Workspace] = {}
        self._hinv: dict[DecisionLayout, FloatArray] = {}
        #: cycles solved by the cached active set / by DAQP (diagnostics)
        self.cached_solves = 0
        self.daqp_solves = 0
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
            single_stage.reduced_zmp_half_sides(params)
            if self._single
            else (0.5 * params.zmp_box_x, 0.5 * params.zmp_box_y)
        )

    def reset(self) -> None:
        """Drop every cached workspace."""
        self._spaces.clear()

    # ----------------------------------------------------------------------------------------
    def _matrix(self, layout: DecisionLayout, inp: StageInput, theta: FloatArray) -> FloatArray:
        blocks = [constraints.zmp_matrix(layout, self._pred, inp.structure.weight_free, theta)]
        if self._single:
            blocks.append(single_stage.kinematic_matrix(self._params, layout, inp))
        else:
            blocks.append(constraints.kinematic_matrix(layout, inp))
        if self._stability:
            blocks.append(constraints.stability_matrix(layout, self._row))
        if inp.half_planes:
            blocks.append(constraints.half_plane_rows(layout, inp.half_planes)[0])
        return np.vstack(blocks)

    def _key(self, inp: StageInput) -> tuple[float, ...]:
        planes = tuple(
            float(v) for p in inp.half_planes for v in (p.footstep, p.normal[0], p.normal[1])
        )
        if self._single:
            return (*inp.free_sides.tolist(), -1.0, *planes)
        return (*inp.yaws.tolist(), -1.0, *planes)

    def _workspace(self, offset: int, inp: StageInput) -> _Workspace:
        import daqp

        key = self._key(inp)
        space = self._spaces.get(offset)
        if space is not None and space.key == key:
            return space
        theta = self._zero_theta if self._single else constraints.box_yaws(inp)
        m = inp.structure.n_free
        layout = DecisionLayout(self._params.n_samples, m, with_yaw=self._single)
        a = self._matrix(layout, inp, theta)
        if space is not None and space.n_rows == a.shape[0] and space.layout == layout:
            space.model.update(A=a)  # type: ignore[attr-defined]
            space.key = key
            space.a = a
            space.kkt = None
            space.data_map = None
            space.affine = None
            space.cos, space.sin = np.cos(theta), np.sin(theta)
            return space
        d, _ = difference_operator(inp, len(inp.structure.fixed))
        h = cost_hessian(self._params, self._pred, layout, d)
        n_rows = a.shape[0]
        sense = np.zeros(n_rows, dtype=np.int32)
        n_eq = 2 if self._stability else 0
        first_eq = n_rows - n_eq - len(inp.half_planes)
        sense[first_eq : first_eq + n_eq] = _SENSE_EQUALITY
        lower = np.full(n_rows, -_INF)
        upper = np.full(n_rows, _INF)
        model = daqp.Model()
        model.setup(h, np.zeros(layout.size), a, upper, lower, sense)
        cached = self._hinv.get(layout)
        if cached is None or not np.allclose(cached @ h, np.eye(len(h))):
            cached = np.asarray(np.linalg.inv(h), dtype=np.float64)
            self._hinv[layout] = cached
        hinv: FloatArray = cached
        space = _Workspace(
            layout, model, key, d, n_rows, lower, upper, a, hinv, sense == _SENSE_EQUALITY
        )
        space.cos, space.sin = np.cos(theta), np.sin(theta)
        self._spaces[offset] = space
        return space

    def solve(self, offset: int, inp: StageInput) -> tuple[SolveResult, DecisionLayout]:
        """Solve the position stage of ``inp``; ``offset`` is the phase-offset cache key
        (:meth:`GaitClock.offset_key`)."""
        # left and right steps mirror each other's active sets (and, in the single stage, the
        # translated regions depend on the sides): one workspace per side of the next footstep
        offset = 2 * offset + (1 if inp.free_sides[0] > 0 else 0)
        space = self._workspace(offset, inp)
        layout = space.layout
        theta = self._theta(inp)
        if theta is not None and space.kkt is not None:  # 0. affine map of the cached active set
            affine = space.affine
            if affine is None or affine.data.omega != inp.omega or affine.kkt is not space.kkt:
                affine = self._affine(space, inp)
            v = affine.s @ theta
            v += affine.s0
            if v[affine.n :].min() >= -_PRIMAL_TOL:
                self.cached_solves += 1
                return SolveResult(v[: affine.n], 1, 0), layout
        q, lower, upper = self._data(space, inp)
        kkt = space.kkt
        if kkt is not None and theta is None:  # 1. the cached active set, checked (exact)
            h = space.hinv @ q
            ah = space.a @ h
            b_w = np.where(kkt.upper_side, upper[kkt.rows], lower[kkt.rows])
            lam = -(kkt.k @ (b_w + ah[kkt.rows]))
            ax = -ah - kkt.ag @ lam
            if (
                (ax <= upper + _PRIMAL_TOL).all()
                and (ax >= lower - _PRIMAL_TOL).all()
                and (lam * kkt.sign >= -_DUAL_TOL).all()
            ):
                self.cached_solves += 1
                return SolveResult(-h - kkt.g @ lam, 1, 0), layout
        # 2. DAQP from its warm active set; its final active set is cached for next time
        model = space.model
        model.update(f=q, bupper=upper, blower=lower)  # type: ignore[attr-defined]
        x, _, exitflag, info = model.solve()  # type: ignore[attr-defined]
        self.daqp_solves += 1
        iterations = int(info["iterations"])
        if exitflag < 1:
            return SolveResult(None, int(exitflag), iterations), layout
        space.kkt = _factorise(space, np.asarray(info["lam"]))
        return SolveResult(np.asarray(x), int(exitflag), iterations), layout

    def _theta(self, inp: StageInput) -> FloatArray | None:
        """The cycle's data that the QP depends on affinely, for a fixed workspace and omega:
        ``(state (6), fixed footsteps (2F), v_x, v_y, tail (2))``; None when the input has
        extra constraints, is single-stage, or does not say which (v_x, v_y) built it."""
        if self._single or inp.half_planes or inp.planar_velocity is None:
            return None
        return np.concatenate(
            (inp.state.ravel(), inp.fixed_positions.ravel(), inp.planar_velocity, inp.tail)
        )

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

    def _affine(self, space: _Workspace, inp: StageInput) -> _AffineSolution:
        """Build (or reuse) the data map of ``space`` for ``inp.omega`` and the affine
        solution of its cached active set (see :class:`_AffineSolution`)."""
        data = space.data_map
        if data is None or data.omega != inp.omega:
            p = 10 + 2 * len(inp.structure.fixed)
            basis = np.zeros(p)
            q0, l0, u0 = (v.copy() for v in self._data(space, self._probe(inp, basis)))
            cols = []
            for k in range(p):
                basis[k] = 1.0
                q, lo, up = self._data(space, self._probe(inp, basis))
                cols.append((q - q0, lo - l0, up - u0))
                basis[k] = 0.0
            qm = np.stack([c[0] for c in cols], axis=1)
            hq = space.hinv @ qm
            hq0 = space.hinv @ q0
            data = _DataMap(
                inp.omega,
                qm,
                q0,
                np.stack([c[1] for c in cols], axis=1),
                l0,
                np.stack([c[2] for c in cols], axis=1),
                u0,
                hq,
                hq0,
                space.a @ hq,
                space.a @ hq0,
            )
            space.data_map = data
        kkt = space.kkt
        assert kkt is not None
        rows = kkt.rows
        e = np.where(kkt.upper_side[:, None], data.bu[rows], data.bl[rows])
        e0 = np.where(kkt.upper_side, data.u0[rows], data.l0[rows])
        lam = -kkt.k @ (e + data.ahq[rows])
        lam0 = -kkt.k @ (e0 + data.ahq0[rows])
        x, x0 = -data.hq - kkt.g @ lam, -data.hq0 - kkt.g @ lam0
        ax, ax0 = -data.ahq - kkt.ag @ lam, -data.ahq0 - kkt.ag @ lam0
        scale = _PRIMAL_TOL / _DUAL_TOL
        sign = kkt.sign[:, None]
        s = np.vstack([x, data.bu - ax, ax - data.bl, scale * sign * lam])
        s0 = np.concatenate([x0, data.u0 - ax0, ax0 - data.l0, scale * kkt.sign * lam0])
        affine = _AffineSolution(kkt, data, np.ascontiguousarray(s), s0, len(x0))
        space.affine = affine
        return affine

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
        np.subtract(hx, lx, out=upper[:n])
        np.subtract(-hx, lx, out=lower[:n])
        if stance[0]:
            hys = np.where(stance, hy + inp.stance_half_width, hy)
            np.subtract(hys, ly, out=upper[n : 2 * n])
            np.subtract(-hys, ly, out=lower[n : 2 * n])
        else:
            np.subtract(hy, ly, out=upper[n : 2 * n])
            np.subtract(-hy, ly, out=lower[n : 2 * n])
        r = 2 * n
        if self._single:
            kl, ku = single_stage.kinematic_bounds(params, layout, inp)
        else:
            kl, ku = constraints.kinematic_bounds(params, inp, layout)
        lower[r : r + kl.size] = kl
        upper[r : r + kl.size] = ku
        r += kl.size
        if self._stability:
            rhs = constraints.stability_rhs(params.eta, inp)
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
