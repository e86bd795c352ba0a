"""Push reaction (sec. 7.2, Fig. 7.11) and the recovery sweep, each push a run of the one
loop (:mod:`coexistence.sim.studies`)."""

from __future__ import annotations

import pytest

from coexistence.behaviors.push_recovery import RecoveryCriteria
from coexistence.errors import ParameterError
from coexistence.gait.footsteps import PhaseKind
from coexistence.plants.disturbances import Push
from coexistence.robots.nao import NAO_MPC
from coexistence.sim.studies import push_recovery_sweep, push_run, push_time_at

NAO = NAO_MPC
FIG_7_11 = Push(2.2, impulse=(0.4, 0.0))
"""Fig. 7.11 on the NAO-class set: stepping in place, pushed from behind at t = 2.2 s (mid
single support) with 0.4 N s (a CoM velocity jump of 0.075 m/s)."""


def test_stepping_in_place_pushed_from_behind_steps_forward_and_recovers() -> None:
    run, verdict = push_run("nao", FIG_7_11)
    assert verdict.recovered
    assert not verdict.solver_failed and verdict.min_zmp_margin >= 0.0
    steps = run.recording.footsteps
    before = steps[steps[:, 0] <= FIG_7_11.time]
    after = steps[steps[:, 0] > FIG_7_11.time]
    assert after[:, 1].max() > before[:, 1].max() + 0.005  # it stepped forward


def test_unpushed_stepping_in_place_stays_put() -> None:
    run, verdict = push_run("nao", Push(2.2, impulse=(1e-9, 0.0)))
    assert verdict.recovered
    assert abs(run.recording.footsteps[:, 1]).max() < 1e-6


def test_a_huge_push_is_not_recovered() -> None:
    # 6 N s: 1.1 m/s on 5.3 kg, beyond the IS-MPC's recovery ladder (whose widened rung
    # recovers 2 N s from behind, where the nominal QP recovered 1 N s: docs/ismpc.md)
    _, verdict = push_run("nao", Push(2.2, impulse=(6.0, 0.0)))
    assert not verdict.recovered


def test_push_times_land_in_the_asked_phase() -> None:
    from coexistence.gait.ismpc.footstep_timing import GaitClock

    clock = GaitClock(NAO.n_single, NAO.n_double, NAO.n_samples, NAO.n_initial)
    for kind in PhaseKind:
        t = push_time_at(NAO, kind, after=2.0)
        assert t >= 2.0
        assert clock.phase_kind(round(t / NAO.delta)) is kind


def test_sweep_finds_a_bracketed_limit_in_one_direction() -> None:
    sweep = push_recovery_sweep(
        "nao",
        NAO,
        mass=5.3,
        n_directions=1,
        phases=(PhaseKind.DOUBLE_SUPPORT,),
        max_impulse=6.0,  # 2 N s is recovered since the IS-MPC's recovery ladder
        iterations=3,
        criteria=RecoveryCriteria(settle_time=2.0),
    )
    (entry,) = sweep.entries
    assert 0.75 <= entry.impulse < 6.0 and not entry.saturated
    assert entry.velocity_jump == pytest.approx(entry.impulse / 5.3)
    assert sweep.trials == 4 and sweep.resolution == pytest.approx(0.75)


def test_criteria_are_validated() -> None:
    with pytest.raises(ParameterError):
        RecoveryCriteria(settle_time=1.0, window=2.0)
