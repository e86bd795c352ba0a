"""The person-velocity estimator against straight walkers observed with noise and latency."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coexistence.errors import ParameterError
from coexistence.perception.person_velocity import (
    PersonVelocityEstimator,
    VelocityFilterParameters,
)
from coexistence.safety.inputs import UnexpectedObject

RADIUS = 0.4  # person 0.25 + robot 0.15


def _objects(points: np.ndarray) -> list[UnexpectedObject]:
    """Objects as the scene perception reports them for a robot at the origin."""
    return [
        UnexpectedObject(float(np.linalg.norm(p)) - RADIUS, (float(p[0]), float(p[1]), 0.0))
        for p in points
    ]


def _walk(
    estimator: PersonVelocityEstimator,
    starts: np.ndarray,
    velocities: np.ndarray,
    *,
    duration: float,
    rate: float = 30.0,
    noise: float = 0.01,
    latency: float = 0.0,
    seed: int = 0,
) -> float:
    rng = np.random.default_rng(seed)
    t = 0.0
    for k in range(int(duration * rate)):
        t = k / rate
        scene = starts + max(0.0, t - latency) * velocities
        estimator.update(t, np.zeros(2), _objects(scene + rng.normal(0.0, noise, scene.shape)))
    return t


def test_a_straight_walker_s_velocity_within_four_sigma_of_the_truth() -> None:
    params = VelocityFilterParameters(position_noise=0.01)
    for seed in range(20):
        est = PersonVelocityEstimator(params)
        v = np.array([-1.0, 0.3])
        t = _walk(est, np.array([[3.0, -0.5]]), v[None, :], duration=2.0, seed=seed)
        (e,) = est.estimates(t)
        assert np.all(np.abs(e.velocity - v) <= 4.0 * e.velocity_std + 1e-9)
        assert e.velocity_std < 0.1
        assert e.contact_radius == pytest.approx(RADIUS, abs=1e-9)
        assert e.observations == 60


def test_latency_is_compensated_by_the_prediction() -> None:
    latency = 0.2
    est = PersonVelocityEstimator(VelocityFilterParameters(position_noise=0.002, latency=latency))
    v = np.array([0.8, 0.0])
    start = np.array([[-2.0, 0.3]])
    t = _walk(est, start, v[None, :], duration=1.5, noise=0.002, latency=latency)
    (e,) = est.estimates(t)
    true_now = start[0] + t * v
    assert np.linalg.norm(e.position - true_now) < 0.03  # the delayed sample is 0.16 m behind
    assert np.linalg.norm(start[0] + (t - latency) * v - true_now) == pytest.approx(0.16)


def test_two_crossing_people_keep_their_tracks() -> None:
    est = PersonVelocityEstimator(VelocityFilterParameters(position_noise=0.01))
    starts = np.array([[2.0, 1.0], [2.0, -1.0]])
    velocities = np.array([[-0.6, -0.6], [-0.6, 0.6]])  # they cross at (1, 0) at t = 5/3 s
    t = _walk(est, starts, velocities, duration=3.0)
    estimates = sorted(est.estimates(t), key=lambda e: e.track_id)
    assert len(estimates) == 2
    for e, v in zip(estimates, velocities, strict=True):
        assert np.linalg.norm(e.velocity - v) < 0.15


def test_a_new_track_starts_at_rest_with_the_iso_speed_as_its_uncertainty() -> None:
    est = PersonVelocityEstimator(VelocityFilterParameters())
    est.update(0.0, np.zeros(2), _objects(np.array([[2.0, 0.0]])))
    (e,) = est.estimates(0.0)
    assert np.all(e.velocity == 0.0)
    assert e.velocity_std == pytest.approx(1.6)


def test_a_lost_track_is_dropped_and_far_objects_ignored() -> None:
    est = PersonVelocityEstimator(VelocityFilterParameters(lost_after=0.3, track_range=2.5))
    est.update(0.0, np.zeros(2), _objects(np.array([[2.0, 0.0], [5.0, 0.0]])))
    assert len(est.estimates(0.0)) == 1  # clearance 4.6 m is beyond the track range
    est.update(1.0, np.zeros(2), [])
    assert est.estimates(1.0) == ()


def test_a_repeated_sample_is_ignored() -> None:
    est = PersonVelocityEstimator(VelocityFilterParameters())
    objs = _objects(np.array([[2.0, 0.0]]))
    est.update(0.0, np.zeros(2), objs)
    est.update(0.0, np.zeros(2), objs)
    (e,) = est.estimates(0.0)
    assert e.observations == 1


def test_estimates_asked_again_at_one_time_are_kept_until_the_next_sample() -> None:
    est = PersonVelocityEstimator(VelocityFilterParameters())
    est.update(0.0, np.zeros(2), _objects(np.array([[2.0, 0.0]])))
    first = est.estimates(0.05)
    assert est.estimates(0.05) is first
    assert est.estimates(0.06)[0].time == 0.06  # another time: predicted again
    est.update(0.1, np.zeros(2), _objects(np.array([[1.9, 0.0]])))
    (e,) = est.estimates(0.05)
    assert e.observations == 2  # the new sample is in, not the kept estimate


def test_the_mean_velocity_is_the_least_squares_slope_of_the_last_window() -> None:
    """Against numpy's polyfit of the noisy positions of the last second, and its standard
    deviation against the spread of the slope over 200 seeds (0.007 m/s at 30 Hz)."""
    v = np.array([-0.3, 0.1])
    slopes = []
    for seed in range(200):
        est = PersonVelocityEstimator(VelocityFilterParameters(position_noise=0.01))
        rng = np.random.default_rng(seed)
        seen = []
        for k in range(90):  # 3 s at 30 Hz
            t = k / 30.0
            z = np.array([2.0, -0.5]) + t * v + rng.normal(0.0, 0.01, 2)
            seen.append((t, z))
            est.update(t, np.zeros(2), _objects(z[None, :]))
        (e,) = est.estimates(t)
        window = [(ti, zi) for ti, zi in seen if t - ti <= 1.0]
        times = np.array([ti for ti, _ in window])
        points = np.array([zi for _, zi in window])
        fit = [np.polyfit(times, points[:, i], 1)[0] for i in range(2)]
        np.testing.assert_allclose(e.mean_velocity, fit, atol=1e-10)
        spread = float(np.sum((times - times.mean()) ** 2))
        assert e.mean_velocity_std == pytest.approx(0.01 / math.sqrt(spread))
        slopes.append(e.mean_velocity)
    assert np.std(np.array(slopes), axis=0) == pytest.approx([e.mean_velocity_std] * 2, rel=0.2)
    assert np.mean(np.array(slopes), axis=0) == pytest.approx(v, abs=3.0 * e.mean_velocity_std)


def test_a_new_track_has_no_mean_velocity_before_three_samples() -> None:
    est = PersonVelocityEstimator(VelocityFilterParameters())
    for k in range(2):
        est.update(k / 30.0, np.zeros(2), _objects(np.array([[1.0, 0.0]])))
    (e,) = est.estimates(1 / 30.0)
    assert e.mean_velocity_std == math.inf
    np.testing.assert_array_equal(e.mean_velocity, [0.0, 0.0])


@pytest.mark.parametrize(
    "field,value",
    [("position_noise", 0.0), ("latency", -0.1), ("gate", 0.0), ("track_range", -1.0),
     ("approach_window", 0.0)],
)  # fmt: skip
def test_bad_parameters_are_refused(field: str, value: float) -> None:
    with pytest.raises(ParameterError):
        VelocityFilterParameters(**{field: value})


def test_a_non_finite_sample_time_is_refused() -> None:
    est = PersonVelocityEstimator(VelocityFilterParameters())
    with pytest.raises(ParameterError):
        est.update(math.nan, np.zeros(2), [])
