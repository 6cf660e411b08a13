"""Real and virtual time behind one interface.

Everything in the project that waits or reads the time goes through a
clock: ``wait_seconds``, the engine's idle sleep (R16), async sensors'
periods, simulations. On a :class:`VirtualClock` a program that waits 30 s
takes no real time, and a run is deterministic.
"""

from __future__ import annotations

import threading
import time

__all__ = ["Clock", "RealClock", "VirtualClock"]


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
    nothing else could ever happen.
    """

    virtual = True

    def __init__(self, start: float = 0.0) -> None:
        self._now = float(start)
        self._lock = threading.Lock()

    def now(self) -> float:
        return self._now

    def sleep(self, seconds: float) -> None:
        if seconds > 0:
            with self._lock:
                self._now += seconds

    def advance_to(self, t: float) -> None:
        """Move time forward to ``t`` (never backwards)."""
        with self._lock:
            if t > self._now:
                self._now = t

    def wait(self, wake: threading.Event, timeout: float | None) -> bool:
        if wake.is_set():
            return True
        if timeout is None:
            return wake.wait()
        self.sleep(timeout)
        return wake.is_set()
