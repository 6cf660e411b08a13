"""Pause Python's cyclic garbage collector around a batch of work that only builds.

Compiling a 10,000-plan file makes about a million objects, nearly all of
which live on (syntax trees, the IR, the index), and CPython's collector
looks at every one of them again each time the survivors grow by a quarter:
measured on W7 (bench/README.md), those full collections were nearly half of
the compile and found almost nothing to free. Reference counting still frees
everything without cycles at once; cycles made meanwhile are freed by a later
collection (after a big pause, the next full one).
"""

from __future__ import annotations

import gc
from contextlib import contextmanager
from typing import Iterator

__all__ = ["gc_paused", "gc_frozen", "SETTLE", "YOUNG"]

#: More new objects than this at the end of a pause: move them to the old generation at once (see gc_paused).
SETTLE = 100_000
#: The young generation's threshold inside gc_frozen (Python's default is 700).
YOUNG = 100_000


@contextmanager
def gc_paused() -> Iterator[None]:
    """Run the block with the cyclic collector off; on again after it, if it was on before.

    Nested and concurrent uses are harmless: only the outermost one that found
    the collector on turns it on again.
    """
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        made = gc.get_count()[0]  # read while still off: any allocation could collect once on
        if made > SETTLE and gc.get_freeze_count() == 0:
            # Left alone, what the block made would sit in the young generation and be
            # looked at by a young collection, then a middle one, then a full one, in
            # the middle of whatever runs next: an engine loading W7's compiled plans
            # took 2.8 s instead of 1.2 s. Freezing and unfreezing moves every tracked
            # object to the old generation without looking at any (two list splices),
            # as if it had survived those collections; the next full collection, when
            # the old generation has grown enough, looks at it once. (Not when the
            # program froze objects itself: unfreezing would undo that.)
            gc.freeze()
            gc.unfreeze()
        gc.enable()


@contextmanager
def gc_frozen() -> Iterator[None]:
    """Run the block with every object made before it left out of the collector's passes.

    For a run that works on a big heap it built before (2,000 agents loaded,
    W2 in bench/README.md): the collector's full passes during the run would
    look at every object of the load again each time the survivors grow by a
    quarter (one such pass was an eighth of W2's run), and would find nothing
    there to free. Reference counting still frees those objects as usual;
    only a cycle among them that becomes garbage during the block waits for
    a collection after it. Nothing is done when the program froze objects
    itself (unfreezing would undo that) or turned the collector off.

    The young generation is collected after ``YOUNG`` new objects instead of
    Python's 700, for the block: a run's new objects (events, bindings,
    intended means) are freed by reference counting, and its young collections
    find nothing. W2's run made 48 of them and 4 of the middle generation,
    which collected 0 objects; with ``YOUNG``, W2 costs 2.9 % fewer
    instructions and W3a 2.7 % (bench/RESULTS.md). Each young collection
    walks every object the run holds alive (an intention or two an agent),
    so with many agents fewer collections matter most: at 10,000 W2 agents,
    100,000 instead of 10,000 took the run's collections from 19 (155-194 ms,
    a tenth of the run) to one (32-39 ms). A cycle made during the block
    waits for at most ``YOUNG`` more allocations.
    """
    if not gc.isenabled() or gc.get_freeze_count() != 0:
        yield
        return
    gc.freeze()
    thresholds = gc.get_threshold()
    if 0 < thresholds[0] < YOUNG:
        gc.set_threshold(YOUNG, *thresholds[1:])
    try:
        yield
    finally:
        gc.set_threshold(*thresholds)
        gc.unfreeze()  # (back to the old generation: the next full collection looks at them again)
