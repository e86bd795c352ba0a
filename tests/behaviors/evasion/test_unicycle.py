"""Tests of the closed-form evasion unicycle (eq. 5.6-5.11) against eq. 5.1-5.5 integrated."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.behaviors.evasion.unicycle import EvasionUnicycle
from coexistence.errors import ParameterError


def integrate_reference(v_bar: float, k: float, theta_eva: float, t_end: float, dt: float):  # type: ignore[no-untyped-def]
    """Slow, obvious reference: RK4 on eq. 5.1-5.3 under eq. 5.4-5.5 with a fixed step ``dt``.

    omega = k sign(theta_eva - theta) is evaluated at the start of each step; a step that would
    carry theta past theta_eva is split at the crossing, after which the discontinuous law is in
    its sliding mode theta = theta_eva (Filippov: the equivalent omega is 0). Without the split
    the law chatters within k dt of theta_eva and the position drifts by O(v k dt t).
    Returns times (n,) and poses (n, 3).
    """

    def rk4(state: np.ndarray, omega: float, h: float) -> np.ndarray:
        def f(s: np.ndarray) -> np.ndarray:
            return np.array([v_bar * math.cos(s[2]), v_bar * math.sin(s[2]), omega])

        k1 = f(state)
        k2 = f(state + 0.5 * h * k1)
        k3 = f(state + 0.5 * h * k2)
        k4 = f(state + h * k3)
        return state + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)

    n = round(t_end / dt)
    out = np.empty((n + 1, 3))
    x = np.zeros(3)
    out[0] = x
    sliding = theta_eva == 0.0
    for i in range(n):
        if sliding:
            x = rk4(x, 0.0, dt)
        else:
            omega = k * float(np.sign(theta_eva - x[2]))
            to_cross = (theta_eva - x[2]) / omega
            if to_cross <= dt:
                x = rk4(rk4(x, omega, to_cross), 0.0, dt - to_cross)
                sliding = True
            else:
                x = rk4(x, omega, dt)
        out[i + 1] = x
    return np.arange(n + 1) * dt, out


@pytest.mark.parametrize(
    "theta_eva",
    [0.0, 0.3, -0.3, math.pi / 2, -math.pi / 2, math.pi - 1e-3, -(math.pi - 1e-3), math.pi],
)
@pytest.mark.parametrize("v_bar", [-0.04, 0.1])
def test_closed_form_equals_fine_integration(theta_eva: float, v_bar: float) -> None:
    k = 0.2 if v_bar == -0.04 else 0.7
    uni = EvasionUnicycle(v_bar, k, theta_eva)
    t, reference = integrate_reference(v_bar, k, theta_eva, uni.t_s + 5.0, dt=2e-3)
    closed = uni.poses(t)
    assert np.max(np.abs(closed - reference)) < 1e-9


@pytest.mark.parametrize("theta_eva", [1.0, -1.0, math.pi, -math.pi, 3.1, -3.1])
def test_alignment_time_and_final_heading(theta_eva: float) -> None:
    uni = EvasionUnicycle(-0.04, 0.2, theta_eva)
    assert uni.t_s == pytest.approx(abs(theta_eva) / 0.2)
    before, at, after = uni.poses(np.array([0.999 * uni.t_s, uni.t_s, uni.t_s + 10.0]))
    assert math.copysign(1.0, before[2]) == math.copysign(1.0, theta_eva)
    assert abs(before[2]) < abs(theta_eva)
    assert at[2] == pytest.approx(theta_eva, abs=1e-12)
    assert after[2] == theta_eva
    # straight line after t_s: travelled along -heading (backwards) at |v_bar|
    direction = (after[:2] - at[:2]) / 10.0
    np.testing.assert_allclose(
        direction, -0.04 * np.array([math.cos(theta_eva), math.sin(theta_eva)]), atol=1e-12
    )


def test_arc_is_a_backward_circle_of_radius_v_over_k() -> None:
    uni = EvasionUnicycle(-0.04, 0.2, math.pi / 2)  # turn left, recede to the right
    t = np.linspace(0.0, uni.t_s, 50)
    p = uni.poses(t)
    centre = np.array([0.0, -uni.radius])  # y(t) = v_bar (1 - cos kt) / k <= 0
    np.testing.assert_allclose(np.hypot(*(p[:, :2] - centre).T), uni.radius, atol=1e-12)
    assert np.all(p[1:, 0] < 0.0) and np.all(p[1:, 1] < 0.0)
    np.testing.assert_allclose(p[-1], [-0.2, -0.2, math.pi / 2], atol=1e-12)


@given(
    theta=st.floats(-math.pi, math.pi),
    v=st.floats(0.01, 0.5).map(lambda s: -s),
    k=st.floats(0.05, 2.0),
    t=st.floats(1e-3, 60.0),
)
def test_closed_form_derivative_is_the_unicycle_model(
    theta: float, v: float, k: float, t: float
) -> None:
    uni = EvasionUnicycle(v, k, theta)
    h = 1e-5
    if abs(t - uni.t_s) < 2 * h:
        return
    lo, hi = uni.poses(np.array([t - h, t + h]))
    rate = (hi - lo) / (2 * h)
    heading = float(uni.poses(t)[2])
    vs, omega = uni.inputs(t)
    np.testing.assert_allclose(
        rate, [vs * math.cos(heading), vs * math.sin(heading), omega], atol=1e-6
    )


def test_inputs_and_rest_before_start() -> None:
    uni = EvasionUnicycle(-0.04, 0.2, -1.0)
    v, omega = uni.inputs(np.array([-1.0, 0.0, 4.9, 5.0, 20.0]))
    np.testing.assert_allclose(v, [0.0, -0.04, -0.04, -0.04, -0.04])
    np.testing.assert_allclose(omega, [0.0, -0.2, -0.2, 0.0, 0.0])
    np.testing.assert_allclose(uni.poses(-3.0), [0.0, 0.0, 0.0])


@pytest.mark.parametrize(
    ("v_bar", "k", "theta"),
    [(0.0, 0.2, 1.0), (-0.04, 0.0, 1.0), (-0.04, 0.2, 3.2), (-0.04, 0.2, math.nan)],
)
def test_invalid_unicycles_are_refused(v_bar: float, k: float, theta: float) -> None:
    with pytest.raises(ParameterError):
        EvasionUnicycle(v_bar, k, theta)
