"""Closed-form bounded CoM trajectory for a piecewise-linear ZMP (thesis eq. 3.6-3.9).

For one axis, the bounded solution of the LIP (eq. 3.1) is the sum of

- the unstable component x_u(t) = eta * int_t^inf exp(-eta (tau - t)) x_z(tau) dtau (eq. 3.7),
  anticausal, fixed by the boundedness condition (eq. 3.6/3.8), and
- the stable component x_s(t) = exp(-eta (t - t_0)) x_s(t_0)
  + eta * int_(t_0)^t exp(-eta (t - tau)) x_z(tau) dtau, causal, from the initial CoM,

with x_c = (x_u + x_s) / 2 and x_c' = eta (x_u - x_s) / 2 (eq. 3.3). Eq. 3.9 is this sum written
with x_s(t_0) = 2 x_c(t_0) - x_u(t_0). For a ZMP linear on [t_i, t_(i+1)] with slope s both
integrals are exact:

    x_u(t) = z(t) + s/eta + exp(-eta (t_(i+1) - t)) (x_u(t_(i+1)) - z_(i+1) - s/eta)
    x_s(t) = z(t) - s/eta + exp(-eta (t - t_i))     (x_s(t_i)     - z_i     + s/eta)

evaluated by a backward sweep for x_u (starting at rest over the last ZMP, x_u = z_last) and a
forward sweep for x_s. Every exponential has a non-positive argument, so a 500-step plan is as
well conditioned as a one-step plan. The initial CoM velocity is not free: boundedness sets it to
eta (x_u(t_0) - x_c(t_0)).

Bound (derived in the test suite's docstring and checked there): with S the largest |ZMP slope|,
|x_u - z| <= S/eta and |x_s - z| <= max(S/eta, |x_s(t_0) - z(t_0)|), hence
|x_c - z| <= (S/eta + max(S/eta, |x_s(t_0) - z(t_0)|)) / 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError, require_finite, require_positive
from coexistence.gait.zmp import PiecewiseLinearZmp

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ComSamples:
    """CoM samples at times ``t``: arrays of shape (n, 2), world frame.

    Attributes:
        t: sample times (s), shape (n,).
        com: CoM position (m).
        com_velocity: CoM velocity (m/s).
        com_acceleration: CoM acceleration eta^2 (x_c - x_z) (m/s^2).
        zmp: the reference ZMP (m).
    """

    t: FloatArray
    com: FloatArray
    com_velocity: FloatArray
    com_acceleration: FloatArray
    zmp: FloatArray


@dataclass(frozen=True)
class BoundedComTrajectory:
    """The bounded CoM trajectory of a piecewise-linear ZMP (eq. 3.7-3.9), both axes.

    Attributes:
        zmp: the reference ZMP.
        eta: sqrt(g / z_CoM) (1/s).
        initial_com: CoM position at the first ZMP knot (m), shape (2,); defaults to the
            first ZMP point.
    """

    zmp: PiecewiseLinearZmp
    eta: float
    initial_com: FloatArray | None = None
    _unstable: FloatArray = field(init=False, repr=False, compare=False)
    _stable: FloatArray = field(init=False, repr=False, compare=False)
    _slopes: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        require_positive("eta (1/s)", self.eta)
        c0 = (
            self.zmp.points[0]
            if self.initial_com is None
            else np.asarray(self.initial_com, dtype=float)
        )
        if c0.shape != (2,):
            raise ParameterError(f"initial_com must have shape (2,), got {c0.shape}")
        require_finite("initial_com (m)", c0)
        object.__setattr__(self, "initial_com", np.array(c0, dtype=float))
        t, z, eta = self.zmp.times, self.zmp.points, self.eta
        decay = np.exp(-eta * np.diff(t)).tolist()
        offset = (self.zmp.slopes / eta).tolist()  # s_i / eta per segment, (n - 1, 2)
        zl = z.tolist()
        n = t.size
        # The sweeps are scalar recurrences; plain floats are ~10x faster than numpy here.
        xu = [[0.0, 0.0] for _ in range(n)]
        xu[-1] = list(zl[-1])
        for i in range(n - 2, -1, -1):
            d, o, zi, zn, un = decay[i], offset[i], zl[i], zl[i + 1], xu[i + 1]
            xu[i] = [
                zi[0] + o[0] + d * (un[0] - zn[0] - o[0]),
                zi[1] + o[1] + d * (un[1] - zn[1] - o[1]),
            ]
        xs = [[0.0, 0.0] for _ in range(n)]
        xs[0] = [2.0 * float(c0[0]) - xu[0][0], 2.0 * float(c0[1]) - xu[0][1]]
        for i in range(n - 1):
            d, o, zi, zn, si = decay[i], offset[i], zl[i], zl[i + 1], xs[i]
            xs[i + 1] = [
                zn[0] - o[0] + d * (si[0] - zi[0] + o[0]),
                zn[1] - o[1] + d * (si[1] - zi[1] + o[1]),
            ]
        object.__setattr__(self, "_slopes", np.vstack([self.zmp.slopes, np.zeros((1, 2))]))
        object.__setattr__(self, "_unstable", np.array(xu))
        object.__setattr__(self, "_stable", np.array(xs))

    @property
    def initial_velocity(self) -> FloatArray:
        """CoM velocity at the first knot imposed by boundedness (eq. 3.8) (m/s), shape (2,)."""
        assert self.initial_com is not None
        return self.eta * (self._unstable[0] - self.initial_com)

    def components(self, t: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """(x_u, x_s) at times ``t`` >= the first knot (m), each of shape (n, 2)."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        times, z, eta = self.zmp.times, self.zmp.points, self.eta
        if not tt.min(initial=np.inf) >= times[0] or not np.isfinite(tt).all():
            raise ParameterError(
                f"sample times must be finite and >= the first ZMP knot {times[0]} s"
            )
        i = self.zmp.segment_index(tt)
        last = i == times.size - 1
        slopes = self._slopes[i]
        zt = z[i] + slopes * (tt - times[i])[:, None]
        nxt = np.minimum(i + 1, times.size - 1)
        to_next = np.where(last, 0.0, times[nxt] - tt)[:, None]
        xu = (
            zt
            + slopes / eta
            + np.exp(-eta * to_next) * (self._unstable[nxt] - z[nxt] - slopes / eta)
        )
        xu[last] = z[-1]
        since = (tt - times[i])[:, None]
        xs = zt - slopes / eta + np.exp(-eta * since) * (self._stable[i] - z[i] + slopes / eta)
        return xu, xs

    def sample(self, t: ArrayLike) -> ComSamples:
        """CoM position, velocity and acceleration at times ``t`` (s)."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        xu, xs = self.components(tt)
        com = 0.5 * (xu + xs)
        vel = 0.5 * self.eta * (xu - xs)
        zmp = self.zmp.evaluate(tt)
        return ComSamples(
            t=tt, com=com, com_velocity=vel, com_acceleration=self.eta**2 * (com - zmp), zmp=zmp
        )

    def abs_deviation_bound(self) -> float:
        """Upper bound on |x_c - x_z| over the whole trajectory (m), per axis (module doc)."""
        slopes = self.zmp.slopes
        smax = float(np.max(np.abs(slopes))) if slopes.size else 0.0
        start = float(np.max(np.abs(self._stable[0] - self.zmp.points[0])))
        return 0.5 * (smax / self.eta + max(smax / self.eta, start))


def rest_start_zmp(
    zmp: PiecewiseLinearZmp, eta: float, initial_com: ArrayLike
) -> tuple[PiecewiseLinearZmp, FloatArray]:
    """Move the first ZMP knot so that the bounded CoM starts at rest at ``initial_com``.

    Boundedness (eq. 3.8) fixes the initial velocity to eta (x_u(t_0) - x_c(t_0)); it is zero
    iff x_u(t_0) = x_c(t_0). Only the first segment of x_u(t_0) depends on the first knot z_0,
    linearly, with weight beta = eta int_0^h exp(-eta s) (1 - s/h) ds
    = 1 - (1 - exp(-eta h)) / (eta h), h the first segment's duration; so
    z_0* = z_0 + (x_c(t_0) - x_u(t_0)) / beta. The CoP may jump there at t_0 (the ZMP, not the
    CoM, is discontinuous). The caller checks z_0* lies in the support polygon (it does when h
    is long enough: beta grows with eta h).

    Returns the new ZMP and z_0* (m), shape (2,).
    """
    c0 = np.asarray(initial_com, dtype=float)
    if zmp.times.size < 2:
        return zmp, zmp.points[0].copy()
    h = float(zmp.times[1] - zmp.times[0])
    beta = 1.0 - (1.0 - math.exp(-eta * h)) / (eta * h)
    xu0, _ = BoundedComTrajectory(zmp, eta, c0).components(zmp.times[:1])
    z0 = zmp.points[0] + (c0 - xu0[0]) / beta
    points = zmp.points.copy()
    points[0] = z0
    return PiecewiseLinearZmp(zmp.times, points), z0
