"""Pause Python's cyclic garbage collector around a batch of work that only builds.

Compiling a 10,000-plan file makes about a million objects, nearly all of
which live on (syntax trees, the IR, the index), and CPython's collector
looks at every one of them again each time the survivors grow by a quarter:
measured on W7 (bench/README.md), those full collections were nearly half of
the compile and found almost nothing to free. Reference counting still frees
everything without cycles at once; cycles made meanwhile wait for the first
collection after the pause.
"""

from __future__ import annotations

import gc
from contextlib import contextmanager
from typing import Iterator

__all__ = ["gc_paused", "SETTLE"]

#: More new objects than this at the end of a pause: collect at once (see gc_paused).
SETTLE = 100_000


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
        gc.enable()
        if gc.get_count()[0] > SETTLE:
            # Left alone, what the block made would be looked at by a young collection,
            # by a middle one, then by a full one (the survivors having grown by more
            # than a quarter), each in the middle of whatever runs next: an engine
            # loading the compiled plans took 2.8 s instead of 1.2 s after W7's
            # compile. One full collection now moves it all to the old generation
            # at once, and makes it the base the next full collection waits on.
            gc.collect()
