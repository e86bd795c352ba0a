"""The full body's balance figures (CoP vs plan, CoP on the edge, slip, friction, tilt) on a
standing NAO, against values known from the set-up."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from coexistence.sim.foot_balance import EDGE_DISTANCE, FootBalance, border_distance

from .loop import make_rig


@pytest.fixture(scope="module")
def rig():
    rig = make_rig("nao")
    reference = rig.controller.standing_reference(rig.q)
    rig.run(0.5, lambda t: reference)  # settle the contact transient
    return rig, reference


def _record(rig, reference, balance, planned, seconds=0.3):
    for state in rig.run(seconds, lambda t: reference):
        balance.record(planned(state), state.zmp, state.torso_tilt)


def test_border_distance_of_the_sole_rectangle():
    half = np.array([0.08, 0.044])
    assert border_distance(np.zeros(2), half) == pytest.approx(0.044)
    assert border_distance(np.array([0.079, 0.0]), half) == pytest.approx(0.001)
    assert border_distance(np.array([0.0, -0.05]), half) == pytest.approx(-0.006)
    assert border_distance(np.array([0.079, 0.0]), half) < EDGE_DISTANCE


def test_standing_on_flat_soles_gives_quiet_figures(rig):
    rig, reference = rig
    balance = FootBalance(rig.sim)
    _record(rig, reference, balance, lambda s: s.com[:2])
    f = balance.figures()
    assert f.cop_vs_plan_rms_m < 0.005  # static: CoP = CoM projection
    assert f.cop_on_edge_share == 0.0
    assert f.cop_on_edge_single_support_share == 0.0  # never in single support
    assert f.max_slip_m < 5e-4 and f.max_slip_yaw_rad < 5e-3
    assert f.max_friction_use < 0.2
    assert f.max_tilt_rad < 0.05


def test_cop_error_is_the_offset_of_the_plan(rig):
    rig, reference = rig
    balance = FootBalance(rig.sim)
    offset = np.array([0.03, -0.04])  # m: 5 cm from where the CoP is
    _record(rig, reference, balance, lambda s: s.zmp + offset)
    f = balance.figures()
    assert f.cop_vs_plan_rms_m == pytest.approx(0.05, abs=1e-9)
    assert f.cop_vs_plan_p95_m == pytest.approx(0.05, abs=1e-9)


def test_a_loaded_sole_moved_by_one_centimetre_slipped_one_centimetre(rig):
    rig, _ = rig
    balance = FootBalance(rig.sim)
    state = rig.sim.state()
    balance.record(state.com[:2], state.zmp, state.torso_tilt)
    data = rig.sim.data
    saved = data.qpos.copy()
    data.qpos[0] += 0.01  # the whole robot 1 cm along x, its soles loaded
    mujoco.mj_forward(rig.sim.model, data)
    balance.record(state.com[:2], state.zmp, state.torso_tilt)
    data.qpos[:] = saved
    mujoco.mj_forward(rig.sim.model, data)
    assert balance.figures().max_slip_m == pytest.approx(0.01, rel=1e-6)
