"""Scenario expectations: each kind passes and fails where it should."""

from pathlib import Path

import pytest

from coexistence.cli import main
from coexistence.errors import ParameterError
from coexistence.safety import Behavior, RobotState, Thresholds, Timeline, TimelineSample
from coexistence.sim.expectations import Expectation, check_expectations
from coexistence.sim.scenario import SCENARIO_DIR


def timeline() -> Timeline:
    """idle 0-10 s, locomotion with evasion 10-20 s, idle 20-30 s (1 s samples)."""
    samples = []
    for k in range(31):
        moving = 10 <= k < 20
        samples.append(
            TimelineSample(
                float(k),
                RobotState.LOCOMOTION if moving else RobotState.IDLE,
                frozenset({Behavior.EVASION}) if moving else frozenset(),
                1.0,
                0.5,
                1.0,
            )
        )
    return Timeline("t", Thresholds(), tuple(samples), ())


@pytest.mark.parametrize(
    ("expectation", "passed"),
    [
        (Expectation("state_at", time=15.0, state="locomotion"), True),
        (Expectation("state_at", time=25.0, state="locomotion"), False),
        (Expectation("behavior_during", behavior="evasion", start=10.0, end=19.0), True),
        (Expectation("behavior_during", behavior="evasion", start=5.0, end=19.0), False),
        (Expectation("behavior_never", behavior="emergency_stop"), True),
        (Expectation("behavior_never", behavior="evasion", start=0.0, end=30.0), False),
        (Expectation("state_visited", state="idle", start=21.0), True),
        (Expectation("state_visited", state="stopping"), False),
        (Expectation("metric", key="min_zmp_margin_m", min=0.0), True),
        (Expectation("metric", key="min_zmp_margin_m", max=0.001), False),
        (Expectation("metric", key="absent", min=0.0), False),
        (Expectation("no_collision"), True),
        (Expectation("never_fell"), True),
    ],
)
def test_each_kind(expectation: Expectation, passed: bool) -> None:
    metrics = {"min_zmp_margin_m": 0.02, "collision": False, "states_visited": ["idle"]}
    (result,) = check_expectations([expectation], metrics, timeline())
    assert result.passed is passed, result


def test_bad_expectations_are_rejected() -> None:
    with pytest.raises(ParameterError, match="needs time"):
        Expectation("state_at", state="idle")
    with pytest.raises(ParameterError, match="unknown state"):
        Expectation("state_visited", state="dancing")
    with pytest.raises(ParameterError, match="min and/or max"):
        Expectation("metric", key="x")


def test_cli_exits_non_zero_when_an_expectation_fails(tmp_path: Path) -> None:
    text = (SCENARIO_DIR / "zmp_walk.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text + '\n[[expect]]\nkind = "metric"\nkey = "n_footsteps"\nmax = 3\n')
    assert main(["run", str(bad), "--out", str(tmp_path / "o"), "--quiet"]) == 1
    good = tmp_path / "good.toml"
    good.write_text(text + '\n[[expect]]\nkind = "metric"\nkey = "n_footsteps"\nmin = 22\n')
    assert main(["run", str(good), "--out", str(tmp_path / "g"), "--quiet"]) == 0
