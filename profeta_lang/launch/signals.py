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

A standard output that closes (``profeta run prog.pfa | head``) ends the run the
same way, as it ends any Unix tool: the first write that finds the pipe gone
stops the engine (``signum`` is then ``SIGPIPE``), later writes go nowhere, and
the files are finished; without this every action and sensor that prints would
fail from then on and the program would limp on with nobody to read it.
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
        self._stdout: Any = None  # sys.stdout before the guard
        self._stop_alarm = False  # the alarm ends the stop plans (R37) that block past their limit

    def __enter__(self) -> "SignalStop":
        if threading.current_thread() is not threading.main_thread():
            return self  # signals reach the main thread only: nothing to install
        if not isinstance(sys.stdout, _PipeGuard):
            self._stdout = sys.stdout
            sys.stdout = _PipeGuard(sys.stdout, self._pipe_closed)
        for sig in self._HANDLED + (signal.SIGALRM,):
            try:
                self._saved[sig] = signal.signal(sig, self._handle)
            except (ValueError, OSError):  # pragma: no cover - a platform without it
                pass
        self._active = True
        if hasattr(signal, "setitimer") and hasattr(self.engine, "stop_alarm"):
            self.engine.stop_alarm = self.arm_stop_plans  # the engine arms it around its stop plans (R37)
        return self

    def arm_stop_plans(self, seconds: float | None) -> None:
        """While the stop plans run (R37): interrupt user code that still blocks ``seconds`` from now; None: disarm."""
        if not self._active:
            return
        self._stop_alarm = seconds is not None
        signal.setitimer(signal.ITIMER_REAL, 0 if seconds is None else max(0.001, float(seconds)))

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
            if self._stop_alarm:  # the stop plans' limit (R37): not a reason of its own for the exit status
                self._stop_alarm = False
                self.engine.interrupt(frame)
            elif self.signum is None and self._armed:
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

    def reason(self) -> str | None:
        """The ``Why`` of ``stopping(Why)`` (R37) for the signal received; None when none came."""
        return {signal.SIGINT: "interrupt", signal.SIGTERM: "terminate", signal.SIGALRM: "limit"}.get(
            self.signum, None if self.signum is None else "end")

    def _pipe_closed(self) -> None:
        """The reader of standard output went away: stop as on a signal (see the module's docstring)."""
        if self.signum is None:
            self.signum = signal.SIGPIPE
        self.engine.interrupt(None)

    def __exit__(self, *exc: Any) -> None:
        if self._stdout is not None:
            sys.stdout = self._stdout
            self._stdout = None
        self.disarm()
        self._stop_alarm = False
        if getattr(self.engine, "stop_alarm", None) == self.arm_stop_plans:
            self.engine.stop_alarm = None
        for sig, old in self._saved.items():
            try:
                signal.signal(sig, old)
            except (ValueError, OSError):  # pragma: no cover
                pass
        self._saved.clear()
        self._active = False


class _PipeGuard:
    """``sys.stdout`` while a program runs: what it writes goes through, until the pipe is found closed."""

    def __init__(self, stream: Any, closed: Any):
        self._stream = stream
        self._closed = closed
        self._gone = False

    def _lost(self) -> None:
        if not self._gone:
            self._gone = True
            try:  # the interpreter's own flush at exit would fail (and say so) on the closed pipe
                os.dup2(os.open(os.devnull, os.O_WRONLY), self._stream.fileno())
            except (OSError, ValueError, AttributeError):
                pass
            self._closed()

    def write(self, text: str) -> int:
        if not self._gone:
            try:
                return self._stream.write(text)
            except BrokenPipeError:
                self._lost()
        return len(text)

    def flush(self) -> None:
        if not self._gone:
            try:
                self._stream.flush()
            except BrokenPipeError:
                self._lost()

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)
