"""The differential-IK QP of :mod:`~coexistence.control.kinematic_controller`, assembled in
place and solved by DAQP with the joint limits as simple bounds.

The problem is mink's (:func:`mink.build_ik`), term for term, for Δq = v dt (nv,):

    min_Δq  1/2 Δq' H Δq + c' Δq,   H = W' W + (λ + Σ μ_i) I,   c = -W' w
    s.t.    Δq_min <= Δq <= Δq_max,   A Δq = b

with the rows W_i = diag(cost_i) J_i and w_i = -gain_i diag(cost_i) e_i of every task stacked,
μ_i = lm_damping_i |w_i|^2, the limits Δq_max = gain_l (q_max - q), Δq_min = -gain_l (q - q_min)
of :class:`mink.ConfigurationLimit` and the couplings A Δq = -e_c. The task errors and Jacobians
are mink's (the sources in brackets), computed by compiled kernels:

- frame tasks (:class:`mink.FrameTask`: the soles, the torso): e = log(T_f^-1 T_t) in se(3)
  (translation first), J = -Jl^-1(e) [R' J_p; R' J_r] with R, J_p, J_r the frame's rotation
  and MuJoCo's world-aligned Jacobians, Jl^-1 the inverse left Jacobian of SE(3) (Sola et al.
  2018, eq. 179b; mink's ``SE3.jlog``);
- the look-at task (:class:`mink.LookAtTask`, the gaze): r = R' (p* - p), d = r / |r|,
  e = a - d, J = (I - d d') (R' J_p - [r]x R' J_r) / |r|;
- the CoM task (:class:`mink.ComTask`): e = c - c*, J = MuJoCo's subtree-CoM Jacobian;
- the posture task (:class:`mink.PostureTask`): e = q - q*, J = I, both zero on the
  floating base, added to H and c as the diagonal they are;
- any other task (e.g. :class:`~coexistence.control.tasks.HandTask`): its own
  ``compute_qp_residual``.

The targets and costs are read from the mink task objects, so the task generators of
:mod:`coexistence.control.tasks` stay the one place that sets them. The same problem built by
mink is the reference of the tests (``tests/control/test_ik_problem.py``). On NAO's walk, warm
caches: the objective takes about 46 µs where mink's takes 88, DAQP about 12 µs with the limits
as bounds where it takes 20 with them as 48 inequality rows. Inside the closed loop every piece
costs 2-3x that (the whole solve 0.20-0.25 ms per period, docs/fullbody.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from ctypes import c_int

import daqp
import mink
import mujoco
import numba as nb
import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError

FloatArray = NDArray[np.float64]

_EPS = 1e-10
"""mink's small-angle threshold for float64 (``mink.lie.utils.get_epsilon``)."""
_FREE_BOUND = 1e30
"""DAQP's infinite bound."""

_MAX_ROWS = {mink.FrameTask: 6, mink.LookAtTask: 3, mink.ComTask: 3, mink.PostureTask: 0}
"""Rows of W per task kind assembled here (the posture task goes to the diagonal); any other
task takes as many as its cost vector."""

_MAT = nb.float64[:, ::1]
_VEC = nb.float64[::1]


