"""W6: from an async sensor's reading to the start of the first action of the plan it triggers.

Real clock. An :class:`AsyncSensor` polled every ``period`` seconds on its
own thread returns a reactor ``reading(K, T)`` stamped with
``time.perf_counter()``; the plan ``+reading(K, T) >> [took(T)]`` records,
as its first action, how long ago that was. The engine sleeps between
readings (no synchronous sensor, R16), so each sample includes waking it.
"""

from __future__ import annotations

import statistics
import time

from profeta_lang import Action, AsyncSensor, Reactor, defining
from profeta_lang.engine import Engine, RunResult

from .common import quiet


class reading(Reactor):
    pass


class took(Action):
    """Record the latency of reading ``self[0]``; stop the engine after the last sample."""

    samples: list[float] = []
    wanted = 0

    def execute(self) -> None:
        took.samples.append(time.perf_counter() - self[0])
        if len(took.samples) >= took.wanted:
            self.engine.stop()


class Stamp(AsyncSensor):
    """Every ``period`` seconds a new reading stamped with the time it was made."""

    def __init__(self, period: float):
        self.period = period
        self.k = 0

    def sense(self) -> reading:
        self.k += 1
        return reading(self.k, time.perf_counter())


def ours(n: int, period_us: int = 2000) -> dict:
    """``n`` samples, one reading every ``period_us`` microseconds."""
    took.samples = []
    took.wanted = n
    engine = Engine(reporter=quiet)
    with defining(engine):
        +reading("_", "T") >> [took("T")]
    engine.add_sensor(Stamp(period_us / 1e6))
    start = time.perf_counter()
    outcome = engine.run(wall_timeout=max(10.0, n * period_us / 1e6 * 5))
    seconds = time.perf_counter() - start
    if outcome is not RunResult.STOPPED:
        raise AssertionError(f"only {len(took.samples)} of {n} samples arrived ({outcome})")
    us = sorted(s * 1e6 for s in took.samples)
    return {
        "seconds": seconds,
        "median_us": statistics.median(us),
        "p99_us": us[min(len(us) - 1, int(len(us) * 0.99))],
        "max_us": us[-1],
        "samples": len(us),
    }
