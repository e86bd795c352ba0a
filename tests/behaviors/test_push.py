"""Push reaction (sec. 7.2, Fig. 7.11) and the recovery sweep."""

from __future__ import annotations

import pytest

from coexistence.behaviors.push_recovery import (
    PushScenario,
    RecoveryCriteria,
    push_recovery_sweep,
    push_time_at,
    simulate_push,
    stepping_in_place_push,
)
from coexistence.errors import ParameterError
from coexistence.gait.footsteps import PhaseKind
from coexistence.robots.nao import NAO_MPC
from coexistence.sim.disturbances import Push

NAO = NAO_MPC


def test_stepping_in_place_pushed_from_behind_steps_forward_and_recovers() -> None:
    run = simulate_push(stepping_in_place_push())
    assert run.verdict.recovered
    assert not run.verdict.solver_failed and run.verdict.min_zmp_margin >= 0.0
    before = run.footsteps[run.footsteps[:, 0] <= run.scenario.push.time]
    after = run.footsteps_after_push()
    assert after[:, 1].max() > before[:, 1].max() + 0.005  # it stepped forward


def test_unpushed_stepping_in_place_stays_put() -> None:
    run = simulate_push(PushScenario(push=Push(2.2, impulse=(1e-9, 0.0))))
    assert run.verdict.recovered
    assert abs(run.footsteps[:, 1]).max() < 1e-6


def test_a_huge_push_is_not_recovered() -> None:
    run = simulate_push(PushScenario(push=Push(2.2, impulse=(3.0, 0.0))))
    assert not run.verdict.recovered


def test_push_times_land_in_the_asked_phase() -> None:
    from coexistence.gait.ismpc.footstep_timing import GaitClock

    clock = GaitClock(NAO.n_single, NAO.n_double, NAO.n_samples, NAO.n_initial)
    for kind in PhaseKind:
        t = push_time_at(NAO, kind, after=2.0)
        assert t >= 2.0
        assert clock.phase_kind(round(t / NAO.delta)) is kind


def test_sweep_finds_a_bracketed_limit_in_one_direction() -> None:
    sweep = push_recovery_sweep(
        NAO,
        mass=5.3,
        n_directions=1,
        phases=(PhaseKind.DOUBLE_SUPPORT,),
        max_impulse=2.0,
        iterations=3,
        criteria=RecoveryCriteria(settle_time=2.0),
    )
    (entry,) = sweep.entries
    assert 0.25 <= entry.impulse < 2.0 and not entry.saturated
    assert entry.velocity_jump == pytest.approx(entry.impulse / 5.3)
    assert sweep.trials == 4 and sweep.resolution == pytest.approx(0.25)


def test_criteria_are_validated() -> None:
    with pytest.raises(ParameterError):
        RecoveryCriteria(settle_time=1.0, window=2.0)
