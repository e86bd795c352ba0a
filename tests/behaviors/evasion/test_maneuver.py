"""Tests of the complete planning-based evasion maneuver."""

import dataclasses
import math

import numpy as np
import pytest

from coexistence.behaviors.evasion.direction import ApproachStatus
from coexistence.behaviors.evasion.maneuver import EvasionManeuver, plan_evasion, plan_maneuver
from coexistence.behaviors.evasion.parameters import EvasionParameters
from coexistence.behaviors.evasion.strategy import EvasionStrategy
from coexistence.robots.nao import NAO
from coexistence.world.frames import poses_to_world
from coexistence.world.motion import Motion, StraightLineMotion, Track, observe

from .helpers import PERCEPTION, aimed_estimate

PARAMS = EvasionParameters.thesis(NAO)
#: Footprint radii (m) of the collision cases: NAO and a person.
ROBOT_RADIUS, PERSON_RADIUS = 0.15, 0.25


def _separation(maneuver: EvasionManeuver, motion: Motion, t: np.ndarray) -> np.ndarray:
    """Distance (m) between the planned CoM (the robot's centre) and the obstacle."""
    com = maneuver.com_samples(t).com
    return np.hypot(*(com - motion.position(t)).T)


def test_plan_evasion_wires_the_pipeline() -> None:
    motion = StraightLineMotion.towards((2.0, 0.5), (0.0, 0.0), 0.5)
    track = observe(motion, PERCEPTION, noise_std=0.005)
    m = plan_evasion(track, (0.0, 0.0, 0.0), strategy=EvasionStrategy.MOVE_ASIDE, params=PARAMS)
    assert m.estimate.status is ApproachStatus.APPROACHING
    assert m.start_time == track.last_time == m.plan.start_time
    assert m.strategy is EvasionStrategy.MOVE_ASIDE
    assert m.t_s == pytest.approx(abs(m.theta_eva) / PARAMS.k)
    assert m.poses.shape == (m.plan.n_steps + 1, 3)
    assert 0.0 < m.planning_time < 0.5
    np.testing.assert_allclose(m.com_samples(m.start_time).com[0], [0.0, 0.0], atol=1e-12)
    end = m.com_samples(m.end_time + 3.0)
    np.testing.assert_allclose(end.com[0], m.poses[-1, :2], atol=1e-3)
    np.testing.assert_allclose(end.com_velocity[0], 0.0, atol=1e-2)


def test_velocity_reference_is_the_unicycle_input() -> None:
    m = plan_maneuver(aimed_estimate(0.0), strategy=EvasionStrategy.MOVE_ASIDE, params=PARAMS)
    t0 = m.start_time
    start = m.velocity_reference(t0)
    assert (start.vx, start.vy, start.omega) == (-0.04, 0.0, 0.2)  # theta_eva = +pi/2
    after = m.velocity_reference(t0 + m.t_s + 0.1)
    assert (after.vx, after.omega) == (-0.04, 0.0)
    assert m.velocity_reference(t0 - 0.1).is_zero
    assert m.velocity_reference(t0 + m.unicycle_duration + 0.1).is_zero
    v, _omega = m.unicycle_velocities(t0 + np.array([0.0, 1.0, 100.0]))
    np.testing.assert_allclose(v, [-0.04, -0.04, 0.0])
    # the unicycle path is the footstep path: each body pose is a unicycle sample
    samples = m.unicycle_poses(t0 + PARAMS.sample_interval * np.arange(m.poses.shape[0] - 1))
    np.testing.assert_allclose(samples, m.poses[:-1], atol=1e-12)


def test_maneuver_is_equivariant_to_the_robot_pose() -> None:
    """Moving and turning the whole scene moves and turns the maneuver with it."""
    pose = np.array([1.5, -0.5, 2.0])
    local = StraightLineMotion.towards((2.0, 0.7), (0.0, 0.0), 0.6)
    t = PERCEPTION
    world_track = Track(t, poses_to_world(pose, np.column_stack([local.position(t), 0 * t]))[:, :2])
    a = plan_evasion(
        observe(local, t), (0, 0, 0), strategy=EvasionStrategy.MOVE_ASIDE, params=PARAMS
    )
    b = plan_evasion(world_track, pose, strategy=EvasionStrategy.MOVE_ASIDE, params=PARAMS)
    assert b.theta_eva == pytest.approx(a.theta_eva, abs=1e-9)
    np.testing.assert_allclose(b.poses, poses_to_world(pose, a.poses), atol=1e-9)


