"""Wilson intervals and percentiles against closed forms."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.campaigns.records import EpisodeRecord
from coexistence.campaigns.statistics import Z95, MetricStats, summarize, wilson_interval
from coexistence.campaigns.verdicts import Criterion
from coexistence.errors import ParameterError


@pytest.mark.parametrize("n", [1, 5, 20, 500])
def test_wilson_at_zero_and_all(n):
    # k = 0: [0, z^2 / (n + z^2)]; k = n: the mirror image
    assert wilson_interval(0, n) == pytest.approx((0.0, Z95**2 / (n + Z95**2)))
    low, high = wilson_interval(n, n)
    assert high == pytest.approx(1.0) and low == pytest.approx(n / (n + Z95**2))


def test_wilson_textbook_value():
    # 8 of 10: Wilson 95% interval [0.4902, 0.9433] (Newcombe 1998, table I method 3)
    low, high = wilson_interval(8, 10)
    assert low == pytest.approx(0.4902, abs=5e-4) and high == pytest.approx(0.9433, abs=5e-4)


@given(st.integers(1, 2000), st.data())
def test_wilson_contains_the_rate_and_is_symmetric(n, data):
    k = data.draw(st.integers(0, n))
    low, high = wilson_interval(k, n)
    assert 0.0 <= low <= k / n <= high <= 1.0
    mirror = wilson_interval(n - k, n)
    assert mirror[0] == pytest.approx(1.0 - high, abs=1e-12)
    assert high - low < 2 * Z95 * math.sqrt(0.25 / n) + 1e-12  # never wider than Wald at p=1/2


def test_wilson_refuses_bad_counts():
    with pytest.raises(ParameterError):
        wilson_interval(3, 2)


def test_percentiles_ignore_non_finite():
    s = MetricStats.of("x", [1.0, 2.0, 3.0, 4.0, math.inf, math.nan])
    assert s.n == 4 and s.p50 == 2.5 and s.min == 1.0 and s.max == 4.0
    assert s.p5 == pytest.approx(np.percentile([1, 2, 3, 4], 5))


def test_criteria():
    metrics = {"fell": False, "min_separation_m": {"a": 0.3}, "mode": "idle"}
    assert Criterion("fell", equals=False).check(metrics).passed
    assert not Criterion("fell", equals=True).check(metrics).passed
    assert Criterion("min_separation_m.a", min=0.2).check(metrics).passed
    assert not Criterion("min_separation_m.a", max=0.2).check(metrics).passed
    assert Criterion("mode", equals="idle").check(metrics).passed
    missing = Criterion("nope", equals=False).check(metrics)
    assert not missing.passed and "absent" in missing.detail
    assert not Criterion("fell", min=0.0).check(metrics).passed  # a bool is not a number


def test_expectation_verdicts_not_evaluated_is_not_a_pass():
    from coexistence.campaigns.verdicts import expectation_verdicts

    metrics = {"expectations": [
        {"expectation": "a", "passed": True, "detail": "ok", "status": "passed"},
        {"expectation": "b", "passed": False, "detail": "late", "status": "not_evaluated"},
        {"expectation": "c", "passed": False, "detail": "no", "status": "failed"},
    ]}  # fmt: skip
    got = [(v.name, v.passed) for v in expectation_verdicts(metrics)]
    assert got == [("expect: a", True), ("expect: b", False), ("expect: c", False)]


def _summary(n_run):
    records = [EpisodeRecord(i, 0, {}, True, None, wall_time_s=1.0) for i in range(4)]
    return summarize(records, campaign="c", description="", scenario="s", metrics=(),
                     executor="local", workers=2, wall_time_s=30.0, n_run=n_run)  # fmt: skip


def test_the_rate_counts_the_episodes_run_now():
    assert "4 episodes, 0 errors, 30.0 s on 2 local worker(s) (8.0 episodes/min)" in (
        _summary(None).table()
    )
    assert "4 episodes (3 resumed), 0 errors" in _summary(1).table()
    assert "(2.0 episodes/min)" in _summary(1).table()  # 1 episode in 30 s
    assert "(none run now)" in _summary(0).table()
