"""ISO/TS 15066 protective separation distance and the separation-monitoring mode."""

import numpy as np
import pytest

from coexistence.errors import ParameterError
from coexistence.safety import (
    DEFAULT_HUMAN_SPEED,
    RobotState,
    SafetyInputs,
    SafetySupervisor,
    SeparationParameters,
    SupervisorConfig,
    Thresholds,
    protective_separation_distance,
    separation_terms,
)
from coexistence.safety.separation import protective_separation_distances

P = SeparationParameters(
    reaction_time=0.1,
    intrusion_distance=0.1,
    human_uncertainty=0.05,
    robot_uncertainty=0.02,
)


def test_analytic_value() -> None:
    # S_h = 1.0 (0.1 + 0.5), S_r = 0.4 * 0.1, S_s = 0.2, C + Z_d + Z_r = 0.17.
    expected = 0.6 + 0.04 + 0.2 + 0.17
    kw = {"human_speed": 1.0, "robot_speed": 0.4, "stopping_time": 0.5, "stopping_distance": 0.2}
    assert protective_separation_distance(P, **kw) == pytest.approx(expected)
    assert separation_terms(P, **kw).total == pytest.approx(expected)


def test_unknown_human_speed_is_1_6() -> None:
    assert DEFAULT_HUMAN_SPEED == 1.6
    terms = separation_terms(P, robot_speed=0.0, stopping_time=0.4, stopping_distance=0.0)
    assert terms.s_h == pytest.approx(1.6 * 0.5)


def test_measured_closing_speed_above_assumption_raises_human_speed() -> None:
    slow = protective_separation_distance(P, human_speed=0.5, robot_speed=0.0, d_uo_rate=-0.4)
    fast = protective_separation_distance(P, human_speed=0.5, robot_speed=0.0, d_uo_rate=-2.5)
    assert slow == pytest.approx(
        protective_separation_distance(P, human_speed=0.5, robot_speed=0.0)
    )
    assert fast - slow == pytest.approx(2.0 * (0.1 + P.default_stopping_time))


def test_parameters_validated() -> None:
    with pytest.raises(ParameterError, match="reaction_time"):
        SeparationParameters(reaction_time=0.0)
    with pytest.raises(ParameterError, match="intrusion_distance"):
        SeparationParameters(intrusion_distance=-0.1)


def test_fixed_threshold_mode_is_the_default() -> None:
    assert SupervisorConfig().separation is None
    out = SafetySupervisor().tick(SafetyInputs(0.0, 0.6, 0.0, 1.0, robot_speed=1.0))
    assert out.d_stop == Thresholds().d_stop and out.state is RobotState.IDLE


def test_separation_mode_computes_d_stop_each_tick() -> None:
    sup = SafetySupervisor(SupervisorConfig(separation=P))
    slow = sup.tick(
        SafetyInputs(
            0.0,
            5.0,
            0.0,
            1.0,
            human_speed=0.0,
            robot_speed=0.0,
            stopping_time=0.0,
            stopping_distance=0.0,
        )
    )
    assert slow.d_stop == Thresholds().d_stop  # S_p below the fixed radius: the radius holds
    fast = sup.tick(
        SafetyInputs(
            0.01,
            2.0,
            0.0,
            1.0,
            human_speed=1.6,
            robot_speed=0.5,
            stopping_time=1.0,
            stopping_distance=0.3,
        )
    )
    expected = 1.6 * 1.1 + 0.05 + 0.3 + 0.17
    assert fast.d_stop == pytest.approx(expected)
    assert fast.state is RobotState.STOPPING  # 2.0 m < S_p: E1 at a distance the fixed mode allows


def test_the_array_form_matches_the_scalar_s_p() -> None:
    """protective_separation_distances elementwise equals protective_separation_distance."""
    params = SeparationParameters(reaction_time=0.05, intrusion_distance=0.02)
    v_h = np.array([0.0, 0.3, 1.4, 1.6])
    v_r = np.array([0.0, 0.1, 0.0, 0.15])
    s_s = v_r * 1.1
    out = protective_separation_distances(
        params, human_speed=v_h, robot_speed=v_r, stopping_time=1.1, stopping_distance=s_s
    )
    for i in range(4):
        scalar = protective_separation_distance(
            params,
            human_speed=float(v_h[i]),
            robot_speed=float(v_r[i]),
            stopping_time=1.1,
            stopping_distance=float(s_s[i]),
        )
        assert out[i] == pytest.approx(scalar, abs=1e-12)
