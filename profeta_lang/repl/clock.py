"""The REPL's virtual clock, :class:`PacedClock`: a background ``run`` lets virtual time pass at wall-clock speed."""

from __future__ import annotations

import threading
import time

from ..core.clock import VirtualClock

__all__ = ["PacedClock"]


class PacedClock(VirtualClock):
    """A virtual clock that, while :attr:`pacing`, lets time pass at wall-clock speed.

    A background ``run`` on a virtual clock would otherwise race virtual
    time ahead (each idle poll jumps a polling period at once). Stepping is
    never paced.
    """

    def __init__(self) -> None:
        super().__init__()
        self.pacing = False
        self.cancel = threading.Event()

    def sleep(self, seconds: float) -> None:
        if self.pacing and seconds > 0:
            self.cancel.wait(seconds)
        super().sleep(seconds)

    def wait(self, wake: threading.Event, timeout: float | None) -> bool:
        if not self.pacing:
            return super().wait(wake, timeout)
        if wake.is_set():
            return True
        if timeout is None:
            return wake.wait()
        start = time.monotonic()
        woken = wake.wait(timeout)
        VirtualClock.sleep(self, min(timeout, time.monotonic() - start) if woken else timeout)
        return woken
