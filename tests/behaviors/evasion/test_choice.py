"""The predicted evasion choice and its protective-separation test (issue #15)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coexistence.behaviors.evasion.choice import (
    CandidatePlans,
    ChoiceOutcome,
    EvasionSafety,
    choose_maneuver,
    forecast,
    horizon_times,
    maneuver_forecast,
    predicts_approach,
    prepare_candidates,
    standing_forecast,
)
from coexistence.behaviors.evasion.parameters import EvasionParameters
from coexistence.behaviors.evasion.strategy import EvasionStrategy
from coexistence.errors import ParameterError
from coexistence.perception.person_velocity import PersonEstimate
from coexistence.robots.nao import NAO
from coexistence.safety.separation import SeparationParameters

PARAMS = EvasionParameters.thesis(NAO)
SEPARATION = SeparationParameters(
    reaction_time=0.05, intrusion_distance=0.0, human_uncertainty=0.03, robot_uncertainty=0.01
)
SAFETY = EvasionSafety(SEPARATION, stopping_time=2.0 * PARAMS.timing.step_duration, d_stop=0.2)
RADIUS = 0.4  # person 0.25 m + robot 0.15 m


def person(position: tuple[float, float], velocity: tuple[float, float]) -> PersonEstimate:
    """A mature, exact track at t = 0."""
    return PersonEstimate(
        track_id=0,
        time=0.0,
        position=np.array(position, dtype=float),
        velocity=np.array(velocity, dtype=float),
        position_std=0.0,
        velocity_std=0.0,
        contact_radius=RADIUS,
        observations=100,
        age=3.0,
    )


def aimed(theta: float, distance: float, speed: float) -> PersonEstimate:
    """A person at ``distance`` (centre, m) in direction ``theta`` walking at the origin."""
    u = np.array([math.cos(theta), math.sin(theta)])
    return person(tuple(distance * u), tuple(-speed * u))


def choose(
    people: list[PersonEstimate],
    strategy: EvasionStrategy = EvasionStrategy.MOVE_ASIDE,
    *,
    t: float = 0.0,
    plans: CandidatePlans | None = None,
):
    return choose_maneuver(
        people,
        t=t,
        robot_pose=np.zeros(3),
        robot_xy=np.zeros(2),
        robot_velocity=np.zeros(2),
        strategy=strategy,
        params=PARAMS,
        safety=SAFETY,
        plans=plans,
    )


def test_standing_forecast_of_a_head_on_walker_is_analytic() -> None:
    f = standing_forecast(0.0, np.zeros(2), [aimed(0.0, 3.0, 1.0)], SAFETY)
    t = horizon_times(0.0, SAFETY)
    np.testing.assert_allclose(f.clearance[:, 0], np.abs(3.0 - t) - RADIUS, atol=1e-12)
    assert f.min_clearance == pytest.approx(-RADIUS)
    # S_p while closing at 1 m/s: v_h (T_r + T_s) + Z_d + Z_r (the robot stands: v_r = 0)
    s_p = 1.0 * (0.05 + SAFETY.stopping_time) + 0.04
    np.testing.assert_allclose(f.protective[t < 3.0, 0], max(s_p, 0.2), atol=1e-12)
    assert f.keeps_protective_separation  # a standing robot is never required to keep it


def test_an_unknown_speed_is_the_iso_default() -> None:
    young = person((3.0, 0.0), (0.0, 0.0))
    young = PersonEstimate(**{**young.__dict__, "observations": 1})
    xy = np.zeros((3, 2))
    f = forecast(np.arange(3.0), xy, xy, np.ones(3, dtype=bool), [young], SAFETY)
    s_p = 1.6 * (0.05 + SAFETY.stopping_time) + 0.04
    np.testing.assert_allclose(f.protective[:, 0], s_p)


def test_a_fast_head_on_walker_is_infeasible_at_once() -> None:
    choice = choose([aimed(0.0, 1.4, 1.4)])
    assert choice.outcome is ChoiceOutcome.INFEASIBLE
    assert not choice.f_evasion
    assert len(choice.candidates) > 1  # the thesis maneuver and the predicted ones were tried


def test_a_slow_walker_far_away_keeps_the_thesis_rule() -> None:
    choice = choose([aimed(0.3, 2.4, 0.1)])
    assert choice.outcome is ChoiceOutcome.THESIS
    assert choice.maneuver is not None and choice.maneuver.direction.thesis


def test_a_walker_from_behind_is_not_approached_backwards() -> None:
    """The thesis maneuvers start backwards, towards a person coming from behind; the chosen
    one never brings the robot closer to the person than standing still would."""
    who = aimed(math.pi, 2.4, 0.1)
    choice = choose([who], EvasionStrategy.MOVE_BACK)
    assert choice.maneuver is not None
    assert choice.forecast is not None
    assert choice.forecast.min_clearance >= choice.standing.min_clearance
    com = choice.maneuver.com_samples(np.linspace(0.0, 2.0, 21)).com
    assert np.all(com[:, 0] >= -1e-3)  # no step back towards the person behind


def test_parameters_are_validated() -> None:
    with pytest.raises(ParameterError):
        EvasionSafety(SEPARATION, stopping_time=1.0, headings=2)
    with pytest.raises(ParameterError):
        EvasionSafety(SEPARATION, stopping_time=1.0, straight_distances=())
    with pytest.raises(ParameterError):
        EvasionSafety(SEPARATION, stopping_time=-1.0)


@settings(max_examples=25, deadline=None)
@given(
    theta=st.floats(-math.pi, math.pi),
    speed=st.floats(0.05, 1.4),
    distance=st.floats(1.3, 2.5),
    offset=st.floats(-0.5, 0.5),
    second=st.booleans(),
)
def test_a_chosen_maneuver_keeps_s_p_and_never_lowers_the_standing_clearance(
    theta: float, speed: float, distance: float, offset: float, second: bool
) -> None:
    """Independently re-forecast (the chosen maneuver's own CoM at the same samples)."""
    u = np.array([math.cos(theta), math.sin(theta)])
    n = np.array([-u[1], u[0]])
    people = [person(tuple(distance * u + offset * n), tuple(-speed * u))]
    if second:
        people.append(aimed(theta + math.radians(50.0), distance + 0.3, speed))
    choice = choose(people)
    if choice.maneuver is None:
        assert choice.outcome is ChoiceOutcome.INFEASIBLE
        return
    again = maneuver_forecast(choice.maneuver, 0.0, people, SAFETY)
    assert again.keeps_protective_separation
    assert again.min_clearance >= standing_forecast(0.0, np.zeros(2), people, SAFETY).min_clearance


TRIGGER = EvasionSafety(
    SEPARATION, stopping_time=SAFETY.stopping_time, d_stop=0.2, trigger_clearance=0.5
)


def passing(offset: float, speed: float = 0.3) -> PersonEstimate:
    """A walker 2.5 m ahead walking along -x on a line ``offset`` m to the side."""
    return person((2.5, offset), (-speed, 0.0))


@pytest.mark.parametrize(
    ("offset", "active", "expected"),
    [
        (0.0, False, True),  # aimed at the robot: clearance -0.4 m
        (0.85, False, True),  # passes at 0.45 m clearance < 0.5 m
        (0.95, False, False),  # 0.55 m
        (0.95, True, True),  # while evading: until 0.5 + 0.1 m
        (1.05, True, False),  # 0.65 m
    ],
)
def test_the_early_trigger_reads_the_standing_robots_predicted_clearance(
    offset: float, active: bool, expected: bool
) -> None:
    people = [passing(offset)]
    standing = standing_forecast(0.0, np.zeros(2), people, TRIGGER)
    # independent: the closest approach of a straight line is its offset
    assert standing.min_clearance == pytest.approx(offset - RADIUS, abs=0.02)
    assert predicts_approach(standing, people, TRIGGER, active=active) is expected


def test_the_early_trigger_needs_a_known_velocity_and_a_setting() -> None:
    young = dataclasses.replace(passing(0.0), observations=TRIGGER.min_observations - 1)
    standing = standing_forecast(0.0, np.zeros(2), [young], TRIGGER)
    assert not predicts_approach(standing, [young], TRIGGER)
    people = [passing(0.0)]
    standing = standing_forecast(0.0, np.zeros(2), people, SAFETY)
    assert not predicts_approach(standing, people, SAFETY)  # trigger_clearance None: off


def test_a_trigger_clearance_within_d_stop_is_refused() -> None:
    with pytest.raises(ParameterError, match="trigger_clearance"):
        dataclasses.replace(TRIGGER, trigger_clearance=0.2)
    with pytest.raises(ParameterError, match="trigger_hysteresis"):
        dataclasses.replace(TRIGGER, trigger_hysteresis=-0.1)


def later(who: PersonEstimate, delay: float) -> PersonEstimate:
    """The same track ``delay`` s later, on its constant-velocity prediction."""
    return dataclasses.replace(
        who, time=who.time + delay, position=who.position + delay * who.velocity
    )


@settings(max_examples=25, deadline=None)
@given(
    theta=st.floats(-math.pi, math.pi),
    distance=st.floats(1.2, 3.0),
    speed=st.floats(0.05, 0.6),
    delay=st.floats(0.01, 2.0),
)
def test_a_later_choice_on_cached_plans_equals_one_planned_afresh(
    theta: float, distance: float, speed: float, delay: float
) -> None:
    """The candidates cached by an earlier choice on the same stance, forecast shifted by the
    delay, give the choice of planning every candidate again at the later time: the same
    outcome, the same maneuver (its footsteps, its CoM) and the same candidate scores."""
    who = aimed(theta, distance, speed)
    plans = CandidatePlans()
    choose([who], plans=plans)
    cached = dict(plans.maneuvers)
    assert cached  # the first choice filled it
    now = [later(who, delay)]
    reused = choose(now, t=delay, plans=plans)
    assert plans.maneuvers.keys() == cached.keys()  # nothing was planned again
    assert all(plans.maneuvers[key] is plan for key, plan in cached.items())
    fresh = choose(now, t=delay)
    assert reused.outcome is fresh.outcome
    assert len(reused.candidates) == len(fresh.candidates)
    for (d_reused, c_reused, m_reused), (d_fresh, c_fresh, m_fresh) in zip(
        reused.candidates, fresh.candidates, strict=True
    ):
        assert d_reused.theta_eva == d_fresh.theta_eva
        assert c_reused == pytest.approx(c_fresh, abs=1e-9)
        assert m_reused == pytest.approx(m_fresh, abs=1e-9)
    if fresh.maneuver is None:
        assert reused.maneuver is None
        return
    assert reused.maneuver is not None
    assert reused.maneuver.start_time == fresh.maneuver.start_time == delay
    np.testing.assert_array_equal(reused.maneuver.poses, fresh.maneuver.poses)
    times = np.linspace(delay, delay + 6.0, 61)
    np.testing.assert_array_equal(
        reused.maneuver.com_samples(times).com, fresh.maneuver.com_samples(times).com
    )


def test_a_new_stance_plans_the_candidates_again() -> None:
    who = aimed(0.5, 2.0, 0.3)
    plans = CandidatePlans()
    choose([who], plans=plans)
    first = dict(plans.maneuvers)
    choose_maneuver(
        [who],
        t=0.0,
        robot_pose=np.array([0.1, 0.0, 0.0]),
        robot_xy=np.array([0.1, 0.0]),
        robot_velocity=np.zeros(2),
        strategy=EvasionStrategy.MOVE_ASIDE,
        params=PARAMS,
        safety=SAFETY,
        plans=plans,
    )
    assert plans.maneuvers.keys() == first.keys()
    moved = [m for m in plans.maneuvers.values() if m is not None]
    assert moved and all(m.origin[0] == 0.1 for m in moved)


def test_candidates_planned_ahead_a_few_at_a_time_serve_a_later_choice() -> None:
    """Planned ahead ``budget`` at a time (from whoever is tracked: the candidates do not
    depend on the person), the candidates of a stance serve a later choice against another
    person without a new plan, and that choice equals one that plans everything itself."""
    plans = CandidatePlans()

    def prepare() -> bool:
        return prepare_candidates(
            plans,
            aimed(2.0, 2.4, 0.0),
            t=0.0,
            robot_pose=np.zeros(3),
            strategy=EvasionStrategy.MOVE_ASIDE,
            params=PARAMS,
            safety=SAFETY,
            budget=4,
        )

    sizes = []
    while not prepare():
        sizes.append(len(plans.maneuvers))
    sizes.append(len(plans.maneuvers))
    n = SAFETY.headings * len(SAFETY.straight_distances)
    assert sizes == [min(4 * (i + 1), n) for i in range(len(sizes))]
    assert sizes[-1] == n and len(sizes) == math.ceil(n / 4)
    assert prepare()  # nothing left
    held = dict(plans.maneuvers)
    who = later(aimed(0.0, 2.2, 0.3), 0.4)
    reused = choose([who], t=0.4, plans=plans)
    assert all(plans.maneuvers[key] is plan for key, plan in held.items())
    fresh = choose([who], t=0.4)
    assert reused.outcome is fresh.outcome
    for (_, c_reused, m_reused), (_, c_fresh, m_fresh) in zip(
        reused.candidates, fresh.candidates, strict=True
    ):
        assert c_reused == pytest.approx(c_fresh, abs=1e-9)
        assert m_reused == pytest.approx(m_fresh, abs=1e-9)
