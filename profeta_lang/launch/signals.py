"""Stopping a running program from outside: Ctrl-C, SIGTERM, and a wall-clock limit (R21).

``profeta run`` runs the engine inside :class:`SignalStop`. The first
SIGINT or SIGTERM (what systemd, ``docker stop`` and launch files send)
stops the engine at once through :meth:`Engine.interrupt
<profeta_lang.engine.Engine.interrupt>`, also out of user code that blocks
(an action sleeping, a sensor waiting on a device); the recording and trace
files are then finished as on any other end. A second signal, for when
even that hangs (a ``stop()`` hook that never returns, say), ends the
process at once.

A wall-clock limit is kept the same way: an alarm shortly after the limit
interrupts user code that blocks past it (the engine itself looks at the
limit between steps).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from typing import Any

__all__ = ["SignalStop", "exit_code_for"]

#: The grace after a wall-clock limit before blocking user code is interrupted.
TIMEOUT_GRACE = 0.25


def exit_code_for(signum: int) -> int:
    """The shell's exit status for a process ended by ``signum``: 130 for SIGINT, 143 for SIGTERM."""
    return 128 + int(signum)


class SignalStop:
    """While active (a ``with`` block on the main thread), SIGINT and SIGTERM stop ``engine``.

    Attributes:
        signum: the first signal received (``signal.SIGINT``, ``SIGTERM``, or
            ``SIGALRM`` for the wall-clock limit), None when none came.
    """

    _HANDLED = (signal.SIGINT, signal.SIGTERM)

    def __init__(self, engine: Any):
        self.engine = engine
        self.signum: int | None = None
        self._armed = True
        self._saved: dict[int, Any] = {}
        self._active = False

    def __enter__(self) -> "SignalStop":
        if threading.current_thread() is not threading.main_thread():
            return self  # signals reach the main thread only: nothing to install
        for sig in self._HANDLED + (signal.SIGALRM,):
            try:
                self._saved[sig] = signal.signal(sig, self._handle)
            except (ValueError, OSError):  # pragma: no cover - a platform without it
                pass
        self._active = True
        return self

    def arm_timeout(self, seconds: float | None) -> None:
        """Interrupt user code that still blocks ``seconds`` (plus a short grace) from now."""
        if seconds is None or not self._active or not hasattr(signal, "setitimer"):
            return
        signal.setitimer(signal.ITIMER_REAL, max(0.001, float(seconds) + TIMEOUT_GRACE))

    def disarm(self) -> None:
        """The run is over: a first signal now only marks the stop (clean-up goes on unbroken)."""
        self._armed = False
        if self._active and hasattr(signal, "setitimer"):
            signal.setitimer(signal.ITIMER_REAL, 0)

    def _handle(self, signum: int, frame: Any) -> None:
        if signum == signal.SIGALRM:
            if self.signum is None and self._armed:
                self.signum = signum
                self.engine.interrupt(frame)
            return
        if self.signum is not None and self.signum != signal.SIGALRM:
            # The second Ctrl-C (or SIGTERM): whatever hangs, the process ends now.
            try:
                sys.stderr.write("profeta: second signal: exiting at once\n")
                sys.stderr.flush()
            finally:
                os._exit(exit_code_for(signum))
        self.signum = signum
        # interrupt(None) stops without raising, and without a blocking set in the handler.
        self.engine.interrupt(frame if self._armed else None)

    def __exit__(self, *exc: Any) -> None:
        self.disarm()
        for sig, old in self._saved.items():
            try:
                signal.signal(sig, old)
            except (ValueError, OSError):  # pragma: no cover
                pass
        self._saved.clear()
        self._active = False
