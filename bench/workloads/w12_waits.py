"""W12: N intentions, each waiting on its own event (R24), woken in random order.

N goals ``waiter(I)`` each run ``wait(+ping(I))``: after them every intention
waits, and the memory per waiting intention is what Python allocated for the
N waits (``tracemalloc``, while they start: not while the events are timed). Then the N events ``ping(I)`` are asserted in a shuffled order (a
fixed seed), one at a time with the engine run until idle after each (as W3a),
each waking its one intention, which asserts ``woken(I)`` and ends. The count
of ``woken`` beliefs says every intention woke, once.
"""

from __future__ import annotations

import random
import tracemalloc

from profeta_lang import Belief, Goal, Reactor, defining, wait
from profeta_lang.core.gcpause import gc_paused
from profeta_lang.engine import Engine, RunResult

from .common import clocked, quiet


class ping(Reactor):
    pass


class woken(Belief):
    pass


class waiter(Goal):
    pass


def ours(n: int) -> dict:
    """``n`` waiting intentions, then ``n`` events in random order, each waking one."""
    engine = Engine(reporter=quiet)
    with defining(engine):
        waiter("I") >> [wait(+ping("I")), +woken("I")]
    order = list(range(n))
    random.Random(12).shuffle(order)
    pings = [ping(i) for i in order]

    def start() -> None:
        with gc_paused():  # building n suspended intentions makes objects that all live on
            for i in range(n):
                engine.achieve(waiter(i))
            if engine.run(stop_when_idle=True) is not RunResult.IDLE:
                raise AssertionError("the waiters did not all start")

    tracemalloc.start()
    before, _ = tracemalloc.get_traced_memory()
    start_s, _ = clocked(start)
    after, _ = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    if len(engine.waiting()) != n:
        raise AssertionError(f"{len(engine.waiting())} intentions wait, not {n}")

    def wake() -> None:
        for p in pings:
            engine.assert_belief(p)
            engine.run(stop_when_idle=True)

    seconds, _ = clocked(wake)
    left = len(engine.waiting())
    done = len(engine.kb.candidates("woken", 1))
    if left or done != n:
        raise AssertionError(f"{done} of {n} intentions woke; {left} still wait")
    return {"seconds": seconds, "events_per_s": n / seconds, "start_s": start_s,
            "bytes_per_waiting": (after - before) / n}
