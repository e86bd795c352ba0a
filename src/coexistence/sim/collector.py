"""Python's garbage collection at a fixed point of the control period, not inside a cycle.

CPython starts a collection whenever its allocation counter crosses a threshold, so a
collection lands in whatever code allocates at that moment, often an IS-MPC cycle: a
generation-1 collection in a NAO walk took 1.2-1.5 ms of a cycle whose solve takes 0.1-0.3 ms
(docs/ismpc.md, "Cycle timing"). :func:`collection_between_ticks` freezes what was built before
the loop (models, solvers: a collection never scans them), turns the automatic collection off,
and gives the loop a function to call between two ticks, which collects the generations that
CPython's own thresholds would have collected by then (generation 0 every ``threshold0`` net
allocations, generation 1 every ``threshold1`` collections of generation 0). Generation 2 (the
loop's long-lived objects: the recording) is left to the automatic collector once the loop
ends. Before the freeze only the young generations are collected: a full collection of a
process with the simulation stack loaded (about 150,000 tracked objects) took 30-40 ms, a
tenth of a 20 s reduced-model campaign episode; cyclic garbage already in the oldest
generation is frozen with the rest and freed by the automatic collector after the loop.

Objects are freed by reference counting as before; only reference cycles wait for a
collection, at most one control period longer than with the automatic collector.
"""

from __future__ import annotations

import gc
from collections.abc import Callable, Iterator
from contextlib import contextmanager


@contextmanager
def collection_between_ticks() -> Iterator[Callable[[], None]]:
    """Inside the context the automatic collector is off; call the function it gives between
    ticks (module docstring). The collector's state is restored on exit."""
    was_enabled = gc.isenabled()
    threshold0, threshold1, _ = gc.get_threshold()
    young_collections = 0

    def between_ticks() -> None:
        nonlocal young_collections
        if gc.get_count()[0] < threshold0:
            return
        young_collections += 1
        if young_collections >= threshold1:
            young_collections = 0
            gc.collect(1)
        else:
            gc.collect(0)

    gc.collect(1)  # the young garbage; a full collection costs 30-40 ms per campaign episode
    gc.freeze()
    gc.disable()
    try:
        yield between_ticks
    finally:
        gc.unfreeze()
        if was_enabled:
            gc.enable()
