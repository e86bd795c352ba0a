"""The sensor's sample clock: a rate read by a faster loop gives that rate, not the loop's
quantisation of it (a 30 Hz perception read at 100 Hz sampled every 40 ms, 25 Hz, before)."""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from coexistence.perception.sample_clock import next_sample_time
from coexistence.sim.perception import PerceptionSection, ScenePerception
from coexistence.sim.world_spec import Crowd


def _sample_times(rate: float, dt: float, duration: float) -> list[float]:
    perception = ScenePerception(PerceptionSection(rate=rate, robot_radius=0.15), Crowd(()), ())
    times = []
    for k in range(round(duration / dt)):
        seen = perception.observe(k * dt, np.zeros(2))
        if not times or seen.time != times[-1]:
            times.append(seen.time)
    return times


def test_a_30_hz_perception_read_at_100_hz_samples_30_times_a_second() -> None:
    times = _sample_times(30.0, 0.01, 10.0)
    assert len(times) == 300  # 0, 0.04, 0.07, 0.10, 0.14, ...: one per multiple of 1/30 s
    assert times[:5] == [0.0, 0.04, 0.07, 0.1, 0.14]
    gaps = np.diff(times)
    assert gaps.max() <= 0.04 + 1e-9 and gaps.min() >= 0.03 - 1e-9


@given(
    rate=st.floats(0.5, 200.0),
    dt=st.sampled_from([0.001, 0.005, 0.01, 0.02]),
)
def test_every_sample_is_the_first_tick_at_or_after_a_multiple_of_the_period(rate, dt) -> None:
    period = 1.0 / rate
    times = _sample_times(rate, dt, 3.0)
    for a, b in itertools.pairwise(times):
        # the sample after a is read at the first tick at or after the next multiple
        due = next_sample_time(a, period)
        assert due > a
        assert b >= due - 1e-9 and b < max(due, a) + dt + 1e-9
    # no drift: as many samples as multiples of the period in [0, 3 s), at most one per tick
    expected = min(int(np.ceil(3.0 / period - 1e-9)), round(3.0 / dt))
    assert abs(len(times) - expected) <= 1
