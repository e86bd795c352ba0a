"""What the IS-MPC does when its QP (eq. 3.12-3.15) is infeasible: a defined, logged ladder.

A push (or a model error) can leave the measured state where no ZMP trajectory inside the ZMP
boxes (eq. 3.13) with footsteps inside the feasibility boxes (eq. 3.14) satisfies the
stability constraint (eq. 3.15): the capture point x_c + x_c'/eta (eq. 5.15) has run beyond
where the planned footsteps can catch it. Every such cycle climbs the ladder, in this order:

1. ``WIDENED``: the same cycle (same state, fixed footsteps, yaws, reference) re-solved
   densely with the ZMP box widened to the whole sole shrunk by ``sole_margin``
   (d^z = sole - 2 margin) on the feet already on the ground (the predicted samples whose
   box centre has no decision footstep in it) and the footstep box enlarged to the robot's
   reach (:class:`RecoveryParameters`): the next footstep may be placed farther out, a
   *capture step*. The decision footsteps keep the nominal ZMP box, so the plan steps under
   the CoM and the nominal QP is feasible again a step or two later (widened boxes on every
   footstep let NAO's plan settle standing on its toes, the ZMP 6.5 cm ahead of the sole
   centre, and never return). Its plan keeps the ZMP on the sole (``sole_margin`` inside
   its edges) and the footsteps within reach: a valid plan (status OK).
2. ``SOFTENED``: still infeasible: the widened QP with one slack per axis s = (s_x, s_y) >= 0
   added to both sides of every ZMP row (every box grows by s), weighted by ``slack_weight``
   (s_x^2 + s_y^2) in the cost. Always feasible (the ZMP rows are the only ones that conflict
   with eq. 3.15); its plan asks the ZMP s beyond the widened box, within ``sole_margin`` of
   the sole's edge or off the sole, which the robot cannot realise (status FALLBACK; the plan
   is the best effort from the measured state, not the old plan shifted).
3. ``FAILED``: the softened QP failed too (a numerical failure, or the generator raised): the
   previous plan shifted, as before the ladder (status FALLBACK or FAILED).

After ``fall_after`` consecutive cycles that are either FAILED or SOFTENED with a slack above
``fall_slack`` the ladder raises the *fall condition* (:attr:`RecoveryLadder.fall_requested`,
latched): the framework turns it into the safe-fall request (r_fall = 1). A small slack is
left to the full body (its CoP feedback and upper body absorb a plan a few centimetres beyond
the box): on JVRC-1 pushed sideways at 4.0 s, the pushes it recovered peaked at 17 and 41 mm of
slack, the first it did not passed 63 mm within 0.15 s and kept growing (docs/ismpc.md,
"Infeasible cycles: the recovery ladder").
A footstep that touches down outside the nominal feasibility box (placed by a rung-1/2 plan)
is a capture step.

Logging: each rung is logged once per *episode* (from the first infeasible cycle to the next
nominal one) as a warning with the time and the cause (where the capture point is in the
support foot's frame, the slack); the fall condition once; the return to the nominal QP as
info with the episode's counts. :class:`RecoveryCounts` are the run's totals (metrics.json).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, require_non_negative, require_positive
from coexistence.gait.ismpc.assembly import assemble_qp
from coexistence.gait.ismpc.layout import DecisionLayout
from coexistence.gait.ismpc.parameters import MpcParameters
from coexistence.gait.ismpc.prediction import Prediction
from coexistence.gait.ismpc.problem import StageInput
from coexistence.gait.ismpc.qp import DenseQp
from coexistence.gait.ismpc.reference_solver import solve_dense

FloatArray = NDArray[np.float64]
_log = logging.getLogger(__name__)


class RecoveryRung(Enum):
    """Which rung of the ladder served a cycle (module docstring)."""

    NOMINAL = "nominal"  # the IS-MPC QP as formulated
    WIDENED = "widened"  # ZMP box = sole, footstep box = the robot's reach
    SOFTENED = "softened"  # the widened QP with ZMP slack: the ZMP must leave the sole
    FAILED = "failed"  # no solve at all: the previous plan shifted


@dataclass(frozen=True)
class RecoveryParameters:
    """The widened limits and the fall condition of the ladder, SI units.

    Attributes:
        sole_margin: the widened ZMP box is the sole shrunk by this on every side (m): a
            plan with the ZMP on the sole's edge asks the full body to balance on it (JVRC-1
            pushed sideways fell 0.4-2.5 s later with 15 mm than with 5 mm in 2 of 12 pushes,
            the same otherwise: docs/ismpc.md).
        sagittal_reach: x half-side of the widened footstep box in the previous foot's frame
            (m); None: 1.5 x_f^max.
        lateral_reach: largest lateral distance between consecutive footstep centres (m);
            None: ell + 3 y_f^max.
        foot_clearance: the smallest lateral distance is min(ell - y_f^max, sole width +
            this) (m): the feet never overlap.
        slack_weight: weight (1/s^2) of s_x^2 + s_y^2 in the softened cost (eq. 3.12 is in
            m^2/s^2): 1 cm of slack costs as much as 1 m/s of ZMP velocity held for 100
            samples.
        fall_slack: slack (m) of a softened plan beyond which the cycle counts towards the
            fall condition; None: 0.4 sole width (JVRC-1: 48 mm, NAO: 35 mm; module
            docstring).
        fall_after: K, consecutive cycles FAILED or softened beyond ``fall_slack`` after which
            the fall condition is raised.
    """

    sole_margin: float = 0.015
    sagittal_reach: float | None = None
    lateral_reach: float | None = None
    foot_clearance: float = 0.02
    slack_weight: float = 1e6
    fall_slack: float | None = None
    fall_after: int = 3

    def __post_init__(self) -> None:
        require_non_negative("RecoveryParameters.sole_margin (m)", self.sole_margin)
        require_non_negative("RecoveryParameters.foot_clearance (m)", self.foot_clearance)
        require_positive("RecoveryParameters.slack_weight (1/s^2)", self.slack_weight)
        for name in ("sagittal_reach", "lateral_reach"):
            value = getattr(self, name)
            if value is not None:
                require_positive(f"RecoveryParameters.{name} (m)", value)
        if self.fall_slack is not None:
            require_non_negative("RecoveryParameters.fall_slack (m)", self.fall_slack)
        if isinstance(self.fall_after, bool) or not isinstance(self.fall_after, int):
            raise ParameterError(
                f"RecoveryParameters.fall_after must be an int >= 1, got {self.fall_after!r}"
            )
        if self.fall_after < 1:
            raise ParameterError(
                f"RecoveryParameters.fall_after must be >= 1 cycle, got {self.fall_after}"
            )

    def widened(self, params: MpcParameters) -> MpcParameters:
        """``params`` with the ZMP box of the sole and the footstep box of the reach: the
        lateral box [lateral_min, lateral_reach] is written as ell' +- y_f' (the nominal
        steps of the cost keep the walking ell: they come with the :class:`StageInput`)."""
        foot = params.foot
        zx, zy = foot.length - 2.0 * self.sole_margin, foot.width - 2.0 * self.sole_margin
        if zx <= 0.0 or zy <= 0.0:
            raise ParameterError(
                f"sole_margin {self.sole_margin} m leaves no sole of {foot.length} x {foot.width} m"
            )
        ell, yf = params.lateral_distance, params.feasibility_y
        outer = ell + 3.0 * yf if self.lateral_reach is None else self.lateral_reach
        inner = min(ell - yf, foot.width + self.foot_clearance)
        if outer < ell + yf:
            raise ParameterError(
                f"lateral_reach {outer} m is inside the nominal box (ell + y_f^max = "
                f"{ell + yf} m): it must widen it"
            )
        sagittal = (
            1.5 * params.feasibility_x if self.sagittal_reach is None else self.sagittal_reach
        )
        if sagittal < params.feasibility_x:
            raise ParameterError(
                f"sagittal_reach {sagittal} m is below x_f^max = {params.feasibility_x} m"
            )
        return params.replace(
            zmp_box_x=max(zx, params.zmp_box_x),
            zmp_box_y=max(zy, params.zmp_box_y),
            lateral_distance=0.5 * (inner + outer),
            feasibility_y=0.5 * (outer - inner),
            feasibility_x=sagittal,
        )


@dataclass(frozen=True)
class RecoverySolve:
    """One re-solve of an infeasible cycle.

    Attributes:
        rung: WIDENED or SOFTENED (FAILED: ``x`` is None).
        x: the decision vector of ``layout`` (slacks removed), None if it failed.
        layout: index map of ``x``.
        slack: (s_x, s_y) (m) by which the plan's ZMP leaves the widened box (0 on WIDENED).
    """

    rung: RecoveryRung
    x: FloatArray | None
    layout: DecisionLayout
    slack: tuple[float, float]


def softened_qp(qp: DenseQp, slack_weight: float) -> DenseQp:
    """``qp`` with the slacks s = (s_x, s_y) >= 0 appended to the decision vector: every ZMP
    row r (the first 2N rows; x-axis rows then y-axis rows, :mod:`.constraints`) becomes
    ``A_r x - s <= upper_r`` and ``A_r x + s >= lower_r``; cost + ``slack_weight |s|^2``."""
    n = qp.layout.n_samples
    size = qp.layout.size
    a = qp.matrix
    zmp, rest = a[: 2 * n], a[2 * n :]
    axis = np.zeros((2 * n, 2))
    axis[:n, 0] = 1.0
    axis[n:, 1] = 1.0
    inf = np.full(2 * n, np.inf)
    blocks = [
        np.hstack([zmp, -axis]),  # A x - s <= upper
        np.hstack([zmp, axis]),  # A x + s >= lower
        np.hstack([rest, np.zeros((len(rest), 2))]),
        np.hstack([np.zeros((2, size)), np.eye(2)]),  # s >= 0
    ]
    hessian = np.zeros((size + 2, size + 2))
    hessian[:size, :size] = qp.hessian
    hessian[size:, size:] = 2.0 * slack_weight * np.eye(2)
    return DenseQp(
        hessian=hessian,
        linear=np.concatenate([qp.linear, np.zeros(2)]),
        matrix=np.vstack(blocks),
        lower=np.concatenate([-inf, qp.lower[: 2 * n], qp.lower[2 * n :], np.zeros(2)]),
        upper=np.concatenate([qp.upper[: 2 * n], inf, qp.upper[2 * n :], np.full(2, np.inf)]),
        layout=qp.layout,
    )


def widened_qp(
    nominal: MpcParameters,
    widened: MpcParameters,
    pred: Prediction,
    inp: StageInput,
    stability_row: FloatArray,
) -> DenseQp:
    """The dense QP of rung 1: ``widened``'s footstep boxes, its ZMP box on the samples whose
    box centre is on touched-down feet only, ``nominal``'s ZMP box on the others (the ZMP rows
    do not depend on the box sizes: only their bounds are mixed)."""
    qp = assemble_qp(widened, pred, inp, stability_row)
    base = assemble_qp(nominal, pred, inp, stability_row)
    n = qp.layout.n_samples
    on_ground = inp.structure.weight_free.sum(axis=1) == 0.0  # (N,)
    rows = np.concatenate([on_ground, on_ground])
    lower, upper = qp.lower.copy(), qp.upper.copy()
    lower[: 2 * n] = np.where(rows, qp.lower[: 2 * n], base.lower[: 2 * n])
    upper[: 2 * n] = np.where(rows, qp.upper[: 2 * n], base.upper[: 2 * n])
    return dataclasses.replace(qp, lower=lower, upper=upper)


def solve_recovery(
    nominal: MpcParameters,
    widened: MpcParameters,
    pred: Prediction,
    inp: StageInput,
    stability_row: FloatArray,
    *,
    slack_weight: float,
) -> RecoverySolve:
    """Rungs 1 and 2 for the cycle ``inp`` (module docstring): the widened QP
    (:func:`widened_qp`; dense, DAQP through qpsolvers, :func:`.reference_solver.solve_dense`),
    then, if it is infeasible, the softened one."""
    qp = widened_qp(nominal, widened, pred, inp, stability_row)
    # DAQP's own tolerance (1e-6 on the rows) is kept: the active-set polish costs more than
    # the solve on the HRP-4 set (20 ms against 14 ms) and a recovery plan needs no more
    x = solve_dense(qp, polish=False)
    if x is not None:
        return RecoverySolve(RecoveryRung.WIDENED, x, qp.layout, (0.0, 0.0))
    xs = solve_dense(softened_qp(qp, slack_weight), polish=False)
    if xs is None:
        return RecoverySolve(RecoveryRung.FAILED, None, qp.layout, (math.nan, math.nan))
    size = qp.layout.size
    slack = (max(float(xs[size]), 0.0), max(float(xs[size + 1]), 0.0))
    return RecoverySolve(RecoveryRung.SOFTENED, xs[:size], qp.layout, slack)


@dataclass(frozen=True)
class RecoveryCounts:
    """The ladder's totals (cycles are IS-MPC cycles; times in s).

    Attributes:
        widened_cycles: cycles solved by the widened QP (rung 1).
        softened_cycles: cycles whose plan needed ZMP slack (rung 2).
        failed_cycles: cycles with no solve (rung 3: the previous plan shifted).
        unrecovered_cycles: softened + failed: cycles without a plan within the widened box.
        capture_steps: footsteps touched down outside the nominal feasibility box (eq. 3.14).
        episodes: runs of consecutive non-nominal cycles.
        max_slack_m: the largest slack of a softened plan (m; 0 if none).
        fall_requested_at_s: when the fall condition was raised (None: never).
    """

    widened_cycles: int = 0
    softened_cycles: int = 0
    failed_cycles: int = 0
    capture_steps: int = 0
    episodes: int = 0
    max_slack_m: float = 0.0
    fall_requested_at_s: float | None = None

    @property
    def unrecovered_cycles(self) -> int:
        return self.softened_cycles + self.failed_cycles

    def to_json(self) -> dict[str, object]:
        return {
            "widened_cycles": self.widened_cycles,
            "softened_cycles": self.softened_cycles,
            "failed_cycles": self.failed_cycles,
            "unrecovered_cycles": self.unrecovered_cycles,
            "capture_steps": self.capture_steps,
            "episodes": self.episodes,
            "max_slack_m": self.max_slack_m,
            "fall_requested": self.fall_requested_at_s is not None,
            "fall_requested_at_s": self.fall_requested_at_s,
        }


class RecoveryLadder:
    """The ladder's state for one generator (mutable): the widened parameter set, the rung of
    every cycle, the episode logs and the latched fall condition (module docstring).

    Args:
        params: the generator's parameter set.
        pred: its prediction matrices.
        stability_row: its stability-constraint weights (eq. 3.15).
        parameters: the widened limits and K.
    """

    def __init__(
        self,
        params: MpcParameters,
        pred: Prediction,
        stability_row: FloatArray,
        parameters: RecoveryParameters,
    ) -> None:
        self.parameters = parameters
        self.nominal = params
        self.widened = parameters.widened(params)
        self.fall_slack = (
            0.4 * params.foot.width if parameters.fall_slack is None else parameters.fall_slack
        )
        self._pred = pred
        self._row = stability_row
        self._counts = RecoveryCounts()
        self._consecutive = 0
        self._episode: dict[RecoveryRung, int] | None = None  # rung -> cycles this episode
        self._episode_start = math.nan

    @property
    def counts(self) -> RecoveryCounts:
        return self._counts

    @property
    def fall_requested(self) -> bool:
        """The fall condition: ``fall_after`` consecutive cycles FAILED or softened beyond
        ``fall_slack`` (latched for the generator's life)."""
        return self._counts.fall_requested_at_s is not None

    @property
    def in_episode(self) -> bool:
        """Whether the last cycle was not nominal."""
        return self._episode is not None

    def solve(self, t: float, inp: StageInput) -> RecoverySolve:
        """Re-solve the infeasible cycle at ``t`` (s) of ``inp`` (rungs 1-2); the rung is
        recorded (:meth:`record`)."""
        result = solve_recovery(
            self.nominal,
            self.widened,
            self._pred,
            inp,
            self._row,
            slack_weight=self.parameters.slack_weight,
        )
        self.record(t, result.rung, inp=inp, slack=result.slack)
        return result

    def record(
        self,
        t: float,
        rung: RecoveryRung,
        *,
        inp: StageInput | None = None,
        slack: tuple[float, float] = (0.0, 0.0),
        cause: str = "",
    ) -> None:
        """Count the cycle at ``t`` (s) served by ``rung``; log the first use of each rung in
        an episode, the fall condition once, the end of an episode."""
        c = self._counts
        if rung is RecoveryRung.NOMINAL:
            if self._episode is not None:
                done = ", ".join(f"{n} {r.value}" for r, n in self._episode.items())
                _log.info(
                    "IS-MPC back on the nominal QP at t = %.3f s after %.3f s (%s cycles)",
                    t,
                    t - self._episode_start,
                    done,
                )
                self._episode = None
            self._consecutive = 0
            return
        if self._episode is None:
            self._episode = {}
            self._episode_start = t
            c = dataclasses.replace(c, episodes=c.episodes + 1)
        first = rung not in self._episode
        self._episode[rung] = self._episode.get(rung, 0) + 1
        where = self._capture_point_text(inp)
        if rung is RecoveryRung.WIDENED:
            c = dataclasses.replace(c, widened_cycles=c.widened_cycles + 1)
            self._consecutive = 0
            if first:
                _log.warning(
                    "IS-MPC QP infeasible at t = %.3f s (%s): re-solved with the ZMP box "
                    "widened to the sole and the footstep box to the robot's reach",
                    t,
                    where,
                )
        else:
            if rung is RecoveryRung.SOFTENED:
                c = dataclasses.replace(
                    c,
                    softened_cycles=c.softened_cycles + 1,
                    max_slack_m=max(c.max_slack_m, *slack),
                )
                if first:
                    _log.warning(
                        "IS-MPC QP infeasible at t = %.3f s even widened (%s): softened, the "
                        "plan asks the ZMP %.1f / %.1f mm (x / y) beyond the sole less %.0f mm",
                        t,
                        where,
                        1e3 * slack[0],
                        1e3 * slack[1],
                        1e3 * self.parameters.sole_margin,
                    )
            else:
                c = dataclasses.replace(c, failed_cycles=c.failed_cycles + 1)
                if first:
                    _log.warning(
                        "IS-MPC recovery failed at t = %.3f s (%s): the previous plan shifted",
                        t,
                        cause or where,
                    )
            beyond = rung is RecoveryRung.FAILED or max(slack) > self.fall_slack
            self._consecutive = self._consecutive + 1 if beyond else 0
            if self._consecutive >= self.parameters.fall_after and c.fall_requested_at_s is None:
                c = dataclasses.replace(c, fall_requested_at_s=float(t))
                _log.warning(
                    "IS-MPC: %d consecutive cycles without a plan within %.0f mm of the box "
                    "(t = %.3f s, slack %.0f mm): fall condition raised",
                    self._consecutive,
                    1e3 * self.fall_slack,
                    t,
                    1e3 * max(slack),
                )
        self._counts = c

    def touchdown(self, t: float, excess: float) -> None:
        """A footstep touched down at ``t`` (s) ``excess`` (m) outside the nominal
        feasibility box (eq. 3.14): a capture step (logged, counted)."""
        self._counts = dataclasses.replace(
            self._counts, capture_steps=self._counts.capture_steps + 1
        )
        _log.warning(
            "IS-MPC capture step at t = %.3f s: %.1f mm outside the nominal footstep box",
            t,
            1e3 * excess,
        )

    def _capture_point_text(self, inp: StageInput | None) -> str:
        if inp is None:
            return "no cycle data"
        st = inp.state
        cp = st[:, 0] + st[:, 1] / self.nominal.eta
        return (
            f"capture point ({1e3 * cp[0]:.0f}, {1e3 * cp[1]:.0f}) mm, CoM velocity "
            f"({st[0, 1]:.2f}, {st[1, 1]:.2f}) m/s in the support foot's frame"
        )
