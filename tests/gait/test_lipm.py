"""LIP dynamics (eq. 3.1-3.5, 3.10) and capture point (eq. 5.15)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from coexistence.errors import CoexistenceError, ParameterError
from coexistence.gait.lipm import (
    LipModel,
    LipState,
    capture_point,
    extended_discretization,
    from_components,
    propagate,
    stable_component,
    unstable_component,
)

finite = st.floats(-1.0, 1.0)


def test_eta_is_sqrt_g_over_height() -> None:
    assert LipModel(com_height=0.981, gravity=9.81).eta == pytest.approx(math.sqrt(10.0))


@pytest.mark.parametrize("height", [0.0, -0.2, float("nan"), float("inf")])
def test_non_positive_or_nan_height_is_rejected(height: float) -> None:
    with pytest.raises(ParameterError, match="com_height"):
        LipModel(com_height=height)


def test_state_rejects_nan_and_bad_shapes() -> None:
    with pytest.raises(CoexistenceError, match="finite"):
        LipState(com=np.array([0.0, np.nan]), com_velocity=np.zeros(2), zmp=np.zeros(2))
    with pytest.raises(CoexistenceError, match="shape"):
        LipState(com=np.zeros(3), com_velocity=np.zeros(2), zmp=np.zeros(2))


@given(finite, finite, st.floats(1.0, 10.0))
def test_components_invert(x: float, v: float, eta: float) -> None:
    xu, xs = unstable_component(x, v, eta), stable_component(x, v, eta)
    c, cd = from_components(xu, xs, eta)
    assert c == pytest.approx(x, abs=1e-12)
    assert cd == pytest.approx(v, abs=1e-12)
    assert capture_point(x, v, eta) == pytest.approx(xu)


def test_extended_discretization_equals_matrix_exponential() -> None:
    eta, delta = 6.1, 0.01
    a_c = np.array([[0.0, 1.0, 0.0], [eta**2, 0.0, -(eta**2)], [0.0, 0.0, 0.0]])
    big = np.zeros((4, 4))
    big[:3, :3] = a_c
    big[2, 3] = 1.0  # input zdot drives z
    phi = expm(big * delta)
    a_d, b_d = extended_discretization(eta, delta)
    np.testing.assert_allclose(a_d, phi[:3, :3], atol=1e-12)
    np.testing.assert_allclose(b_d, phi[:3, 3], atol=1e-12)


@given(st.lists(finite, min_size=6, max_size=6), st.floats(0.01, 0.5))
def test_propagate_matches_numerical_integration(values: list[float], duration: float) -> None:
    model = LipModel(com_height=0.26)
    eta = model.eta
    state = LipState(
        com=np.array(values[0:2]) * 0.1,
        com_velocity=np.array(values[2:4]) * 0.3,
        zmp=np.array(values[4:6]) * 0.1,
    )
    zdot = np.array([0.2, -0.1])

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        c, v = y[:2], y[2:]
        z = state.zmp + zdot * t
        return np.concatenate([v, eta**2 * (c - z)])

    sol = solve_ivp(
        rhs,
        (0.0, duration),
        np.concatenate([state.com, state.com_velocity]),
        rtol=1e-11,
        atol=1e-13,
    )
    out = propagate(state, model, zdot, duration)
    np.testing.assert_allclose(out.com, sol.y[:2, -1], atol=1e-8)
    np.testing.assert_allclose(out.com_velocity, sol.y[2:, -1], atol=1e-7)
    np.testing.assert_allclose(out.zmp, state.zmp + zdot * duration, atol=1e-14)


def test_zmp_on_capture_point_brings_com_to_rest_there() -> None:
    """With the ZMP held at the capture point (eq. 5.15), x_u is constant and x_s decays: the
    CoM converges to the capture point (0-step capturability)."""
    model = LipModel(com_height=0.26)
    state = LipState(com=np.array([0.0, 0.0]), com_velocity=np.array([0.3, -0.1]), zmp=np.zeros(2))
    cp = state.capture_point(model)
    state = LipState(com=state.com, com_velocity=state.com_velocity, zmp=cp)
    final = propagate(state, model, np.zeros(2), 3.0)
    np.testing.assert_allclose(final.com, cp, atol=1e-6)
    np.testing.assert_allclose(final.com_velocity, 0.0, atol=1e-6)
    np.testing.assert_allclose(final.capture_point(model), cp, atol=1e-9)
