"""d_uo rate from its history over a small interval."""

import pytest

from coexistence.errors import ParameterError
from coexistence.safety import DistanceRateEstimator


def test_linear_ramp_gives_its_slope() -> None:
    est = DistanceRateEstimator(window=0.1)
    assert est.update(0.0, 3.0) is None
    rates = [est.update(0.01 * k, 3.0 - 0.8 * 0.01 * k) for k in range(1, 50)]
    assert all(r == pytest.approx(-0.8) for r in rates)


def test_window_anchor_is_the_newest_sample_at_least_window_old() -> None:
    est = DistanceRateEstimator(window=0.1)
    est.update(0.0, 5.0)  # a step long ago
    for k in range(1, 20):
        est.update(0.01 * k, 2.0)
    # The step is out of the window: the rate over the last 0.1 s is zero.
    assert est.update(0.2, 2.0) == pytest.approx(0.0)


def test_reset_forgets_history() -> None:
    est = DistanceRateEstimator()
    est.update(0.0, 1.0)
    est.reset()
    assert est.update(1.0, 2.0) is None


def test_window_must_be_positive() -> None:
    with pytest.raises(ParameterError):
        DistanceRateEstimator(window=0.0)
