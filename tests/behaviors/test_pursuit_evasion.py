"""Tests of the pursuit-evasion feedback laws and their limit cycle (thesis sec. 5.1.2)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.behaviors.pursuit_evasion import (
    LimitCycle,
    PursuitEvasionParameters,
    PursuitEvasionResult,
    UnicycleGains,
    evader_command,
    evader_heading,
    fit_circle,
    measure_limit_cycle,
    pursuer_command,
    simulate_pursuit_evasion,
)
from coexistence.errors import ParameterError
from coexistence.world.motion import unicycle_step

PARAMS = PursuitEvasionParameters.identical(0.04, 0.2)


def test_pursuer_steers_at_the_line_of_sight() -> None:
    assert pursuer_command((0, 0, 0), (1.0, 1.0), PARAMS) == (0.04, 0.2)
    assert pursuer_command((0, 0, 0), (1.0, -1.0), PARAMS) == (0.04, -0.2)
    assert pursuer_command((0, 0, 0), (1.0, 0.0), PARAMS) == (0.04, 0.0)
    assert pursuer_command((0, 0, 3.0), (-1.0, -0.5), PARAMS)[1] == 0.2  # short way, via pi
    assert pursuer_command((1, 1, 0.3), (1.0, 1.0), PARAMS) == (0.04, 0.0)  # on it: no NaN


def test_evader_steers_orthogonal_to_the_line_of_sight() -> None:
    # pursuer behind on the x axis: the orthogonals are +-pi/2, the nearer one to the heading
    assert evader_heading((1, 0, 1.0), (0.0, 0.0)) == pytest.approx(math.pi / 2)
    assert evader_heading((1, 0, -1.0), (0.0, 0.0)) == pytest.approx(-math.pi / 2)
    assert evader_heading((1, 0, 0.0), (0.0, 0.0)) == pytest.approx(math.pi / 2)  # tie: ccw
    assert evader_command((1, 0, 1.0), (0.0, 0.0), PARAMS) == (0.04, 0.2)
    assert evader_command((1, 0, math.pi / 2), (0.0, 0.0), PARAMS) == (0.04, 0.0)
    assert evader_heading((1, 0, 0.0), (1.0, 0.0)) is None
    assert evader_command((1, 0, 0.0), (1.0, 0.0), PARAMS) == (0.04, 0.0)


def test_simulation_applies_the_public_laws() -> None:
    p0, e0 = np.array([0.0, 0.0, 0.5]), np.array([1.0, 0.5, -2.0])
    r = simulate_pursuit_evasion(p0, e0, PARAMS, duration=0.03)
    p, e = p0.copy(), e0.copy()
    for i in range(1, r.t.size):
        p, e = (
            unicycle_step(p, *pursuer_command(p, e[:2], PARAMS), PARAMS.control_period),
            unicycle_step(e, *evader_command(e, p[:2], PARAMS), PARAMS.control_period),
        )
        np.testing.assert_allclose(r.pursuer[i], p, atol=1e-12)
        np.testing.assert_allclose(r.evader[i], e, atol=1e-12)


def _settled_cycle(
    speed: float,
    k: float,
    distance: float,
    bearing: float,
    pursuer_heading: float,
    evader_heading: float,
) -> tuple[LimitCycle, LimitCycle]:
    """The limit cycle over the 8th and over the 7th revolution of a game started ``distance``
    turning radii apart (bearing and headings in rad)."""
    d = distance * speed / k
    params = PursuitEvasionParameters.identical(speed, k, control_period=0.02 / k)
    start_e = (d * math.cos(bearing), d * math.sin(bearing), evader_heading)
    revolution = 2 * math.pi / k
    r = simulate_pursuit_evasion((0, 0, pursuer_heading), start_e, params, duration=8 * revolution)
    assert np.all(np.isfinite(r.pursuer)) and np.all(np.isfinite(r.evader))
    last = measure_limit_cycle(r, tail=revolution)
    n = round(revolution / params.control_period)
    previous = measure_limit_cycle(
        PursuitEvasionResult(r.t[:-n], r.pursuer[:-n], r.evader[:-n], params), tail=revolution
    )
    return last, previous


@given(
    speed=st.floats(0.03, 0.3),
    k=st.floats(0.2, 1.0),
    distance=st.floats(4.0, 12.0),
    bearing=st.floats(-math.pi, math.pi),
    pursuer_heading=st.floats(-math.pi, math.pi),
    evader_heading_=st.floats(-math.pi, math.pi),
)
def test_every_start_settles_on_circles_of_radius_v_over_k(
    speed: float,
    k: float,
    distance: float,
    bearing: float,
    pursuer_heading: float,
    evader_heading_: float,
) -> None:
    """Identical unicycles starting 4-12 turning radii (v / k) apart, any headings: after 8
    revolutions (2 pi / k each) both travel on circles of radius v / k, the same over the last
    two revolutions (settled). Which relative orientation they settle at: see the next two
    tests."""
    last, previous = _settled_cycle(speed, k, distance, bearing, pursuer_heading, evader_heading_)
    radius = speed / k
    assert last.pursuer_circle.radius == pytest.approx(radius, rel=0.01)
    assert last.evader_circle.radius == pytest.approx(radius, rel=0.01)
    assert last.radius == pytest.approx(previous.radius, rel=0.01)
    assert last.separation == pytest.approx(previous.separation, rel=0.02)


def test_almost_every_start_converges_to_the_quarter_turn() -> None:
    """The pi/2 cycle of the thesis (Fig. 5.5) from 100 seeded random starts 4-12 turning radii
    apart (speeds 0.03-0.3 m/s, k 0.2-1 rad/s, any bearing and headings): at least 98 within
    0.05 rad of pi/2 after 8 revolutions (measured: 300 of 300 such starts). It is not global:
    see test_symmetric_start_locks_elsewhere and test_close_misaligned_start_locks_elsewhere."""
    rng = np.random.default_rng(5)
    quarter = 0
    for _ in range(100):
        speed, k, distance = rng.uniform(0.03, 0.3), rng.uniform(0.2, 1.0), rng.uniform(4, 12)
        bearing, ph, eh = rng.uniform(-math.pi, math.pi, 3)
        last, _ = _settled_cycle(speed, k, distance, bearing, ph, eh)
        quarter += abs(last.relative_orientation - math.pi / 2) < 0.05
    assert quarter >= 98


def test_symmetric_start_locks_elsewhere() -> None:
    """Pins a finding of the property test: 4 turning radii apart, bearing 2.5 rad, headings +1
    and -1 rad, the pair settles on a co-rotating cycle at a relative orientation of 1.763 rad
    (0.19 rad from pi/2), separation 1.70 turning radii, unchanged from 8 to 32 revolutions."""
    last, previous = _settled_cycle(0.25, 1.0, 4.0, 2.5, 1.0, -1.0)
    assert last.relative_orientation == pytest.approx(1.763, abs=0.005)
    assert last.separation == pytest.approx(1.70 * 0.25, rel=0.01)
    assert last.relative_orientation == pytest.approx(previous.relative_orientation, abs=1e-3)


def test_close_misaligned_start_locks_elsewhere() -> None:
    """Pins a finding: the pi/2 cycle is not globally attracting. Starting 2.6 turning radii
    apart with the evader heading back towards the pursuer, both steering laws saturate before
    either aligns, and the pair co-rotates rigidly at a relative orientation of about 2.07 rad."""
    params = PursuitEvasionParameters.identical(0.28964744228922246, 0.7798319526188269)
    r = simulate_pursuit_evasion(
        (0.0, 0.0, 0.2473611332846053),
        (-0.4375988813598361, -0.8716124599640401, 2.819552479296796),
        params,
        duration=12 * 2 * math.pi / 0.7798319526188269,
    )
    cycle = measure_limit_cycle(r, tail=2 * math.pi / 0.7798319526188269)
    assert cycle.relative_orientation == pytest.approx(2.07, abs=0.02)
    assert cycle.radius == pytest.approx(0.28964744228922246 / 0.7798319526188269, rel=1e-3)


def test_fit_circle_is_exact_on_a_circle_and_refuses_lines() -> None:
    a = np.linspace(0.0, 1.0, 30)
    points = np.stack([2.0 + 0.5 * np.cos(a), -1.0 + 0.5 * np.sin(a)], axis=1)
    fit = fit_circle(points)
    np.testing.assert_allclose(fit.center, [2.0, -1.0], atol=1e-9)
    assert fit.radius == pytest.approx(0.5) and fit.residual < 1e-9
    with pytest.raises(ParameterError, match="collinear"):
        fit_circle(np.stack([a, 2 * a], axis=1))


def test_invalid_parameters_are_refused() -> None:
    with pytest.raises(ParameterError):
        UnicycleGains(0.0, 0.2)
    with pytest.raises(ParameterError):
        PursuitEvasionParameters(UnicycleGains(0.1, 0.2), UnicycleGains(0.1, 0.2), 0.0)
    with pytest.raises(ParameterError, match="shape"):
        pursuer_command((0.0, 0.0), (1.0, 1.0), PARAMS)
    with pytest.raises(ParameterError, match="finite"):
        evader_command((0.0, 0.0, 0.0), (math.nan, 1.0), PARAMS)
