"""Pushes on the reduced model: exact against numerical integration of the forced LIP."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from coexistence.errors import ParameterError
from coexistence.gait.lipm import LipModel, LipState
from coexistence.plants.disturbances import Push
from coexistence.plants.reduced import step_lip

MODEL = LipModel(com_height=0.26)
MASS = 5.3


def test_force_push_equals_integrated_forced_lip() -> None:
    eta = MODEL.eta
    state = LipState(np.array([0.01, -0.02]), np.array([0.1, 0.05]), np.array([0.0, 0.0]))
    zdot = np.array([0.3, -0.2])
    push = Push(time=0.0, force=(4.0, -2.0), duration=1.0)
    dt = 0.01
    f = np.array(push.force)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        z = state.zmp + zdot * t
        return np.concatenate([y[2:], eta**2 * (y[:2] - z) + f / MASS])

    sol = solve_ivp(
        rhs, (0.0, dt), np.concatenate([state.com, state.com_velocity]), rtol=1e-12, atol=1e-14
    )
    nxt = step_lip(state, MODEL, zdot, 0.0, dt, [push], MASS)
    np.testing.assert_allclose(nxt.com, sol.y[:2, -1], atol=1e-10)
    np.testing.assert_allclose(nxt.com_velocity, sol.y[2:, -1], atol=1e-9)
    np.testing.assert_allclose(nxt.zmp, state.zmp + zdot * dt, atol=1e-15)


def test_impulse_is_a_velocity_jump_once() -> None:
    state = LipState.at_rest([0.0, 0.0])
    push = Push(time=0.005, impulse=(0.53, 0.0))
    jumped = step_lip(state, MODEL, np.zeros(2), 0.0, 0.01, [push], MASS)
    assert jumped.com_velocity[0] == pytest.approx(0.1)
    later = step_lip(state, MODEL, np.zeros(2), 0.01, 0.01, [push], MASS)
    assert later.com_velocity[0] == pytest.approx(0.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"time": 1.0}, "exactly one"),
        ({"time": 1.0, "force": (1.0, 0.0)}, "duration"),
        ({"time": 1.0, "impulse": (1.0,)}, "2 components"),
        ({"time": -1.0, "impulse": (1.0, 0.0)}, ">= 0"),
        ({"time": 1.0, "impulse": (float("nan"), 0.0)}, "finite"),
    ],
)
def test_bad_pushes_are_rejected(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        Push(**kwargs)  # type: ignore[arg-type]


def test_a_force_push_rises_linearly_over_its_rise_time() -> None:
    push = Push(time=1.0, force=(10.0, -4.0), duration=3.0, rise_time=1.0)
    np.testing.assert_allclose(push.force_at(0.99), [0.0, 0.0])
    np.testing.assert_allclose(push.force_at(1.25), [2.5, -1.0])
    np.testing.assert_allclose(push.force_at(1.5), [5.0, -2.0])
    np.testing.assert_allclose(push.force_at(3.9), [10.0, -4.0])
    np.testing.assert_allclose(push.force_at(4.0), [0.0, 0.0])
    with pytest.raises(ParameterError, match="rise_time"):
        Push(time=1.0, force=(1.0, 0.0), duration=1.0, rise_time=2.0)
