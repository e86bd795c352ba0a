r"""The stability constraint of IS-MPC (eq. 3.15) for the truncated, periodic and anticipative
tails, derived from the boundedness condition (eq. 3.8).

Derivation (one axis, time measured from the current instant t_k). Eq. 3.8 reads

    x_c^k + x_c'^k / eta = eta * int_0^inf exp(-eta tau) x_z(t_k + tau) dtau.

Integrating by parts (x_z is continuous, its velocity x_z' piecewise constant),

    eta * int_0^inf exp(-eta tau) x_z dtau = x_z^k + int_0^inf exp(-eta tau) x_z'(tau) dtau,

so the condition only involves ZMP *velocities*:

    int_0^inf exp(-eta tau) x_z'(tau) dtau = x_c^k + x_c'^k / eta - x_z^k.         (*)

Inside the horizon x_z' = x_z'^i on [(i-1) delta, i delta), i = 1..N, which contributes

    sum_i  w_i x_z'^i,     w_i = (1/eta) exp(-eta (i-1) delta) (1 - exp(-eta delta)).

The part beyond T_h = N delta is the *tail*; it must be conjectured:

- truncated: x_z' = 0 after T_h (the ZMP stops at the end of the horizon); the tail is 0 and
  the constraint is ``sum_i w_i x_z'^i = x_u^k - x_z^k``.
- periodic: x_z' repeats the horizon's sequence with period T_h; the tail is a geometric series
  of the horizon integral, which is multiplied by 1 / (1 - exp(-eta N delta)) (when T_h is an
  odd number of steps the lateral sequence is repeated mirrored, the gait's period being two
  steps: 1 / (1 + exp(-eta N delta)) for y, :func:`stability_rows`):

      (1/eta) (1 - e^(-eta delta)) / (1 - e^(-eta N delta)) sum_(i=1)^N e^(-eta (i-1) delta) x_z'^i
          = x_c^k + x_c'^k / eta - x_z^k.

  This is eq. 3.15; as printed in the thesis the exponents lack their minus signs (with
  positive exponents the weights would grow along the horizon; the IS-MPC papers have
  e^(-i delta eta), i = 0..N-1, which is the form above with i shifted by one).
- anticipative: beyond T_h the ZMP follows the moving ZMP-constraint centre of footsteps
  conjectured from the reference velocity (v_x, v_y, omega), assumed known beyond the horizon:
  zero velocity in single support and d_j / T_ds in the double support of step j, where d_j is
  the nominal displacement R(theta_(j-1)) (v_x T_s, +-ell + v_y T_s) of step j, clipped to the
  footstep box of eq. 3.14. Its integral
  ``tail = int_(T_h)^inf exp(-eta tau) x_z'(tau) dtau`` is a known constant moved to the
  right-hand side: ``sum_i w_i x_z'^i = x_u^k - x_z^k - tail``.

In every case the constraint is one linear equality per axis on the ZMP velocities only, with a
constant row; only its right-hand side changes from cycle to cycle.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from coexistence.gait.ismpc.footstep_timing import GaitClock
from coexistence.gait.ismpc.parameters import TailKind

FloatArray = NDArray[np.float64]

#: The anticipative tail is summed until exp(-eta tau) falls below this.
_TAIL_CUTOFF = 1e-12


def stability_row(
    eta: float, delta: float, n_samples: int, tail: TailKind, *, mirrored: bool = False
) -> FloatArray:
    """Weights b_i (s) of the ZMP velocities in the stability constraint, shape (N,).

    The constraint is ``b @ x_z' = x_c + x_c'/eta - x_z - tail`` per axis (see the module
    docstring); truncated and anticipative share the weights w_i, periodic divides them by
    1 - exp(-eta N delta), or, ``mirrored`` (the lateral axis of a horizon of an odd number
    of steps, :func:`stability_rows`), by 1 + exp(-eta N delta).
    """
    i = np.arange(n_samples, dtype=float)
    w = np.exp(-eta * delta * i) * (1.0 - math.exp(-eta * delta)) / eta
    if tail is TailKind.PERIODIC:
        decay = math.exp(-eta * delta * n_samples)
        w = w / (1.0 + decay if mirrored else 1.0 - decay)
    w.setflags(write=False)
    return w


def mirrors_lateral_tail(n_samples: int, n_step: int, tail: TailKind) -> bool:
    """Whether the periodic tail mirrors the lateral ZMP velocities: when the horizon spans an
    odd number of steps, the next T_h of a gait whose period is two steps goes the other way
    laterally (x_z'(t + T_h) = x_z'(t), y_z'(t + T_h) = -y_z'(t)); repeating the horizon as it
    is would conjecture every later step to the same side (infeasible from rest when T_h =
    T_s with a small ZMP box)."""
    return tail is TailKind.PERIODIC and n_samples % n_step == 0 and (n_samples // n_step) % 2 == 1


def stability_rows(
    eta: float, delta: float, n_samples: int, tail: TailKind, *, n_step: int
) -> FloatArray:
    """The weights of the x and y stability constraints (s), shape (2, N): the same row for
    both axes, except the mirrored lateral tail (:func:`mirrors_lateral_tail`), whose
    geometric series alternates in sign: sum_k (-e^(-eta T_h))^k = 1 / (1 + e^(-eta T_h))."""
    mirrored = mirrors_lateral_tail(n_samples, n_step, tail)
    rows = np.stack(
        (
            stability_row(eta, delta, n_samples, tail),
            stability_row(eta, delta, n_samples, tail, mirrored=mirrored),
        )
    )
    rows.setflags(write=False)
    return rows


def anticipative_tail(
    *,
    eta: float,
    delta: float,
    clock: GaitClock,
    sample: int,
    step_yaw: float,
    step_side: int,
    vx: float,
    vy: float,
    yaw_per_step: float,
    lateral_distance: float,
    step_duration: float,
    feasibility_x: float = math.inf,
    feasibility_y: float = math.inf,
) -> FloatArray:
    """The anticipative tail ``int_(T_h)^inf exp(-eta tau) x_z'(tau) dtau`` (m), shape (2,).

    Args:
        eta, delta: LIP constant (1/s) and sampling time (s).
        clock: the gait clock; ``sample`` the current sample.
        step_yaw: yaw of the support foot of the step in progress, relative to the planning
            frame (rad); footstep j beyond it is conjectured at ``step_yaw + r yaw_per_step``
            (r steps later).
        step_side: side (+1 left, -1 right) of the footstep touched down at the end of the step
            in progress.
        vx, vy: reference velocities in the robot frame (m/s).
        yaw_per_step: conjectured yaw change per step, omega T_s clipped to theta_max (rad).
        lateral_distance: ell (m).
        step_duration: T_s (s).
        feasibility_x, feasibility_y: x_f^max, y_f^max (m): each conjectured step
            (v_x T_s, +-ell + v_y T_s) is clipped to the footstep box of eq. 3.14 centred at
            (0, +-ell), so that the tail never assumes a step the robot may not take.
    """
    step_x = min(max(vx * step_duration, -feasibility_x), feasibility_x)
    step_y = min(max(vy * step_duration, -feasibility_y), feasibility_y)
    j_now = clock.step_at(sample)
    t_horizon = clock.n_samples * delta
    total = np.zeros(2)
    j = max(j_now, 1)
    while True:
        start = (clock.touchdown_sample(j) - sample) * delta  # DS of step j: [start, end)
        end = start + clock.n_double * delta
        if math.exp(-eta * max(start, t_horizon)) < _TAIL_CUTOFF:
            break
        if end > t_horizon:
            r = j - max(j_now, 1)
            side = step_side if r % 2 == 0 else -step_side
            yaw = step_yaw + r * yaw_per_step
            local = np.array([step_x, side * lateral_distance + step_y])
            c, s = math.cos(yaw), math.sin(yaw)
            d = np.array([c * local[0] - s * local[1], s * local[0] + c * local[1]])
            lo = max(start, t_horizon)
            integral = (math.exp(-eta * lo) - math.exp(-eta * end)) / eta
            total += d / (clock.n_double * delta) * integral
        j += 1
    return total
