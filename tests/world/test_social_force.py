"""Social-force pedestrians: the law against analytic values and finite differences, the
behaviors' reactions to the robot."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.errors import ParameterError
from coexistence.world.shapes import Disc
from coexistence.world.social_force import (
    PedestrianBehavior,
    RobotAgent,
    SocialForceParameters,
    SocialForcePerson,
    elliptical_repulsion,
    obstacle_repulsion,
)

V0, SIGMA = 2.1, 0.3


def _potential(r: np.ndarray, y: np.ndarray) -> float:
    """V0 exp(-b / sigma) with 2b = sqrt((|r| + |r - y|)^2 - |y|^2) (Helbing & Molnar)."""
    s = np.linalg.norm(r) + np.linalg.norm(r - y)
    b = 0.5 * math.sqrt(s * s - y @ y)
    return V0 * math.exp(-b / SIGMA)


def test_circular_potential_without_motion():
    # y = 0: b = |r|, f = V0/sigma exp(-|r|/sigma) r/|r|
    f = elliptical_repulsion([[0.6, 0.8]], [[0.0, 0.0]], V0, SIGMA)[0]
    expected = V0 / SIGMA * math.exp(-1.0 / SIGMA) * np.array([0.6, 0.8])
    np.testing.assert_allclose(f, expected, rtol=1e-12)


@given(
    st.floats(0.3, 4.0), st.floats(-math.pi, math.pi),
    st.floats(0.0, 1.5), st.floats(-math.pi, math.pi),
)  # fmt: skip
def test_repulsion_is_minus_the_gradient(dist, angle, step, step_angle):
    r = dist * np.array([math.cos(angle), math.sin(angle)])
    y = step * np.array([math.cos(step_angle), math.sin(step_angle)])
    s = np.linalg.norm(r) + np.linalg.norm(r - y)
    if 0.5 * math.sqrt(max(s * s - y @ y, 0.0)) < 0.05:
        return  # on the segment between the foci b = 0: V is not differentiable there
    h = 1e-6
    grad = np.array(
        [(_potential(r + h * e, y) - _potential(r - h * e, y)) / (2 * h) for e in np.eye(2)]
    )
    f = elliptical_repulsion(r[None], y[None], V0, SIGMA)[0]
    np.testing.assert_allclose(f, -grad, atol=1e-6, rtol=1e-5)


def test_obstacle_repulsion_analytic():
    f = obstacle_repulsion([[0.0, -0.4]], 10.0, 0.2)[0]
    np.testing.assert_allclose(f, [0.0, -10.0 / 0.2 * math.exp(-2.0)], rtol=1e-12)


def _walk(person, robot, steps=1500, dt=0.01, obstacles=()):
    state = person.initial_state()
    track = []
    for _ in range(steps):
        state.step(dt, robot, obstacles=obstacles)
        track.append(state.position.copy())
    return state, np.array(track)


FAR = RobotAgent(np.array([50.0, 50.0]), np.zeros(2))


def test_free_walk_reaches_goal_at_desired_speed():
    person = SocialForcePerson([0.0, 0.0], [10.0, 0.0], 1.2)
    state, track = _walk(person, FAR, steps=400)
    speeds = np.linalg.norm(np.diff(track, axis=0), axis=1) / 0.01
    # relaxation to v0 with tau = 0.5 s: after 3 s within 0.3% of v0
    assert abs(speeds[300] - 1.2) < 1.2 * math.exp(-3.0 / 0.5) + 1e-6
    state, _ = _walk(person, FAR, steps=1500)
    assert np.linalg.norm(state.position - person.goal) < person.parameters.goal_tolerance + 0.05
    assert np.linalg.norm(state.velocity) < 0.05  # stopped at the goal


def test_speed_never_exceeds_the_cap():
    person = SocialForcePerson([0.0, 0.0], [10.0, 0.0], 1.0)
    robot = RobotAgent(np.array([1.0, 0.02]), np.array([-1.0, 0.0]))
    state = person.initial_state()
    for _ in range(300):
        state.step(0.01, robot)
        assert np.linalg.norm(state.velocity) <= 1.3 * 1.0 + 1e-12


def _closest_to_still_robot(behavior, speed=1.0):
    robot = RobotAgent(np.array([0.0, 0.0]), np.zeros(2), math.pi)
    person = SocialForcePerson([4.0, 0.05], [-4.0, 0.05], speed, PedestrianBehavior(behavior))
    state, track = _walk(person, robot, steps=1200)
    return float(np.min(np.linalg.norm(track, axis=1))), state, track


def test_regular_person_keeps_away_from_the_robot_and_passes():
    closest, state, _ = _closest_to_still_robot("regular")
    assert closest > 0.4  # robot radius 0.15 + person 0.25: no contact
    assert state.position[0] < -3.0  # walked past


def _closest_to_walking_robot(behavior):
    """Closest centre distance to a robot walking at 0.4 m/s into a person walking at 1 m/s."""
    robot_xy = np.zeros(2)
    state = SocialForcePerson([6.0, 0.05], [-6.0, 0.05], 1.0, PedestrianBehavior(behavior))
    state = state.initial_state()
    closest = math.inf
    for _ in range(1500):
        state.step(0.01, RobotAgent(robot_xy.copy(), np.array([0.4, 0.0]), 0.0))
        robot_xy = robot_xy + np.array([0.004, 0.0])
        closest = min(closest, float(np.linalg.norm(state.position - robot_xy)))
    return closest


def test_impassive_person_does_not_anticipate_a_moving_robot():
    # regular: the robot's elliptical potential reaches ahead of it; impassive: a static disc
    regular = _closest_to_walking_robot("regular")
    impassive = _closest_to_walking_robot("impassive")
    assert impassive < regular - 0.2
    assert impassive > 0.4  # still no contact (0.25 + 0.15 m)


def test_scared_person_keeps_further_away():
    regular, _, _ = _closest_to_still_robot("regular")
    scared, _, _ = _closest_to_still_robot("scared")
    assert scared > regular + 0.3


def test_surprised_person_stops_when_noticing_the_robot():
    params = SocialForceParameters(behavior_duration=3.0)
    robot = RobotAgent(np.array([0.0, 0.0]), np.zeros(2))
    person = SocialForcePerson(
        [6.0, 0.1], [-6.0, 0.1], 1.0, PedestrianBehavior.SURPRISED, parameters=params
    )
    state = person.initial_state()
    noticed_at = None
    for k in range(1600):
        state.step(0.01, robot)
        if state.reacting_since is not None and noticed_at is None:
            noticed_at = k
            x_notice = state.position[0]
        if noticed_at is not None and k == noticed_at + 200:  # 2 s after: stopped
            assert np.linalg.norm(state.velocity) < 0.05
            # stopped within the braking distance v0 tau = 0.5 m
            assert x_notice - state.position[0] < 0.55
            assert math.cos(state.heading - math.pi) > 0.99  # faces the robot
    assert noticed_at is not None
    assert abs(x_notice - 3.6) < 0.05  # noticed at the reaction distance
    assert state.reacted and state.position[0] < -1.0  # walked on, past the robot, after 3 s


def test_curious_person_approaches_and_stops_at_personal_distance():
    robot = RobotAgent(np.array([0.0, 0.0]), np.zeros(2))
    person = SocialForcePerson([3.0, 2.0], [3.0, -5.0], 0.8, PedestrianBehavior.CURIOUS)
    state = person.initial_state()
    state.heading = math.pi  # looking toward the robot
    distances = []
    for _ in range(900):
        state.step(0.01, robot)
        distances.append(float(np.linalg.norm(state.position)))
    assert state.reacting_since is not None
    assert 1.0 < distances[-1] < 1.3  # stopped at the personal distance 1.2 m
    assert min(distances) > 0.9


def test_threatening_person_goes_in_front_of_the_robot():
    robot = RobotAgent(np.array([0.0, 0.0]), np.array([0.1, 0.0]), 0.0)
    person = SocialForcePerson([2.0, 2.0], [2.0, 8.0], 1.0, PedestrianBehavior.THREATENING)
    state = person.initial_state()
    state.heading = -math.pi / 2
    for _ in range(600):
        state.step(0.01, robot)
    # the goal 1 m ahead of the robot (its heading +x)
    assert np.linalg.norm(state.position - [1.0, 0.0]) < 0.3


def test_obstacle_repels():
    wall = Disc(np.array([2.0, 0.0]), 0.5)
    person = SocialForcePerson([0.0, 0.0], [4.0, 0.0], 1.0)
    _, track = _walk(person, FAR, steps=800, obstacles=(wall,))
    clearance = np.linalg.norm(track - [2.0, 0.0], axis=1) - 0.5
    assert clearance.min() > 0.0


def test_bad_parameters_are_refused():
    with pytest.raises(ParameterError):
        SocialForceParameters(relaxation_time=0.0)
    with pytest.raises(ParameterError):
        SocialForcePerson([0.0, 0.0], [1.0, math.nan], 1.0)
    with pytest.raises(ParameterError):
        SocialForcePerson([0.0, 0.0], [1.0, 0.0], -1.0)


@pytest.mark.parametrize(("bias", "passes"), [(0.0, False), (math.radians(10.0), True)])
def test_a_head_on_meeting_with_a_standing_robot_resolves_only_with_the_right_bias(
    bias: float, passes: bool
) -> None:
    """The law is symmetric about the line person-robot-goal: without a side preference the
    person stops in front of the robot for good; with it the person passes on its right."""
    person = SocialForcePerson(
        np.array([3.0, 0.0]),
        np.array([-3.0, 0.0]),
        0.6,
        parameters=SocialForceParameters(right_bias=bias),
    )
    state = person.initial_state()
    robot = RobotAgent(np.zeros(2), np.zeros(2))
    closest = math.inf
    for _ in range(3000):
        state.step(0.01, robot)
        closest = min(closest, float(np.hypot(*state.position)) - 0.4)
    assert bool(state.position[0] < -2.0) is passes
    assert closest > 0.0  # never touches the robot either way
    if passes:
        assert state.position[1] > -1.0  # around the robot, not far off the course


def test_a_right_bias_of_a_right_angle_is_refused() -> None:
    with pytest.raises(ParameterError):
        SocialForceParameters(right_bias=math.pi / 2)
