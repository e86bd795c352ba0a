"""Pursuit-evasion with two IS-MPC humanoids (Fig. 7.5, 7.7-7.10)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coexistence.errors import ParameterError
from coexistence.gait.locomotion import SolveStatus
from coexistence.robots.nao import NAO_MPC
from coexistence.sim.pursuit_humanoids import (
    HumanoidPursuitEvasionParameters,
    HumanoidPursuitEvasionResult,
    PursuitEvasionScenario,
    pe_complex,
    pe_cylinder,
    pe_free,
    pe_wall,
    simulate_humanoid_pursuit_evasion,
)

LAMBDA = HumanoidPursuitEvasionParameters().adaptation.safety_distance


def _no_failure(result: HumanoidPursuitEvasionResult) -> None:
    for statuses in result.status:
        assert SolveStatus.FAILED not in statuses
    assert np.all(np.isfinite(result.com))


def test_humanoids_converge_to_the_limit_cycle() -> None:
    """Fig. 7.5: relative orientation pi/2, both on circles of radius v/k = 0.5 m."""
    result = pe_free(70.0).run()
    _no_failure(result)
    cycle = result.limit_cycle(tail=2.0 * math.pi / 0.2)
    assert cycle.relative_orientation == pytest.approx(math.pi / 2, abs=0.1)
    assert cycle.radius == pytest.approx(0.5, rel=0.1)
    assert cycle.pursuer_circle.residual < 0.03 and cycle.evader_circle.residual < 0.03


def test_short_game_tracks_the_unicycle_speed() -> None:
    result = pe_free(12.0).run()
    _no_failure(result)
    late = result.t >= 4.0
    for r in (0, 1):
        path = result.com[r][late]
        net = np.linalg.norm(np.diff(path[::60], axis=0), axis=1).sum() / (result.t[-1] - 4.0)
        assert net == pytest.approx(0.1, rel=0.2)  # v_bar = 0.1 m/s (the CoM sway averaged out)
    assert np.all(np.abs(result.omega) <= 0.2 + 1e-12)


def _clearance_case(scenario: PursuitEvasionScenario) -> HumanoidPursuitEvasionResult:
    result = scenario.run()
    _no_failure(result)
    assert result.min_half_plane_margin >= -1e-9  # no planned footstep beyond any B line
    assert result.clearance() >= LAMBDA - 1e-9
    return result


@pytest.mark.slow
def test_cylinder_keeps_the_clearance_and_deforms_the_paths() -> None:
    with_obstacle = _clearance_case(pe_cylinder(30.0))
    free = pe_free(30.0).run()
    gap = np.linalg.norm(with_obstacle.com[0] - free.com[0], axis=1)
    assert gap.max() > 0.1  # Fig. 7.8: the obstacle bends the pursuer's path


@pytest.mark.slow
def test_wall_keeps_the_clearance() -> None:
    _clearance_case(pe_wall(30.0))


@pytest.mark.slow
def test_complex_environment_keeps_the_clearance() -> None:
    _clearance_case(pe_complex(30.0))


def test_parameters_are_validated() -> None:
    with pytest.raises(ParameterError, match="control period"):
        HumanoidPursuitEvasionParameters(mpc=NAO_MPC.replace(delta=0.02, horizon=0.6))
    with pytest.raises(ParameterError):
        simulate_humanoid_pursuit_evasion(
            (0.0, 0.0), (1.0, 0.0, 0.0), HumanoidPursuitEvasionParameters(), duration=1.0
        )
