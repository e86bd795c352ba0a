"""Swing-foot trajectories: endpoints, zero end velocities, apex."""

import math

import numpy as np
import pytest

from coexistence.errors import ParameterError
from coexistence.gait.footsteps import Footstep, Side
from coexistence.gait.swing import SwingTrajectory

START = Footstep(0.0, 0.05, 0.0, Side.LEFT)
END = Footstep(0.16, 0.07, 0.3, Side.LEFT)


def test_endpoints_apex_and_zero_end_velocity() -> None:
    swing = SwingTrajectory(START, END, t_lift=1.0, t_touch=1.4, apex=0.03)
    pos, yaw = swing.evaluate(np.array([1.0, 1.2, 1.4]))
    np.testing.assert_allclose(pos[0], [0.0, 0.05, 0.0], atol=1e-15)
    np.testing.assert_allclose(pos[2], [0.16, 0.07, 0.0], atol=1e-15)
    assert pos[1, 2] == pytest.approx(0.03)
    assert yaw[2] == pytest.approx(0.3)
    vel, yaw_rate = swing.velocity(np.array([1.0, 1.4]))
    np.testing.assert_allclose(vel, 0.0, atol=1e-15)
    np.testing.assert_allclose(yaw_rate, 0.0, atol=1e-15)


def test_velocity_is_derivative_of_position() -> None:
    swing = SwingTrajectory(START, END, t_lift=0.0, t_touch=0.5, apex=0.02)
    t = np.linspace(0.01, 0.49, 50)
    h = 1e-6
    (p1, y1), (p0, y0) = swing.evaluate(t + h), swing.evaluate(t - h)
    vel, yaw_rate = swing.velocity(t)
    np.testing.assert_allclose((p1 - p0) / (2 * h), vel, atol=1e-6)
    np.testing.assert_allclose((y1 - y0) / (2 * h), yaw_rate, atol=1e-6)


def test_yaw_takes_the_short_way_round() -> None:
    a = Footstep(0.0, 0.0, math.pi - 0.1, Side.RIGHT)
    b = Footstep(0.1, 0.0, -math.pi + 0.1, Side.RIGHT)
    _, yaw = SwingTrajectory(a, b, 0.0, 1.0, 0.02).evaluate(np.array([0.5]))
    # Half way the short way round is pi (the long way would pass through 0).
    assert math.cos(yaw[0]) == pytest.approx(-1.0, abs=1e-12)


def test_rejects_bad_swings() -> None:
    with pytest.raises(ParameterError, match="after lift-off"):
        SwingTrajectory(START, END, t_lift=1.0, t_touch=1.0, apex=0.02)
    with pytest.raises(ParameterError, match="same foot"):
        SwingTrajectory(START, Footstep(0.1, -0.05, 0.0, Side.RIGHT), 0.0, 1.0, 0.02)
    with pytest.raises(ParameterError, match="apex"):
        SwingTrajectory(START, END, 0.0, 1.0, -0.02)
    for t_lift, t_touch in ((math.nan, 1.0), (0.0, math.inf), (0.0, math.nan)):
        with pytest.raises(ParameterError, match="swing times"):
            SwingTrajectory(START, END, t_lift, t_touch, 0.02)