@nb.njit(cache=True)
def _skew(v: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    out = np.zeros((3, 3))
    out[0, 1], out[0, 2] = -v[2], v[1]
    out[1, 0], out[1, 2] = v[2], -v[0]
    out[2, 0], out[2, 1] = -v[1], v[0]
    return out


@nb.njit(cache=True)
def _so3_ljacinv(omega: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """Inverse left Jacobian of SO(3) at ``omega`` (3,): I - [w]/2 + beta [w]^2."""
    theta = math.sqrt(omega @ omega)
    t2 = theta * theta
    if theta < _EPS:
        beta = (1.0 / 12.0) * (1.0 + t2 / 60.0 * (1.0 + t2 / 42.0 * (1.0 + t2 / 40.0)))
    else:
        beta = (1.0 / t2) * (1.0 - (theta * math.sin(theta) / (2.0 * (1.0 - math.cos(theta)))))
    s = _skew(omega)
    return np.eye(3) - 0.5 * s + beta * (s @ s)


@nb.njit(cache=True)
def _se3_q(rho: FloatArray, omega: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """The translation-rotation block Q of the left Jacobian of SE(3) (Sola et al., eq. 180)."""
    theta = math.sqrt(omega @ omega)
    t2 = theta * theta
    if t2 < _EPS:
        b = (1.0 / 6.0) + (1.0 / 120.0) * t2
        c = -(1.0 / 24.0) + (1.0 / 720.0) * t2
        d = -(1.0 / 60.0)
    else:
        t4 = t2 * t2
        sin, cos = math.sin(theta), math.cos(theta)
        b = (theta - sin) / (t2 * theta)
        c = (1.0 - 0.5 * t2 - cos) / t4
        d = (2.0 * theta - 3.0 * sin + theta * cos) / (2.0 * t4 * theta)
    v, w = _skew(rho), _skew(omega)
    vw = v @ w
    wv = vw.T.copy()
    wvw = wv @ w
    vww = vw @ w
    return 0.5 * v + b * (wv + vw + wvw) - c * (vww - vww.T - 3.0 * wvw) + d * (wvw @ w + w @ wvw)


@nb.njit(nb.float64(_VEC, _VEC, _VEC, _VEC, _MAT, _VEC, nb.float64, _VEC, _MAT), cache=True)
def _frame_rows(xmat, xpos, quat, target, jac, cost, gain, werr, wjac):  # pragma: no cover
    """Weighted rows of a frame task (module docstring): ``werr`` (6,), ``wjac`` (6, nv) from
    the frame's rotation ``xmat`` (9,, row-major) and quaternion ``quat`` (w, x, y, z), its
    position ``xpos`` (3,), the target pose ``target`` (w, x, y, z, x, y, z) and the
    world-aligned Jacobian ``jac`` = [J_p; J_r] (6, nv); returns |werr|^2."""
    r = xmat.reshape(3, 3)
    # T_f^-1 T_t: rotation conj(q_f) q_t, translation R' (p_t - p_f)
    a0, a1, a2, a3 = quat[0], -quat[1], -quat[2], -quat[3]
    b0, b1, b2, b3 = target[0], target[1], target[2], target[3]
    w = a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3
    x = a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2
    y = a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1
    z = a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0
    delta = np.array([target[4] - xpos[0], target[5] - xpos[1], target[6] - xpos[2]])
    translation = r.T @ delta
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    norm = math.sqrt(x * x + y * y + z * z)
    omega = np.zeros(3)
    if norm >= _EPS:
        scale = 2.0 * math.atan2(norm, w) / norm
        omega[0], omega[1], omega[2] = scale * x, scale * y, scale * z
    theta = math.sqrt(omega @ omega)
    t2 = theta * theta
    s = _skew(omega)
    if t2 < _EPS:
        v_inv = np.eye(3) - 0.5 * s + (s @ s) / 12.0
    else:
        half = 0.5 * theta
        v_inv = np.eye(3) - 0.5 * s + (1.0 - half * math.cos(half) / math.sin(half)) / t2 * (s @ s)
    rho = v_inv @ translation
    jp = r.T @ jac[:3]
    jr = r.T @ jac[3:]
    if omega @ omega < _EPS:  # Jl^-1 = I
        top, bottom = -jp, -jr
    else:
        ji = _so3_ljacinv(omega)
        bottom = -(ji @ jr)
        top = -(ji @ jp) + ji @ _se3_q(rho, omega) @ ji @ jr
    total = 0.0
    for i in range(3):
        werr[i] = cost[i] * (-gain * rho[i])
        werr[3 + i] = cost[3 + i] * (-gain * omega[i])
        total += werr[i] * werr[i] + werr[3 + i] * werr[3 + i]
        wjac[i] = cost[i] * top[i]
        wjac[3 + i] = cost[3 + i] * bottom[i]
    return total


@nb.njit(nb.float64(_VEC, _VEC, _VEC, _VEC, _MAT, _VEC, nb.float64, _VEC, _MAT), cache=True)
def _look_at_rows(xmat, xpos, target, axis, jac, cost, gain, werr, wjac):  # pragma: no cover
    """Weighted rows of a look-at task (module docstring): ``werr`` (3,), ``wjac`` (3, nv) from
    the frame's rotation ``xmat`` (9,), position ``xpos`` (3,), the target point (3,), the
    unit gaze axis (3,) and the world-aligned Jacobian ``jac`` (6, nv); returns |werr|^2."""
    r = xmat.reshape(3, 3)
    delta = np.array([target[0] - xpos[0], target[1] - xpos[1], target[2] - xpos[2]])
    local = r.T @ delta
    n = max(math.sqrt(local @ local), _EPS)
    d = local / n
    jv = r.T @ jac[:3]
    jw = r.T @ jac[3:]
    projector = np.eye(3) - np.outer(d, d)
    jacobian = (projector @ (jv - _skew(local) @ jw)) / n
    total = 0.0
    for i in range(3):
        werr[i] = cost[i] * (-gain * (axis[i] - d[i]))
        total += werr[i] * werr[i]
        wjac[i] = cost[i] * jacobian[i]
    return total


class IkProblem:
    """Assembles and solves the IK QP (module docstring) of one model. Mutable (its buffers).

    Args:
        model: the model of the controller's :class:`mink.Configuration`.
        limit_margin: the distance kept from the joint limits (rad or m), as
            :class:`mink.ConfigurationLimit`'s ``min_distance_from_limits``.
        limit_gain: the share of the distance to a limit one step may cover
            (``ConfigurationLimit``'s ``gain``).
        couplings: equality tasks (``A Δq = -gain e``, e.g. NAO's coupled hip joints).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        *,
        limit_margin: float,
        limit_gain: float = 0.95,
        couplings: Sequence[mink.Task] = (),
    ) -> None:
        self.model = model
        nv = model.nv
        free = [t for t in range(model.njnt) if model.jnt_type[t] == mujoco.mjtJoint.mjJNT_FREE]
        self._free_dofs = np.array(
            [model.jnt_dofadr[t] + k for t in free for k in range(6)], dtype=np.int64
        )
        limited = []
        for joint in range(model.njnt):
            kind = model.jnt_type[joint]
            if kind == mujoco.mjtJoint.mjJNT_FREE or not model.jnt_limited[joint]:
                continue
            if kind == mujoco.mjtJoint.mjJNT_BALL:
                raise ParameterError(f"joint {joint}: limited ball joints are not supported")
            limited.append(joint)
        self._limit_dofs = model.jnt_dofadr[limited].astype(np.int64)
        self._limit_qpos = model.jnt_qposadr[limited].astype(np.int64)
        self._q_min = model.jnt_range[limited, 0] + limit_margin
        self._q_max = model.jnt_range[limited, 1] - limit_margin
        self._limit_gain = limit_gain
        self._couplings = tuple(couplings)
        self._sense = np.zeros(nv, dtype=c_int)
        self._free_lower = np.full(nv, -_FREE_BOUND)
        self._free_upper = np.full(nv, _FREE_BOUND)
        self._jac = np.zeros((6, nv))
        self._quat = np.zeros(4)
        self._rows = np.zeros((64, nv))
        self._errors = np.zeros(64)
        self._frame_ids: dict[tuple[str | int, str], int] = {}

    def _room(self, n: int) -> tuple[FloatArray, FloatArray]:
        """The row and error buffers, with room for ``n`` rows."""
        if self._rows.shape[0] < n:
            self._rows = np.zeros((n, self.model.nv))
            self._errors = np.zeros(n)
        return self._rows, self._errors

    def _frame_id(self, name: str | int, kind: str) -> int:
        key = (name, kind)
        found = self._frame_ids.get(key)
        if found is None:
            if isinstance(name, int):
                found = name
            elif kind == "site":
                found = self.model.site(name).id
            elif kind == "body":
                found = self.model.body(name).id
            else:
                raise ParameterError(f"frame type {kind!r}: only 'site' and 'body' are supported")
            self._frame_ids[key] = int(found)
        return int(found)

    def _frame(self, data: mujoco.MjData, name: str | int, kind: str) -> tuple[FloatArray, ...]:
        """(xmat (9,), xpos (3,)) of a body or site, its world-aligned Jacobian in ``_jac``."""
        i = self._frame_id(name, kind)
        jac = self._jac
        if kind == "site":
            mujoco.mj_jacSite(self.model, data, jac[:3], jac[3:], i)
            return data.site_xmat[i], data.site_xpos[i]
        if kind == "body":
            mujoco.mj_jacBody(self.model, data, jac[:3], jac[3:], i)
            return data.xmat[i], data.xpos[i]
        raise ParameterError(f"frame type {kind!r}: only 'site' and 'body' are supported")

    def objective(
        self, configuration: mink.Configuration, tasks: Sequence[mink.Task], damping: float
    ) -> tuple[FloatArray, FloatArray]:
        """(H (nv, nv), c (nv,)) of the tasks at the configuration (module docstring)."""
        data, nv = configuration.data, self.model.nv
        rows, errors = self._room(sum(_MAX_ROWS.get(type(t), len(t.cost)) for t in tasks))
        n = 0
        mu = 0.0
        diagonal = np.zeros(nv)
        linear = np.zeros(nv)
        for task in tasks:
            if type(task) is mink.FrameTask:
                target = task.transform_target_to_world
                if target is None:
                    raise mink.TargetNotSet(type(task).__name__)
                xmat, xpos = self._frame(data, task.frame_name, task.frame_type)
                mujoco.mju_mat2Quat(self._quat, xmat)
                square = _frame_rows(
                    xmat, xpos, self._quat, target.wxyz_xyz, self._jac, task.cost,
                    float(task.gain), errors[n : n + 6], rows[n : n + 6],
                )  # fmt: skip
                mu += task.lm_damping * square
                n += 6
            elif type(task) is mink.LookAtTask:
                if task.target_pos is None:
                    raise mink.TargetNotSet(type(task).__name__)
                xmat, xpos = self._frame(data, task.frame_name, task.frame_type)
                cost = np.full(3, float(task.cost[0])) if task.cost.shape != (3,) else task.cost
                square = _look_at_rows(
                    xmat, xpos, task.target_pos, task.axis, self._jac, cost, float(task.gain),
                    errors[n : n + 3], rows[n : n + 3],
                )  # fmt: skip
                mu += task.lm_damping * square
                n += 3
            elif type(task) is mink.ComTask:
                if task.target_com is None:
                    raise mink.TargetNotSet(type(task).__name__)
                jac = rows[n : n + 3]
                mujoco.mj_jacSubtreeCom(self.model, data, jac, 1)
                jac *= task.cost[:, None]
                weighted = task.cost * (-task.gain * (data.subtree_com[1] - task.target_com))
                errors[n : n + 3] = weighted
                mu += task.lm_damping * float(weighted @ weighted)
                n += 3
            elif type(task) is mink.PostureTask:
                if task.target_q is None:
                    raise mink.TargetNotSet(type(task).__name__)
                error = np.empty(nv)
                mujoco.mj_differentiatePos(self.model, error, 1.0, task.target_q, data.qpos)
                cost = np.broadcast_to(task.cost, (nv,)).copy()
                cost[self._free_dofs] = 0.0
                error[self._free_dofs] = 0.0
                weighted = cost * (-task.gain * error)
                diagonal += cost * cost
                linear -= weighted * cost
                mu += task.lm_damping * float(weighted @ weighted)
            else:
                jacobian, weighted, task_mu = task.compute_qp_residual(configuration)
                k = len(weighted)
                rows[n : n + k] = jacobian
                errors[n : n + k] = weighted
                mu += task_mu
                n += k
        w = rows[:n]
        h = w.T @ w
        c = linear - errors[:n] @ w
        h.flat[:: nv + 1] += diagonal + (damping + mu)
        return h, c

    def bounds(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(Δq_min, Δq_max) (nv,) of the joint limits at ``q`` (nq,) (±1e30 where unlimited)."""
        lower, upper = self._free_lower.copy(), self._free_upper.copy()
        qj = q[self._limit_qpos]
        gain = self._limit_gain
        upper[self._limit_dofs] = gain * (self._q_max - qj)
        lower[self._limit_dofs] = -(gain * (qj - self._q_min))
        return lower, upper

    def equalities(self, configuration: mink.Configuration) -> tuple[FloatArray, FloatArray]:
        """(A (m, nv), b (m,)) of the couplings: A Δq = -gain e (mink's equalities)."""
        if not self._couplings:
            return np.zeros((0, self.model.nv)), np.zeros(0)
        a = np.vstack([c.compute_jacobian(configuration) for c in self._couplings])
        b = np.concatenate([-c.gain * c.compute_error(configuration) for c in self._couplings])
        return a, b

    def solve(
        self, configuration: mink.Configuration, tasks: Sequence[mink.Task], damping: float
    ) -> FloatArray | None:
        """Δq (nv,) of the QP at the configuration, None when DAQP finds no solution."""
        h, c = self.objective(configuration, tasks, damping)
        lower, upper = self.bounds(configuration.data.qpos)
        a, b = self.equalities(configuration)
        nv = self.model.nv
        if len(self._sense) != nv + len(b):
            self._sense = np.zeros(nv + len(b), dtype=c_int)
            self._sense[nv:] = 5  # active and immutable: an equality at its bound
        x, _, exitflag, _ = daqp.solve(
            h, c, a, np.concatenate([upper, b]), np.concatenate([lower, b]), self._sense,
            primal_start=None,
        )  # fmt: skip
        return np.asarray(x) if exitflag > 0 else None
