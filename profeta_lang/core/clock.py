"""Real and virtual time behind one interface.

Everything in the project that waits or reads the time goes through a
clock: ``wait_seconds``, the engine's idle sleep (R16), async sensors'
periods, simulations. On a :class:`VirtualClock` a program that waits 30 s
takes no real time, and a run is deterministic. Virtual time is exact (R28):
the clock counts whole nanoseconds, and times computed on it with
:meth:`Clock.plus` land on that grid, so fifty waits of 0.1 s read 5.0.
"""

from __future__ import annotations

import threading
import time

__all__ = ["Clock", "RealClock", "VirtualClock", "TICKS_PER_SECOND"]

#: The virtual clock's resolution: it counts whole nanoseconds.
TICKS_PER_SECOND = 1_000_000_000


class Clock:
    """The interface: ``now()``, ``sleep()``, and an interruptible ``wait()``."""

    # No instance dict of its own: RealClock, made with every engine (W2: thousands), is one small
    # object. A subclass without __slots__ (a user's clock) has a __dict__ as usual.
    __slots__ = ()

    virtual: bool = False

    def now(self) -> float:
        """Seconds since the clock started."""
        raise NotImplementedError

    def sleep(self, seconds: float) -> None:
        """Let ``seconds`` pass (blocking the caller)."""
        raise NotImplementedError

    def wait(self, wake: threading.Event, timeout: float | None) -> bool:
        """Wait until ``wake`` is set or ``timeout`` seconds pass; True when woken."""
        raise NotImplementedError

    def plus(self, t: float, seconds: float) -> float:
        """The time ``seconds`` after ``t`` on this clock (a timer's due time, a period's next tick).

        A virtual clock's sum lands on its grid of whole nanoseconds (R28), so
        that comparing it with :meth:`now` later never misses by a rounding error.
        """
        return t + seconds


class RealClock(Clock):
    """Wall-clock time (monotonic), starting at 0 when created."""

    __slots__ = ("_origin",)

    def __init__(self) -> None:
        self._origin = time.monotonic()

    def now(self) -> float:
        return time.monotonic() - self._origin

    def sleep(self, seconds: float) -> None:
        if seconds > 0:
            time.sleep(seconds)

    def wait(self, wake: threading.Event, timeout: float | None) -> bool:
        return wake.wait(timeout)


class VirtualClock(Clock):
    """Simulated time: ``sleep(s)`` advances ``now()`` by ``s`` at once.

    ``wait`` with a timeout advances time too, unless the wake event is
    already set; without a timeout it blocks (in real time) until woken, as
    nothing else could ever happen. Time is kept as a whole number of
    nanoseconds (R28): every step lands on that grid, so adding 0.1 fifty
    times reads 5.0 and a time prints as it was written.
    """

    virtual = True

    def __init__(self, start: float = 0.0) -> None:
        self._ticks = _ticks(start)
        self._now = self._ticks / TICKS_PER_SECOND  # now() as a float, made once per move
        self._lock = threading.Lock()

    def now(self) -> float:
        return self._now

    def sleep(self, seconds: float) -> None:
        if seconds > 0:
            step = _ticks(seconds)
            with self._lock:
                self._ticks += step
                self._now = self._ticks / TICKS_PER_SECOND

    def advance_to(self, t: float) -> None:
        """Move time forward to ``t`` (never backwards)."""
        target = _ticks(t)
        with self._lock:
            if target > self._ticks:
                self._ticks = target
                self._now = target / TICKS_PER_SECOND

    def wait(self, wake: threading.Event, timeout: float | None) -> bool:
        if wake.is_set():
            return True
        if timeout is None:
            return wake.wait()
        self.sleep(timeout)
        return wake.is_set()

    def plus(self, t: float, seconds: float) -> float:
        return (_ticks(t) + _ticks(seconds)) / TICKS_PER_SECOND


def _ticks(seconds: float) -> int:
    """``seconds`` as the nearest whole number of the virtual clock's ticks."""
    try:
        return round(float(seconds) * TICKS_PER_SECOND)
    except (OverflowError, ValueError):  # inf, nan: no time on the grid
        raise ValueError(f"virtual time moves by a finite number of seconds, not {seconds!r}") from None
