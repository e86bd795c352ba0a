"""Garbage collection between ticks (sim/collector.py)."""

from __future__ import annotations

import gc
import weakref

from coexistence.sim.collector import collection_between_ticks


class _Node:
    def __init__(self) -> None:
        self.other: _Node | None = None


def _cycle() -> weakref.ref[_Node]:
    """A reference cycle only a collection frees; a weak reference to one of its nodes."""
    a, b = _Node(), _Node()
    a.other, b.other = b, a
    return weakref.ref(a)


def test_no_automatic_collection_inside_and_state_restored_after():
    enabled = gc.isenabled()
    with collection_between_ticks():
        assert not gc.isenabled()
        assert gc.get_freeze_count() > 0  # what existed before the loop is frozen
        before = gc.get_stats()[0]["collections"]
        for _ in range(20 * gc.get_threshold()[0]):  # allocations that would start collections
            _cycle()
        assert gc.get_stats()[0]["collections"] == before
    assert gc.isenabled() == enabled
    assert gc.get_freeze_count() == 0


def test_between_ticks_collects_cycles_at_the_thresholds():
    threshold0, threshold1, _ = gc.get_threshold()
    with collection_between_ticks() as between_ticks:
        young = gc.get_stats()[0]["collections"]
        middle = gc.get_stats()[1]["collections"]
        dead = _cycle()
        between_ticks()  # below the generation-0 threshold: nothing collected
        assert dead() is not None
        assert gc.get_stats()[0]["collections"] == young
        for _ in range(threshold1):
            for _ in range(threshold0):
                _cycle()
            between_ticks()
        assert dead() is None
        # threshold1 - 1 collections of generation 0, then one of generation 1
        assert gc.get_stats()[0]["collections"] == young + threshold1 - 1
        assert gc.get_stats()[1]["collections"] == middle + 1


def test_entering_collects_only_the_young_generations_and_old_garbage_is_freed_after():
    """Entering runs no full collection (30-40 ms in a campaign worker); a reference cycle
    already in the oldest generation is frozen with the rest and freed once the loop ends."""
    a, b = _Node(), _Node()
    a.other, b.other = b, a
    old = weakref.ref(a)
    gc.collect(0)
    gc.collect(1)  # reachable, it survives generations 0 and 1: now in generation 2
    del a, b  # garbage only a full collection finds
    full = gc.get_stats()[2]["collections"]
    with collection_between_ticks():
        assert gc.get_stats()[2]["collections"] == full
        assert old() is not None  # frozen, not freed
    gc.collect()
    assert old() is None
