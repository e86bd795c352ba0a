"""Tests of the contact-based gait-phase detector (touch-down / lift-off with hysteresis and
debounce)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coexistence.control.gait_phase import (
    ContactEventKind,
    FootForces,
    GaitPhaseDetector,
    GaitPhaseParameters,
)
from coexistence.errors import LifecycleError, ParameterError, SensorInputError
from coexistence.gait.footsteps import Side

W = 50.0  # N
DT = 0.01


def _run(detector: GaitPhaseDetector, left: list[float], right: list[float]):
    return [
        detector.update(k * DT, FootForces(lf, rf))
        for k, (lf, rf) in enumerate(zip(left, right, strict=True))
    ]


def test_a_step_with_an_impact_bounce() -> None:
    """Left stance throughout; the right foot lifts off (loaded 13 % at the planned lift-off,
    as NAO's does), swings, lands 3 samples into a ramp and bounces to 0 N for one sample."""
    right = [0.5 * W, 0.13 * W, 0.04 * W, 0.0, 0.0, 0.0, 0.0, 0.2 * W, 0.8 * W, 0.0, 0.9 * W]
    left = [W] * len(right)
    detector = GaitPhaseDetector(GaitPhaseParameters(), weight=W)
    states = _run(detector, left, right)
    # lift-off: below 5 % from sample 2 on, confirmed 20 ms later (sample 4)
    assert [s.right for s in states[:4]] == [True] * 4
    assert not states[4].right and states[4].right_since == pytest.approx(2 * DT)
    (event,) = states[4].events
    assert event.kind is ContactEventKind.LIFT_OFF and event.side is Side.RIGHT
    assert event.time == pytest.approx(0.02) and event.confirmed == pytest.approx(0.04)
    # touch-down: above 15 % at sample 7, confirmed 10 ms later (sample 8)
    assert not states[7].right and states[8].right
    assert states[8].right_since == pytest.approx(7 * DT)
    assert states[8].events[0].kind is ContactEventKind.TOUCH_DOWN
    # the one-sample bounce to 0 N is debounced away
    assert states[9].right and states[10].right and not states[9].events
    assert all(s.left for s in states) and states[-1].double_support
    assert states[-1].down == frozenset({Side.LEFT, Side.RIGHT})


def test_hysteresis_band_holds_the_state() -> None:
    """A force wandering between the two thresholds (5-15 % of W) never changes the state,
    whichever state the foot started in."""
    band = [0.06 * W, 0.14 * W, 0.1 * W, 0.07 * W, 0.149 * W] * 4
    for initial in (True, False):
        detector = GaitPhaseDetector(weight=W, initial=(initial, initial))
        states = _run(detector, band, band)
        assert all(s.left is initial and s.right is initial and not s.events for s in states)


def test_zero_debounce_is_a_schmitt_trigger() -> None:
    detector = GaitPhaseDetector(
        GaitPhaseParameters(touch_down_time=0.0, lift_off_time=0.0), weight=W, initial=(False,) * 2
    )
    s = detector.update(0.0, FootForces(0.2 * W, 0.0))
    assert s.left and not s.right and s.left_since == 0.0


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0.0, 1.2), min_size=1, max_size=60), st.integers(0, 3))
def test_against_a_reference_schmitt_trigger_with_debounce(
    fractions: list[float], hold_samples: int
) -> None:
    """Against an independent formulation: the state flips at sample k iff samples
    k - hold .. k are all beyond the threshold of the current state (and not at k - 1)."""
    p = GaitPhaseParameters(touch_down_time=hold_samples * DT, lift_off_time=hold_samples * DT)
    detector = GaitPhaseDetector(p, weight=W)
    got = [s.left for s in _run(detector, [f * W for f in fractions], [W] * len(fractions))]
    down, run, expected = True, 0, []
    for f in fractions:
        beyond = f < p.lift_off_fraction if down else f > p.touch_down_fraction
        run = run + 1 if beyond else 0
        if run == hold_samples + 1:
            down, run = not down, 0
        expected.append(down)
    assert got == expected


def test_bad_readings_and_order_are_refused() -> None:
    detector = GaitPhaseDetector(weight=W)
    detector.update(0.0, FootForces(W, W))
    with pytest.raises(SensorInputError, match="finite"):
        detector.update(0.01, FootForces(math.nan, W))
    assert detector.state.time == 0.0  # unchanged
    with pytest.raises(LifecycleError, match="increasing"):
        detector.update(0.0, FootForces(W, W))


@pytest.mark.parametrize(
    "kwargs",
    [
        {"lift_off_fraction": 0.2, "touch_down_fraction": 0.1},  # no hysteresis band
        {"lift_off_fraction": 0.0},
        {"touch_down_fraction": 1.5},
        {"touch_down_time": -0.01},
        {"lift_off_time": math.inf},
    ],
)
def test_parameters_are_validated(kwargs: dict[str, float]) -> None:
    with pytest.raises(ParameterError):
        GaitPhaseParameters(**kwargs)


def test_weight_is_validated() -> None:
    with pytest.raises(ParameterError):
        GaitPhaseDetector(weight=0.0)