def test_move_back_outruns_a_slower_obstacle() -> None:
    """A person walking straight at the robot at 0.08 m/s, slower than the planned gait's
    0.146 m/s along the path: at the end of the move-back maneuver the separation grows."""
    motion = StraightLineMotion.towards((1.2, 0.0), (0.0, 0.0), 0.08)
    track = observe(motion, PERCEPTION, noise_std=0.002, rng=np.random.default_rng(1))
    m = plan_evasion(track, (0, 0, 0), strategy=EvasionStrategy.MOVE_BACK, params=PARAMS)
    t = np.linspace(m.start_time, m.plan.step_start(m.plan.n_steps), 400)
    d = _separation(m, motion, t)
    late = t > t[-1] - 2.0
    assert np.all(np.diff(d[late]) > 0.0)
    assert d[-1] > d[0] and d.min() > ROBOT_RADIUS + PERSON_RADIUS


def test_move_aside_avoids_a_faster_obstacle_where_move_back_collides() -> None:
    """The documented case (docs/evasion.md). NAO, thesis parameters, straight part 1.0 m.
    A person (footprint disc 0.25 m) walks from 2.2 m straight at the robot (footprint disc
    0.15 m) at 0.5 m/s, faster than the gait's 0.146 m/s; tracked 0.3 s at 30 Hz, 1 cm noise.

    - move back recedes along the course: the discs overlap (centres < 0.4 m) at about 4.9 s
      while the robot is still walking (its plan ends at about 8 s);
    - move aside turns pi/2 and recedes perpendicular to the course: the centres stay more
      than 0.4 m apart (minimum about 0.47 m) over the whole maneuver.
    """
    params = dataclasses.replace(PARAMS, straight_distance=1.0)
    person = StraightLineMotion.towards((2.2, 0.0), (0.0, 0.0), 0.5)
    track = observe(person, PERCEPTION, noise_std=0.01, rng=np.random.default_rng(0))
    contact = ROBOT_RADIUS + PERSON_RADIUS
    back = plan_evasion(track, (0, 0, 0), strategy=EvasionStrategy.MOVE_BACK, params=params)
    aside = plan_evasion(track, (0, 0, 0), strategy=EvasionStrategy.MOVE_ASIDE, params=params)
    t_back = np.arange(back.start_time, back.end_time, 0.01)
    d_back = _separation(back, person, t_back)
    assert d_back.min() < contact
    assert t_back[np.argmax(d_back < contact)] < back.end_time - 1.0  # while still walking
    t_aside = np.arange(aside.start_time, aside.end_time, 0.01)
    d_aside = _separation(aside, person, t_aside)
    assert d_aside.min() > contact + 0.03
    assert abs(abs(aside.theta_eva) - math.pi / 2) < 0.1


@pytest.mark.parametrize("strategy", list(EvasionStrategy))
@pytest.mark.parametrize(
    "track",
    [
        Track(np.array([0.0]), np.array([[1.0, 0.0]])),  # a single observation
        Track(PERCEPTION, np.zeros((PERCEPTION.size, 2))),  # on the robot, at rest
        Track(PERCEPTION, np.tile([1.0, 1.0], (PERCEPTION.size, 1))),  # zero velocity
    ],
    ids=["single", "at_robot", "still"],
)
def test_degenerate_inputs_give_finite_plans(strategy: EvasionStrategy, track: Track) -> None:
    m = plan_evasion(track, (0.0, 0.0, 0.0), strategy=strategy, params=PARAMS)
    assert math.isfinite(m.theta_eva)
    t = np.linspace(m.start_time, m.end_time, 200)
    s = m.com_samples(t)
    assert np.all(np.isfinite(s.com)) and np.all(np.isfinite(m.poses))


@pytest.mark.parametrize("strategy", list(EvasionStrategy))
def test_maneuver_starts_at_rest_with_the_zmp_inside_the_stance(strategy: EvasionStrategy) -> None:
    """Regression: without the rest start the planned CoM began with ~0.2 m/s of lateral
    velocity while the robot stood still (boundedness, eq. 3.8, imposes it)."""
    from coexistence.gait.support import signed_distance, support_polygon

    motion = StraightLineMotion.towards((2.0, 0.5), (0.0, 0.0), 0.5)
    track = observe(motion, PERCEPTION, noise_std=0.005)
    m = plan_evasion(track, (0.0, 0.0, 0.0), strategy=strategy, params=PARAMS)
    np.testing.assert_allclose(m.com.initial_velocity, 0.0, atol=1e-9)
    polygon = support_polygon(m.plan.phase_at(m.start_time), PARAMS.foot)
    assert signed_distance(m.zmp.points[0], polygon) >= 0.0
