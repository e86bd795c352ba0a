"""Which footsteps fall in the horizon at a given gait sample (thesis sec. 3.3).

Gait clock. Samples are counted from the gait start (sample 0). The gait opens with a double
support of ``n_initial`` samples, the *initial stance* (index :data:`INITIAL_STANCE`): the ZMP
box is centred at the midpoint of the two standing feet and spans both of them laterally.
Step j >= 1 starts at sample ``n_initial + (j - 1) n_step``: single support on f_(j-1) for
``n_single`` samples (the other foot swings from f_(j-2) to f_j), then double support in which
the ZMP constraint moves from f_(j-1) to f_j. Footstep f_j touches down at
``touchdown_sample(j) = n_initial + (j - 1) n_step + n_single`` (f_-1, f_0 at sample 0).

At the current sample n the predicted samples are n + 1 ... n + N. The footsteps already
touched down (``touchdown_sample(j) <= n``) are fixed; those touching down in (n, n + N] are the
decision variables f^1 ... f^M of the horizon. The pattern only depends on the phase offset
within the step, so :func:`horizon_structure` results are cached.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from coexistence.gait.footsteps import PhaseKind

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: Index of the virtual "foot" at the midpoint of f_-1 and f_0 (the ZMP at the gait start).
INITIAL_STANCE = -2


@dataclass(frozen=True)
class GaitClock:
    """Sample counts of the gait phases (see the module docstring)."""

    n_single: int
    n_double: int
    n_samples: int
    n_initial: int

    @property
    def n_step(self) -> int:
        return self.n_single + self.n_double

    def step_at(self, sample: int) -> int:
        """Step index in progress at ``sample``: 0 during the initial double support."""
        if sample < self.n_initial:
            return 0
        return (sample - self.n_initial) // self.n_step + 1

    def step_start(self, j: int) -> int:
        """First sample of step j >= 1 (lift-off of the swing foot)."""
        return self.n_initial + (j - 1) * self.n_step

    def touchdown_sample(self, j: int) -> int:
        """Sample at which f_j touches down (0 for f_-1 and f_0)."""
        if j <= 0:
            return 0
        return self.step_start(j) + self.n_single

    def phase_kind(self, sample: int) -> PhaseKind:
        j = self.step_at(sample)
        if j == 0:
            return PhaseKind.DOUBLE_SUPPORT
        r = sample - self.step_start(j)
        return PhaseKind.SINGLE_SUPPORT if r < self.n_single else PhaseKind.DOUBLE_SUPPORT

    def support_weights(self, sample: int) -> tuple[int, int, float]:
        """ZMP-constraint centre at ``sample`` as (a, b, alpha): (1 - alpha) f_a + alpha f_b.

        Single support of step j: (j - 1, j - 1, 0). Double support of step j: the moving
        constraint from f_(j-1) to f_j, alpha = (r - n_single) / n_double. Initial double
        support: the initial stance.
        """
        j = self.step_at(sample)
        if j == 0:
            return INITIAL_STANCE, INITIAL_STANCE, 0.0
        r = sample - self.step_start(j)
        if r < self.n_single:
            return j - 1, j - 1, 0.0
        return j - 1, j, (r - self.n_single) / self.n_double

    def offset_key(self, sample: int) -> int:
        """Phase offset identifying the horizon pattern: ``sample`` in the initial stance and
        first step, afterwards ``n_initial + n_step + (sample - n_initial) % n_step`` so that
        all steps j >= 2 share keys."""
        limit = self.n_initial + self.n_step
        if sample < limit:
            return sample
        return limit + (sample - self.n_initial) % self.n_step


@dataclass(frozen=True)
class HorizonStructure:
    """The horizon pattern at one phase offset, in footstep indices *relative to the step in
    progress* j_now (index r means f_(j_now + r); :data:`INITIAL_STANCE` stays absolute).

    Attributes:
        step: j_now, the step in progress at the current sample (0 in the initial stance).
        kind: single or double support at the current sample.
        fixed: relative indices of the touched-down footsteps referenced by the horizon.
        free: relative indices of the decision footsteps f^1 ... f^M, in order.
        weight_free: w_ij, weight of decision footstep j in the ZMP-constraint centre of
            predicted sample i, shape (N, M).
        weight_fixed: the same for the fixed footsteps, shape (N, len(fixed)).
        slot_a, slot_b, alpha: per predicted sample the two footsteps (as indices into the
            concatenation ``fixed + free``) of the moving ZMP-constraint centre
            (1 - alpha) f_a + alpha f_b; their yaws are interpolated with alpha to orient the
            ZMP box; shapes (N,).
        previous: for each decision footstep, the slot (into ``fixed + free``) of the footstep
            before it, which defines its kinematic feasibility region (eq. 3.14), shape (M,).
        in_stance: predicted samples in the initial stance, shape (N,) bool.
    """

    step: int
    kind: PhaseKind
    fixed: tuple[int, ...]
    free: tuple[int, ...]
    weight_free: FloatArray
    weight_fixed: FloatArray
    slot_a: IntArray
    slot_b: IntArray
    alpha: FloatArray
    previous: IntArray
    in_stance: NDArray[np.bool_]

    @property
    def n_free(self) -> int:
        """M, the number of decision footsteps."""
        return len(self.free)


def horizon_structure(clock: GaitClock, sample: int) -> HorizonStructure:
    """The horizon pattern at the current ``sample`` (cached per phase offset)."""
    key = clock.offset_key(sample)
    step_now = clock.step_at(sample)
    base = _structure(clock, key)
    if base.step == step_now:
        return base
    return HorizonStructure(
        step_now,
        base.kind,
        base.fixed,
        base.free,
        base.weight_free,
        base.weight_fixed,
        base.slot_a,
        base.slot_b,
        base.alpha,
        base.previous,
        base.in_stance,
    )


@lru_cache(maxsize=1024)
def _structure(clock: GaitClock, sample: int) -> HorizonStructure:
    step_now = clock.step_at(sample)
    n = clock.n_samples
    refs: list[tuple[int, int, float]] = [
        clock.support_weights(sample + i) for i in range(1, n + 1)
    ]
    used = sorted({a for a, _, _ in refs} | {b for _, b, _ in refs})
    last_free = max(
        j for j in range(step_now, step_now + n + 2) if clock.touchdown_sample(j) <= sample + n
    )
    free = [j for j in range(step_now, last_free + 1) if clock.touchdown_sample(j) > sample]
    fixed = [j for j in used if j not in free]
    if free and free[0] - 1 not in fixed and free[0] - 1 >= 0:
        fixed.append(free[0] - 1)
    fixed = sorted(fixed)

    def rel(j: int) -> int:
        return j if j == INITIAL_STANCE else j - step_now

    slots = fixed + free
    index = {j: s for s, j in enumerate(slots)}
    w_free = np.zeros((n, len(free)))
    w_fixed = np.zeros((n, len(fixed)))
    slot_a = np.zeros(n, dtype=np.int64)
    slot_b = np.zeros(n, dtype=np.int64)
    alpha = np.zeros(n)
    for i, (a, b, al) in enumerate(refs):
        slot_a[i], slot_b[i], alpha[i] = index[a], index[b], al
        for j, w in ((a, 1.0 - al), (b, al)):
            if w == 0.0:
                continue
            if j in free:
                w_free[i, free.index(j)] += w
            else:
                w_fixed[i, fixed.index(j)] += w
    previous = np.array([index[j - 1] for j in free], dtype=np.int64)
    in_stance = np.array([a == INITIAL_STANCE for a, _, _ in refs])
    for arr in (w_free, w_fixed, slot_a, slot_b, alpha, previous, in_stance):
        arr.setflags(write=False)
    return HorizonStructure(
        step=step_now,
        kind=clock.phase_kind(sample),
        fixed=tuple(rel(j) for j in fixed),
        free=tuple(rel(j) for j in free),
        weight_free=w_free,
        weight_fixed=w_fixed,
        slot_a=slot_a,
        slot_b=slot_b,
        alpha=alpha,
        previous=previous,
        in_stance=in_stance,
    )
