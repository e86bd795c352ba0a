"""Held-clock IS-MPC (stance stage) and the held swing foot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coexistence.errors import ParameterError
from coexistence.gait.footsteps import Footstep, Side
from coexistence.gait.ismpc.prediction import prediction_matrices
from coexistence.gait.ismpc.stance import (
    HeldSwingTrajectory,
    StanceRegionKind,
    StanceStage,
    halfspaces,
    stance_region,
    zmp_box,
)
from coexistence.gait.lipm import LipState, propagate
from coexistence.gait.support import signed_distance
from coexistence.gait.swing import SwingTrajectory
from coexistence.robots.nao import NAO_MPC

P = NAO_MPC
LEFT = Footstep(0.0, 0.0625, 0.0, Side.LEFT)
RIGHT = Footstep(0.0, -0.0625, 0.0, Side.RIGHT)


def test_regions_and_halfspaces() -> None:
    box = zmp_box(LEFT, P)
    np.testing.assert_allclose(box.min(axis=0), [-0.01, 0.0525])
    sole = stance_region((LEFT,), P, margin=0.01)
    assert sole.shape == (4, 2)
    np.testing.assert_allclose(sole.max(axis=0), [0.5 * P.foot.length - 0.01, 0.0625 + 0.034])
    hull = stance_region((LEFT, RIGHT), P, kind=StanceRegionKind.ZMP_BOX)
    a, b = halfspaces(hull)
    for point, inside in (([0.0, 0.0], True), ([0.0, 0.08], False), ([0.02, 0.0], False)):
        assert bool(np.all(a @ np.array(point) <= b + 1e-12)) is inside
        assert (signed_distance(point, hull) >= 0.0) is inside
    with pytest.raises(ParameterError):
        stance_region((), P)
    with pytest.raises(ParameterError):
        stance_region((LEFT,), P, margin=0.1)


def _settle(state: LipState, region: np.ndarray, seconds: float) -> LipState:
    stage = StanceStage(P, prediction_matrices(P.eta, P.delta, P.n_samples))
    for _ in range(round(seconds / P.delta)):
        plan = stage.solve(state, region)
        assert plan is not None
        assert signed_distance(plan.zmp_plan[0], region) >= -1e-7
        state = propagate(state, P.lip, plan.zmp_velocities[0], P.delta)
    return state


def test_stance_stage_stops_a_moving_com_inside_the_region() -> None:
    region = stance_region((LEFT, RIGHT), P)
    state = LipState(np.array([0.0, 0.0]), np.array([0.08, 0.02]), np.array([0.0, 0.0]))
    final = _settle(state, region, 2.5)
    assert np.linalg.norm(final.com_velocity) < 1e-3
    assert np.linalg.norm(final.com - final.zmp) < 1e-3
    assert signed_distance(final.zmp, region) >= -1e-7


def test_stance_stage_is_infeasible_when_the_capture_point_is_far_outside() -> None:
    stage = StanceStage(P, prediction_matrices(P.eta, P.delta, P.n_samples))
    region = stance_region((LEFT,), P)
    state = LipState(np.array([0.0, 0.06]), np.array([0.6, 0.0]), np.array([0.0, 0.06]))
    assert stage.solve(state, region) is None


def test_held_swing_stays_then_lands_on_its_lift_off() -> None:
    swing = SwingTrajectory(LEFT, Footstep(0.05, 0.0625, 0.1, Side.LEFT), 1.0, 1.2, 0.02)
    held = HeldSwingTrajectory.hold(swing, 1.1, descent_duration=0.2)
    position, _ = held.evaluate(1.1)
    np.testing.assert_allclose(position, swing.evaluate(1.1)[0])
    assert position[2] == pytest.approx(0.02)
    np.testing.assert_allclose(held.evaluate(5.0)[0], position)
    assert held.landing_time == math.inf
    down = held.released(2.0)
    assert down.landing_time == pytest.approx(2.2) and down.t_touch == pytest.approx(2.2)
    np.testing.assert_allclose(down.evaluate(1.9)[0], position)
    np.testing.assert_allclose(down.evaluate(2.2)[0], [LEFT.x, LEFT.y, 0.0], atol=1e-15)
    assert float(down.evaluate(2.2)[1]) == pytest.approx(LEFT.yaw)
    mid = down.evaluate(2.1)[0]
    assert 0.0 < mid[2] < position[2]
    # velocity is the derivative of the position
    h = 1e-6
    numeric = (down.evaluate(2.05 + h)[0] - down.evaluate(2.05 - h)[0]) / (2 * h)
    np.testing.assert_allclose(down.velocity(2.05)[0], numeric, rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(down.velocity(3.0)[0], 0.0)
    assert HeldSwingTrajectory.hold(held, 3.0, descent_duration=0.2) is held
