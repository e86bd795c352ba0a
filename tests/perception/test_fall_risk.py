"""The r_fall estimator (perception/fall_risk.py): analytic values of each term, monotonicity,
invariants (hypothesis), the extra contacts, the filter, validation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.errors import ParameterError
from coexistence.gait.lipm import GRAVITY
from coexistence.gait.support import convex_hull, signed_distance
from coexistence.perception.fall_risk import (
    BalanceSample,
    FallRiskFilter,
    FallRiskParameters,
    _hull_points,
    _signed_distance,
    fall_risk,
)

H = 0.26  # LIP height (m)
ETA = math.sqrt(GRAVITY / H)
# double support of two 0.16 x 0.088 soles 0.1 m apart: x in [-0.08, 0.08], y in [-0.094, 0.094]
SOLES = np.array(
    [[-0.08, 0.006], [0.08, 0.006], [0.08, 0.094], [-0.08, 0.094],
     [-0.08, -0.094], [0.08, -0.094], [0.08, -0.006], [-0.08, -0.006]]
)  # fmt: skip
P = FallRiskParameters()  # m_safe 0.022, m_fall 0.08, m_zmp 0.009, tilt 0.15..0.5 rad


def sample(
    com_xy=(0.0, 0.0), velocity_xy=(0.0, 0.0), *, zmp=None, support=SOLES, tilt=0.0,
    tilt_rate=0.0, extra=(), next_foothold=None, heading=0.0,
) -> BalanceSample:  # fmt: skip
    return BalanceSample(
        com=np.array([*com_xy, H]),
        com_velocity=np.array([*velocity_xy, 0.0]),
        zmp=None if zmp is None else np.asarray(zmp, dtype=float),
        support=support,
        next_foothold=next_foothold,
        extra_contacts=np.asarray(extra, dtype=float).reshape(-1, 2),
        torso_tilt=tilt,
        com_height=H,
        heading=heading,
        torso_tilt_rate=tilt_rate,
    )


def test_capture_point_at_the_centre_is_no_risk() -> None:
    risk = fall_risk(sample(zmp=(0.0, 0.0)), P)
    assert risk.value == 0.0
    np.testing.assert_allclose(risk.capture_point, [0.0, 0.0])
    assert risk.capture_margin == pytest.approx(0.08)  # the nearest edge, the toes
    assert risk.zmp_margin == pytest.approx(0.08)


def test_capture_point_is_com_plus_velocity_over_eta() -> None:
    risk = fall_risk(sample(com_xy=(0.01, 0.0), velocity_xy=(0.3, 0.0)), P)
    np.testing.assert_allclose(risk.capture_point, [0.01 + 0.3 / ETA, 0.0])


def test_far_outside_is_certain_and_the_ramp_is_linear() -> None:
    far = fall_risk(sample(velocity_xy=(10.0, 0.0)), P)
    assert far.value == 1.0 and far.capture_risk == 1.0
    # xi 3 cm beyond the toes: r_cp = (m_safe + 0.03) / (m_safe + m_fall)
    v = (0.08 + 0.03) * ETA
    risk = fall_risk(sample(velocity_xy=(v, 0.0)), P)
    assert risk.capture_margin == pytest.approx(-0.03)
    assert risk.capture_risk == pytest.approx((0.022 + 0.03) / (0.022 + 0.08))


def test_risk_is_monotonic_in_the_capture_point_distance() -> None:
    speeds = np.linspace(0.0, 1.5, 61)
    values = [fall_risk(sample(velocity_xy=(v, 0.0)), P).value for v in speeds]
    assert np.all(np.diff(values) >= 0.0)
    assert values[0] == 0.0 and values[-1] == 1.0


def test_zmp_at_the_edge_is_moderate_not_certain() -> None:
    edge = fall_risk(sample(zmp=(0.08, 0.0)), P)
    assert edge.zmp_risk == pytest.approx(P.zmp_risk_max) and edge.value == pytest.approx(0.5)
    inside = fall_risk(sample(zmp=(0.08 - P.zmp_safe_margin, 0.0)), P)
    assert inside.zmp_risk == pytest.approx(0.0)


def test_a_sustained_lean_gives_a_moderate_filtered_risk_and_a_blip_does_not() -> None:
    # the ZMP held at the toes with the CoM inside: r_fall_low < r < r_fall_high after 1 s
    lean = fall_risk(sample(com_xy=(0.04, 0.0), zmp=(0.08, 0.0)), P)
    f = FallRiskFilter(P)
    for _ in range(100):
        value = f.update(lean, 0.01)
    assert 0.3 < value < 0.7
    # the same for 50 ms (a centre of pressure jumping to an edge at a lift-off) stays low
    g = FallRiskFilter(P)
    for _ in range(5):
        blip = g.update(lean, 0.01)
    assert blip < 0.1


def test_tilt_term_and_its_rate_prediction() -> None:
    assert fall_risk(sample(tilt=0.1), P).tilt_risk == 0.0
    assert fall_risk(sample(tilt=0.325), P).tilt_risk == pytest.approx(0.5)
    assert fall_risk(sample(tilt=0.6), P).value == 1.0
    # 0.2 rad tilting at 1 rad/s is predicted at 0.4 rad (lookahead 0.2 s)
    assert fall_risk(sample(tilt=0.2, tilt_rate=1.0), P).tilt_risk == pytest.approx(
        (0.4 - 0.15) / 0.35
    )
    assert fall_risk(sample(tilt=0.2, tilt_rate=-1.0), P).tilt_risk == pytest.approx(
        (0.2 - 0.15) / 0.35
    )


def test_extra_contacts_lower_the_risk() -> None:
    v = (0.08 + 0.03) * ETA  # xi 3 cm beyond the toes
    alone = fall_risk(sample(velocity_xy=(v, 0.0)), P)
    hand = fall_risk(sample(velocity_xy=(v, 0.0), extra=[(0.25, 0.1)]), P)
    assert hand.value < alone.value
    assert hand.capture_margin > 0.0


def test_next_foothold_counts_in_the_viable_region_but_not_for_the_zmp() -> None:
    left = SOLES[:4]
    step = left + np.array([0.1, -0.1])  # the right foot's planned touch-down ahead
    xi_between = (0.09, -0.02)  # outside the left sole, inside the hull with the step
    v = (np.array(xi_between) - 0.0) * ETA
    single = fall_risk(sample(velocity_xy=tuple(v), support=left), P)
    walking = fall_risk(sample(velocity_xy=tuple(v), support=left, next_foothold=step), P)
    assert single.capture_margin < 0.0 < walking.capture_margin
    assert walking.value < single.value


def test_no_support_at_all_is_certain() -> None:
    risk = fall_risk(sample(support=np.zeros((0, 2))), P)
    assert risk.value == 1.0 and risk.capture_margin == -math.inf
    assert risk.support_centre is None and risk.fall_direction is None


def test_fall_direction_is_the_capture_point_error_from_the_support_centre() -> None:
    risk = fall_risk(sample(velocity_xy=(0.0, -1.0)), P)
    assert risk.fall_direction == pytest.approx(-math.pi / 2)
    np.testing.assert_allclose(risk.support_centre, [0.0, 0.0], atol=1e-12)


finite = st.floats(-3.0, 3.0, allow_nan=False)


@given(
    com=st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3)),
    velocity=st.tuples(finite, finite),
    zmp=st.one_of(st.none(), st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3))),
    tilt=st.floats(0.0, 3.0),
    rate=finite,
    n_support=st.integers(0, 8),
    extra=st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), max_size=3),
)
def test_value_is_always_in_unit_interval_and_finite(com, velocity, zmp, tilt, rate,
                                                      n_support, extra) -> None:  # fmt: skip
    s = sample(com, velocity, zmp=zmp, support=SOLES[:n_support], tilt=tilt, tilt_rate=rate,
               extra=extra)  # fmt: skip
    risk = fall_risk(s, P)
    for value in (risk.value, risk.capture_risk, risk.zmp_risk, risk.tilt_risk):
        assert 0.0 <= value <= 1.0 and math.isfinite(value)
    f = FallRiskFilter(P)
    assert 0.0 <= f.update(risk, 0.01) <= 1.0


@pytest.mark.parametrize(
    "field",
    ["com", "com_velocity", "zmp", "support", "extra", "tilt", "rate"],
)
def test_nan_input_is_refused(field: str) -> None:
    nan = math.nan
    kwargs = {
        "com": {"com_xy": (nan, 0.0)},
        "com_velocity": {"velocity_xy": (0.0, nan)},
        "zmp": {"zmp": (nan, 0.0)},
        "support": {"support": np.array([[nan, 0.0], [0.1, 0.0], [0.1, 0.1]])},
        "extra": {"extra": [(nan, 0.0)]},
        "tilt": {"tilt": nan},
        "rate": {"tilt_rate": nan},
    }[field]
    with pytest.raises(ParameterError):
        sample(**kwargs)


def test_bad_shapes_and_parameters_are_refused() -> None:
    with pytest.raises(ParameterError, match="shape"):
        sample(support=np.zeros((3, 3)))
    with pytest.raises(ParameterError, match="com_height"):
        BalanceSample(np.zeros(3), np.zeros(3), None, SOLES, None, np.zeros((0, 2)), 0.0, 0.0)
    with pytest.raises(ParameterError, match="tilt_safe"):
        FallRiskParameters(tilt_safe=0.6, tilt_fall=0.5)
    with pytest.raises(ParameterError, match="zmp_risk_max"):
        FallRiskParameters(zmp_risk_max=1.5)
    with pytest.raises(ParameterError, match="dt"):
        FallRiskFilter(P).update(fall_risk(sample(), P), 0.0)


def test_filter_rises_at_once_and_decays_with_its_time_constant() -> None:
    f = FallRiskFilter(P)
    high = fall_risk(sample(velocity_xy=(10.0, 0.0)), P)
    low = fall_risk(sample(), P)
    assert f.update(high, 0.01) == 1.0
    after = f.update(low, P.release_time_constant)
    assert after == pytest.approx(math.exp(-1.0))
    f.reset()
    assert f.value == 0.0


def test_for_robot_scales_with_the_sole_width() -> None:
    nao, jvrc1 = FallRiskParameters.for_robot("nao"), FallRiskParameters.for_robot("jvrc1")
    assert nao.capture_safe_margin == pytest.approx(0.25 * 0.088)
    assert jvrc1.capture_fall_distance == pytest.approx(0.9 * 0.12)
    assert nao.tilt_fall == pytest.approx(0.5)


_coordinate = st.floats(-0.3, 0.3, allow_nan=False).map(lambda v: round(v, 3))  # ties and repeats


@given(
    points=st.lists(st.tuples(_coordinate, _coordinate), min_size=1, max_size=14),
    query=st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5)),
)
def test_the_float_hull_and_distance_are_those_of_gait_support(points, query) -> None:
    """The pure-float hull and signed distance r_fall uses every period against the numpy
    reference of gait/support.py (same vertices in the same order, same distance)."""
    array = np.array(points, dtype=float)
    reference = convex_hull(array)
    hull = _hull_points([array[: len(array) // 2], array[len(array) // 2 :]])
    np.testing.assert_array_equal(np.array(hull).reshape(-1, 2), reference)
    expected = signed_distance(np.array(query), reference)
    assert _signed_distance(query[0], query[1], hull) == pytest.approx(expected, abs=1e-12)
