"""The reference-velocity rate limit (coexistence.gait.reference_limiter, issue 14)."""

from __future__ import annotations

import dataclasses
import itertools
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.errors import ParameterError
from coexistence.gait.locomotion import VelocityReference
from coexistence.gait.reference_limiter import ReferenceRateLimiter, ReferenceRateLimits
from coexistence.robots.jvrc1 import HRP4_MPC

DT = 0.01


def test_a_step_to_rest_ramps_down_at_the_bound_and_arrives():
    # 0.15 m/s to 0 at 0.5 m/s^2: 0.005 m/s per 10 ms period, 30 periods
    limiter = ReferenceRateLimiter(ReferenceRateLimits(linear=0.5, angular=1.0))
    limiter.reset(VelocityReference(vx=0.15))
    out = [limiter.limit(VelocityReference(), DT).vx for _ in range(40)]
    assert out[0] == pytest.approx(0.145)
    assert out[28] == pytest.approx(0.005, abs=1e-12)
    assert out[29] == pytest.approx(0.0, abs=1e-12)
    assert all(v == 0.0 for v in out[30:])  # arrived: the command itself
    assert all(a >= b for a, b in itertools.pairwise(out))


def test_a_reachable_command_passes_unchanged():
    limiter = ReferenceRateLimiter(ReferenceRateLimits(linear=1.0, angular=1.0))
    command = VelocityReference(vx=0.005, vy=-0.005, omega=0.01)
    assert limiter.limit(command, DT) == command


def test_the_yaw_rate_is_limited_apart_from_the_linear_velocity():
    limiter = ReferenceRateLimiter(ReferenceRateLimits(linear=10.0, angular=0.4))
    out = limiter.limit(VelocityReference(vx=0.05, omega=0.2), DT)
    assert out.vx == pytest.approx(0.05)
    assert out.omega == pytest.approx(0.004)


finite = st.floats(-1.0, 1.0, allow_nan=False)


@given(finite, finite, finite, finite, finite, finite, st.floats(0.0, 0.1))
def test_each_change_is_within_the_bound_along_the_way_to_the_command(
    vx0, vy0, w0, vx1, vy1, w1, dt
):
    limits = ReferenceRateLimits(linear=0.3, angular=0.7)
    limiter = ReferenceRateLimiter(limits, VelocityReference(vx0, vy0, w0))
    out = limiter.limit(VelocityReference(vx1, vy1, w1), dt)
    moved = math.hypot(out.vx - vx0, out.vy - vy0)
    wanted = math.hypot(vx1 - vx0, vy1 - vy0)
    assert moved <= limits.linear * dt + 1e-12
    assert moved == pytest.approx(min(wanted, limits.linear * dt), abs=1e-12)
    # on the segment from the last reference to the command: the direction is kept
    cross = (out.vx - vx0) * (vy1 - vy0) - (out.vy - vy0) * (vx1 - vx0)
    assert cross == pytest.approx(0.0, abs=1e-12)
    assert abs(out.omega - w0) == pytest.approx(min(abs(w1 - w0), limits.angular * dt))
    assert limiter.last == out


def test_default_from_the_ismpc_set_is_the_lip_bound_less_the_zmp_error():
    # HRP-4 set: z = 0.72 m, d_x^z = 0.1 m, ell = 0.2 m
    eta2 = HRP4_MPC.lip.gravity / 0.72
    lip = ReferenceRateLimits.for_mpc(HRP4_MPC)
    assert lip.linear == pytest.approx(eta2 * 0.05)
    assert lip.angular == pytest.approx(eta2 * 0.05 / 0.1)
    tracked = ReferenceRateLimits.for_mpc(HRP4_MPC, zmp_error=0.03)
    assert tracked.linear == pytest.approx(eta2 * 0.02)


def test_invalid_values_are_refused():
    with pytest.raises(ParameterError, match="linear"):
        ReferenceRateLimits(linear=0.0, angular=1.0)
    with pytest.raises(ParameterError, match="angular"):
        ReferenceRateLimits(linear=1.0, angular=math.nan)
    with pytest.raises(ParameterError, match="half the ZMP box"):
        ReferenceRateLimits.for_mpc(HRP4_MPC, zmp_error=0.05)
    limiter = ReferenceRateLimiter(ReferenceRateLimits(linear=1.0, angular=1.0))
    for dt in (-0.01, math.nan, math.inf):
        with pytest.raises(ParameterError, match="dt"):
            limiter.limit(VelocityReference(), dt)


def test_limits_are_frozen():
    limits = ReferenceRateLimits(linear=1.0, angular=1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        limits.linear = 2.0  # type: ignore[misc]
