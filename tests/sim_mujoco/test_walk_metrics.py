"""The full-body walk's actuator and balance figures in metrics.json: every actuator reported,
torques within the motors' limits, figures consistent with the recording."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coexistence.data import data_dir
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import load_scenario


@pytest.fixture(scope="module")
def walk():
    scenario = load_scenario(data_dir("scenarios") / "fullbody_walk_nao.toml")
    short = dataclasses.replace(
        scenario, scenario=dataclasses.replace(scenario.scenario, duration=1.5)
    )
    result = run_scenario(short)
    return result, result.metrics_json()


def test_every_actuator_is_reported_within_its_limits(walk):
    _, m = walk
    actuators = m["actuators"]
    assert len(actuators) == 23  # NAO: 24 hinges, RHipYawPitch follows LHipYawPitch
    for name, a in actuators.items():
        assert a["peak_torque_nm"] <= a["peak_limit_nm"] * (1 + 1e-9), name
        assert 0.0 <= a["rms_torque_nm"] <= a["peak_torque_nm"] + 1e-12, name
        assert 0.0 <= a["saturated_share"] <= 1.0
        assert a["speed_ratio"] == pytest.approx(a["peak_speed_rad_s"] / a["speed_limit_rad_s"])
    knee = actuators["LKneePitch"]
    assert knee["peak_limit_nm"] == pytest.approx(7.79, abs=0.01)
    assert knee["rms_torque_nm"] > 0.5  # the knee carries the weight
    worst = max(actuators.values(), key=lambda a: a["saturated_share"])
    assert m["max_saturated_share"] == worst["saturated_share"]
    assert m["max_torque_ratio"] <= 1.0 + 1e-9


def test_balance_figures_are_consistent_with_the_recording(walk):
    result, m = walk
    rec = result.recording
    # the CoP-plan error is taken over loaded-foot ticks: a subset of every tick
    gap = np.linalg.norm(rec.zmp - rec.extra["zmp_planned_world"], axis=1)
    assert 0.0 < m["cop_vs_plan_rms_m"] <= m["cop_vs_plan_p95_m"] * 2
    assert m["cop_vs_plan_max_m"] <= float(gap.max()) + 1e-12
    assert m["cop_vs_plan_p95_m"] <= m["cop_vs_plan_max_m"]
    for key in ("cop_on_edge_share", "cop_on_edge_single_support_share", "friction_limit_share"):
        assert 0.0 <= m[key] <= 1.0
    assert 0.0 <= m["friction_use_p99"] <= m["max_friction_use"] + 1e-12
    assert m["max_slip_m"] >= 0.0 and m["max_tilt_rad"] >= 0.0
    # the old full-body com_bounded figure (CoM against the measured CoP) is kept
    com_cop = np.abs(rec.com[:, :2] - rec.zmp).max()
    assert m["max_com_cop_distance_m"] == pytest.approx(float(com_cop))
    # com_bounded is judged against the planned ZMP in the world
    com_plan = np.abs(rec.com[:, :2] - rec.extra["zmp_planned_world"]).max()
    assert m["max_com_zmp_distance_m"] == pytest.approx(float(com_plan))
    assert m["com_bounded"] is True


def test_support_margin_of_one_sole_and_of_two():
    """The ZMP margin against analytic distances: one sole (a rectangle), two soles side by
    side (their convex hull), none in contact (both soles)."""
    from coexistence.robots import get_robot
    from coexistence.sim.walk_recorder import support_margin

    foot = get_robot("nao").foot
    hx, hy = 0.5 * foot.length, 0.5 * foot.width
    soles = np.array([[0.0, 0.05, 0.0], [0.0, -0.05, 0.0]])  # left, right: x, y, yaw
    centre_left = np.array([0.0, 0.05])
    assert support_margin(centre_left, soles, True, False, foot) == pytest.approx(min(hx, hy))
    outside = np.array([hx + 0.01, 0.05])
    assert support_margin(outside, soles, True, False, foot) == pytest.approx(-0.01)
    # between the feet: inside the hull of both, 0.05 + hy from its long sides, hx from the ends
    middle = np.zeros(2)
    assert support_margin(middle, soles, True, True, foot) == pytest.approx(min(hx, 0.05 + hy))
    assert support_margin(middle, soles, False, False, foot) == pytest.approx(min(hx, 0.05 + hy))
    assert support_margin(middle, soles, False, True, foot) == pytest.approx(-(0.05 - hy))
    turned = soles.copy()
    turned[0, 2] = np.pi / 2  # the left sole turned a quarter: its long side along y
    assert support_margin(centre_left, turned, True, False, foot) == pytest.approx(min(hx, hy))
    assert support_margin(np.array([hy + 0.002, 0.05]), turned, True, False, foot) == (
        pytest.approx(-0.002)
    )
