"""An engine clock driven by ROS 2 ``/clock`` (``use_sim_time``): a program on a simulator's time."""

from __future__ import annotations

import threading
import time

from ..core.clock import Clock

__all__ = ["SimClock"]


class SimClock(Clock):
    """Time as the last ``/clock`` message says (seconds), never going backwards.

    Before the first message time stands at 0. ``sleep`` and ``wait`` wait
    in real time until the simulator's time has moved far enough: a paused
    simulator pauses the program's timers too. It is not ``virtual``: actions
    run as on the real clock (AsyncActions on workers).
    """

    virtual = False

    def __init__(self) -> None:
        self._now = 0.0
        self._changed = threading.Condition()
        self.started = threading.Event()

    def feed(self, seconds: float) -> None:
        """Advance to ``seconds`` (called from the ``/clock`` subscription)."""
        with self._changed:
            if seconds > self._now:
                self._now = seconds
                self._changed.notify_all()
        self.started.set()

    def now(self) -> float:
        return self._now

    def sleep(self, seconds: float) -> None:
        deadline = self._now + seconds
        with self._changed:
            while self._now < deadline:
                self._changed.wait(0.05)

    def wait(self, wake: threading.Event, timeout: float | None) -> bool:
        if timeout is None:
            return wake.wait()
        deadline = self._now + timeout
        while not wake.is_set():
            if self._now >= deadline:
                return False
            # Both the wake event and /clock can end the wait; poll the latter at 1 kHz.
            wake.wait(0.001)
        return True

    def __repr__(self) -> str:
        return f"SimClock(now={self._now:.3f}, wall={time.monotonic():.3f})"
