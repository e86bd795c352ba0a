"""Push reaction of the IS-MPC on the reduced model (thesis sec. 7.2, Fig. 7.11).

The MPC re-plans every cycle from the measured state, so a push (a CoM velocity jump, or a force
over a duration: :class:`~coexistence.plants.disturbances.Push`) is seen at the next cycle and the
footsteps adapt: pushed from behind while stepping in place, the ZMP constraint (eq. 3.13)
forces the robot to step forward.

*Recovered* (:func:`assess_recovery`), for a push at ``t_push`` and a run ending
``settle_time`` after it:

1. no cycle from ``t_push`` on has status FAILED (FALLBACK cycles are tolerated);
2. at every cycle from ``t_push`` on the ZMP of the measured state is inside the support
   polygon of the current phase (soles; tolerance 1e-6 m);
3. over the last ``window`` seconds (default two gait periods, 4 T_s): every status is OK,
   |x_c - x_z| <= ``divergence_bound`` (the CoM has not run away from the ZMP) and the mean
   CoM velocity (net displacement over the window divided by its length, which removes the
   lateral sway of a periodic gait) is at most |v_ref| + ``speed_tolerance`` (back to bounded
   walking or stepping at the commanded speed).

:func:`coexistence.sim.studies.push_recovery_sweep` finds by bisection the largest impulse
recovered in each of ``n_directions`` directions (robot frame, 0 = from behind,
counter-clockwise) with the push at mid single support and at mid double support.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, require_positive
from coexistence.gait.ismpc import MpcParameters
from coexistence.gait.locomotion import GaitTick, SolveStatus
from coexistence.gait.support import signed_distance, support_polygon

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class RecoveryCriteria:
    """When a push counts as recovered (module docstring), SI units.

    Attributes:
        settle_time: N, time after the push at which recovery is judged (s).
        window: the final interval over which the gait must be bounded (s); None: two gait
            periods (4 T_s).
        divergence_bound: largest |x_c - x_z| in the window (m).
        speed_tolerance: largest mean CoM speed above the commanded one in the window (m/s).
    """

    settle_time: float = 3.0
    window: float | None = None
    divergence_bound: float = 0.05
    speed_tolerance: float = 0.05

    def __post_init__(self) -> None:
        for name in ("settle_time", "divergence_bound", "speed_tolerance"):
            require_positive(f"RecoveryCriteria.{name}", getattr(self, name))
        if self.window is not None:
            require_positive("RecoveryCriteria.window", self.window)
        if self.window is not None and self.window > self.settle_time:
            raise ParameterError(
                f"window {self.window} s must not exceed settle_time {self.settle_time} s"
            )


@dataclass(frozen=True)
class RecoveryVerdict:
    """The outcome of :func:`assess_recovery`.

    Attributes:
        recovered: all three criteria hold.
        solver_failed: some cycle after the push had status FAILED.
        fallback_cycles: cycles after the push with status FALLBACK.
        min_zmp_margin: smallest signed distance of the ZMP to the support polygon after the
            push (m, positive inside).
        final_divergence: largest |x_c - x_z| in the final window (m).
        final_speed: mean CoM speed over the final window (m/s).
    """

    recovered: bool
    solver_failed: bool
    fallback_cycles: int
    min_zmp_margin: float
    final_divergence: float
    final_speed: float


def assess_recovery(
    ticks: Sequence[GaitTick],
    *,
    push_time: float,
    parameters: MpcParameters,
    criteria: RecoveryCriteria,
) -> RecoveryVerdict:
    """Judge a run (module docstring); ``ticks`` must extend ``settle_time`` past the push."""
    after = [k for k in ticks if k.t >= push_time - 1e-9]
    if not after or after[-1].t < push_time + criteria.settle_time - parameters.delta - 1e-9:
        raise ParameterError(
            f"the run must last settle_time = {criteria.settle_time} s after the push "
            f"at {push_time} s"
        )
    end = push_time + criteria.settle_time
    judged = [k for k in after if k.t <= end + 1e-9]
    failed = any(k.output.status is SolveStatus.FAILED for k in judged)
    fallback = sum(k.output.status is SolveStatus.FALLBACK for k in judged)
    margin = min(
        signed_distance(k.state.zmp, support_polygon(k.output.phase, parameters.foot))
        for k in judged
    )
    length = criteria.window or min(4.0 * parameters.step_duration, criteria.settle_time)
    window = [k for k in judged if k.t >= end - length - 1e-9]
    divergence = max(float(np.linalg.norm(k.state.com - k.state.zmp)) for k in window)
    elapsed = max(window[-1].t - window[0].t, parameters.delta)
    speed = float(np.linalg.norm(window[-1].state.com - window[0].state.com)) / elapsed
    commanded = max(math.hypot(k.reference.vx, k.reference.vy) for k in window)
    all_ok = all(k.output.status is SolveStatus.OK for k in window)
    recovered = (
        not failed
        and margin >= -1e-6
        and all_ok
        and divergence <= criteria.divergence_bound
        and speed <= commanded + criteria.speed_tolerance
    )
    return RecoveryVerdict(recovered, failed, fallback, margin, divergence, speed)
