"""The people of a scenario (`sim/world_spec.Crowd`): positions against their closed forms,
also through the per-tick cache of ``positions(t)``."""

from __future__ import annotations

import numpy as np

from coexistence.sim.world_spec import Crowd, HumanSpec


def test_line_walkers_are_where_their_closed_form_puts_them_at_every_time() -> None:
    crowd = Crowd(
        (
            HumanSpec("a", start=(4.0, 0.0), velocity=(-0.6, 0.1), start_time=0.5),
            HumanSpec("b", start=(0.0, 3.0), velocity=(0.0, -1.0), appear_time=1.0),
        )
    )
    for t in (0.0, 0.25, 0.5, 1.0, 1.0, 3.33, 1.0):  # repeated times come from the cache
        xy = crowd.positions(t)
        a = np.array([4.0, 0.0]) + max(t - 0.5, 0.0) * np.array([-0.6, 0.1])
        np.testing.assert_allclose(xy[0], a, atol=1e-12)
        if t < 1.0:
            assert np.isnan(xy[1]).all()
        else:
            np.testing.assert_allclose(xy[1], [0.0, 3.0 - t], atol=1e-12)
        xy[:] = 99.0  # the caller owns what it gets: the next call is unchanged
    np.testing.assert_allclose(crowd.positions(3.33)[0], [4.0 - 0.6 * 2.83, 0.283], atol=1e-12)


def test_pedestrians_that_moved_are_not_served_from_the_cache() -> None:
    """Social-force people move in ``step``; ``positions`` at the same time then differs."""
    crowd = Crowd(
        (HumanSpec("p", start=(2.0, 0.0), motion="social_force", goal=(-2.0, 0.0), speed=1.0),)
    )
    before = crowd.positions(0.0)
    for k in range(50):
        crowd.step(0.01 * k, 0.01, np.array([0.0, 3.0]))
    after = crowd.positions(0.0)
    assert after[0, 0] < before[0, 0] - 0.1  # walked towards its goal (accelerating from rest)
