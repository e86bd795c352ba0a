"""Contact-force limit (manipulation/force_limit.py): the admittance law on a spring contact
F = k max(0, -o - g) (stiffness k, the surface a gap g beyond the target's start)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.errors import ParameterError
from coexistence.manipulation.force_limit import ForceLimiter, ForceLimitParameters

DT = 0.01
PARAMS = ForceLimitParameters(max_force=5.0, desired_force=3.0)
STIFFNESS = 400.0  # N/m, about NAO's hand on a table through its servos


def spring(offset: float, *, stiffness: float = STIFFNESS, gap: float = 0.005) -> float:
    return stiffness * max(0.0, -offset - gap)


def press(limiter: ForceLimiter, scales, **contact) -> list[float]:
    """The force measured at each period while the limiter steps on the spring."""
    forces = []
    for s in scales:
        force = spring(limiter.offset, **contact)
        forces.append(force)
        limiter.step(force, s, DT)
    return forces


def test_converges_to_the_desired_force_below_the_limit():
    limiter = ForceLimiter(PARAMS)
    forces = press(limiter, [1.0] * 400)
    assert forces[-1] == pytest.approx(PARAMS.desired_force, rel=1e-3)
    # first order once in contact (k_a k dt = 0.06 < 1): no overshoot
    assert max(forces) <= PARAMS.desired_force + 1e-9
    assert limiter.offset == pytest.approx(-0.005 - PARAMS.desired_force / STIFFNESS, rel=1e-3)


@pytest.mark.parametrize("scale", [0.0, 0.2, 0.5])
def test_converges_to_the_scaled_limit(scale):
    limiter = ForceLimiter(PARAMS)
    forces = press(limiter, [scale] * 500)
    assert forces[-1] == pytest.approx(scale * PARAMS.max_force, abs=1e-3)
    assert max(forces) <= scale * PARAMS.max_force + 1e-9


def test_retracts_when_the_force_exceeds_the_scaled_limit():
    limiter = ForceLimiter(PARAMS)
    press(limiter, [1.0] * 300)  # pressing with 3 N
    before = limiter.offset
    limiter.step(3.0, 0.4, DT)  # the limit drops to 2 N
    assert limiter.rate > 0.0 and limiter.offset > before
    # k_a (F - F_ref) + k_r (F - limit), F_ref = limit = 2 N
    gain = PARAMS.admittance_gain + PARAMS.retract_gain
    assert limiter.rate == pytest.approx(gain * 1.0)
    forces = press(limiter, [0.4] * 200)
    assert forces[-1] == pytest.approx(2.0, abs=1e-3)
    # the excess decays faster than the admittance alone would pull it
    assert forces[20] < 2.0 + 1.0 * math.exp(-20 * DT * 0.9 * gain * STIFFNESS)
    assert forces[20] > 2.0 + 1.0 * math.exp(-20 * DT * 1.1 * gain * STIFFNESS)


def test_a_slowly_falling_scale_keeps_the_force_below_the_limit():
    limiter = ForceLimiter(ForceLimitParameters(max_force=5.0, desired_force=5.0))
    press(limiter, [1.0] * 300)
    scales = [max(0.2, 1.0 - 0.5 * k * DT) for k in range(300)]  # -0.5 /s, as d_uo shrinks
    forces = press(limiter, scales)
    # lag of a first-order follower of a ramp: rate * time constant = 2.5 N/s * 0.125 s
    for f, s in zip(forces, scales, strict=True):
        assert f <= s * 5.0 + 0.32


@given(
    stiffness=st.floats(50.0, 2000.0), gap=st.floats(0.0, 0.02),
    scales=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=200),
)  # fmt: skip
def test_offset_stays_within_its_bounds_and_rate_limits(stiffness, gap, scales):
    limiter = ForceLimiter(PARAMS)
    for s in scales:
        before = limiter.offset
        limiter.step(spring(before, stiffness=stiffness, gap=gap), s, DT)
        assert -PARAMS.max_depth <= limiter.offset <= PARAMS.max_lift
        step = limiter.offset - before
        assert -PARAMS.max_speed * DT - 1e-12 <= step <= PARAMS.max_retract_speed * DT + 1e-12


def test_free_space_advances_at_the_pressing_speed_down_to_the_depth_bound():
    limiter = ForceLimiter(PARAMS)
    limiter.step(0.0, 1.0, DT)
    assert limiter.rate == pytest.approx(-min(PARAMS.max_speed, PARAMS.admittance_gain * 3.0))
    for _ in range(200):
        limiter.step(0.0, 1.0, DT)
    assert limiter.offset == pytest.approx(-PARAMS.max_depth)


def test_force_reference():
    limiter = ForceLimiter(PARAMS)
    assert limiter.force_reference(1.0) == 3.0
    assert limiter.force_reference(0.4) == pytest.approx(2.0)
    assert limiter.force_reference(0.0) == 0.0


def test_validation():
    with pytest.raises(ParameterError, match="desired_force"):
        ForceLimitParameters(max_force=2.0, desired_force=3.0)
    with pytest.raises(ParameterError, match="admittance_gain"):
        ForceLimitParameters(admittance_gain=0.0)
    with pytest.raises(ParameterError, match="offset"):
        ForceLimiter(PARAMS, offset=-1.0)
    limiter = ForceLimiter(PARAMS)
    with pytest.raises(ParameterError, match="force"):
        limiter.step(-1.0, 1.0, DT)
    with pytest.raises(ParameterError, match="scale"):
        limiter.step(1.0, -0.1, DT)
