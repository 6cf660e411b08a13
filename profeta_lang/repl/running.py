"""The REPL commands that run the program: ``step``, ``run`` in the background, ``pause``, ``wait``, ``trace``.

:class:`RunCommands` is mixed into :class:`~profeta_lang.repl.session.Session`;
a background run is a thread on the session's engine, paced on a
:class:`~profeta_lang.repl.clock.PacedClock` when the clock is virtual.
"""

from __future__ import annotations

import re
import threading
import time

from ..views.trace import TextTrace
from .clock import PacedClock
from .line import LineError

__all__ = ["RunCommands"]

#: ``step 5s``, ``step 0.5s``: a number of seconds of engine time (both sessions' ``step``).
SECONDS = re.compile(r"(\d+(?:\.\d*)?|\.\d+)s\Z")


class RunCommands:
    """Stepping and background runs of the session's engine, and the ``trace`` switch."""

    # ------------------------------------------------------------ running

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def cmd_step(self, arg: str, col: int) -> None:
        n, seconds = 1, None
        if arg:
            m = SECONDS.match(arg)
            if m is not None and float(m.group(1)) > 0:
                seconds = float(m.group(1))
            elif not arg.isdigit() or int(arg) < 1:
                raise LineError("expected a number of cycles or of seconds: step N, step 5s", col, col + len(arg))
            else:
                n = int(arg)
        if self.running:
            raise LineError("the program is running in the background: pause first", 1, 5)
        if self.engine.halted:
            self.write("the program has halted; reload to start again")
            return
        trace = None
        if not self.trace_on:
            trace = TextTrace(self.write, diagnostics=False)
            self.engine.add_observer(trace)
        start = self.engine.cycle
        try:
            if seconds is not None:
                self._step_for(seconds)
            for _ in range(n if seconds is None else 0):
                if self.engine.halted:
                    break
                self.engine.step()
        finally:
            if trace is not None:
                self.engine.remove_observer(trace)
        ran = self.engine.cycle - start
        summary = f"{ran} cycle{'s' if ran != 1 else ''} run; now cycle {self.engine.cycle}, t={self.engine.clock.now():.3f}"
        if self.engine.halted:
            summary += f"; halted (status {self.engine.exit_status})"
        self.write(summary)

    def _step_for(self, seconds: float) -> None:
        """``step 5s``: the cycles of the next ``seconds`` of engine time, as ``profeta run --until`` runs them.

        On a virtual clock that takes no wall time (idle stretches are jumped
        over, as a run jumps them); on a real clock it takes those seconds.
        """
        engine = self.engine
        if not engine.clock.virtual:
            self.write(f"stepping {seconds:g} s on the real clock")
        engine.run(until=engine.clock.now() + seconds)

    def cmd_run(self, arg: str, col: int) -> None:
        self._no_arg("run", arg, col)
        if self.running:
            self.write("already running")
            return
        if self.engine.halted:
            self.write("the program has halted; reload to start again")
            return
        engine = self.engine
        clock = engine.clock
        if isinstance(clock, PacedClock):
            clock.cancel.clear()
            clock.pacing = True

        def work() -> None:
            try:
                outcome = engine.run()
            except Exception as exc:
                self.write(f"error: the run stopped: {type(exc).__name__}: {exc}")
                return
            finally:
                if isinstance(clock, PacedClock):
                    clock.pacing = False
            if outcome.value != "stopped":
                self.write(f"run ended ({outcome.value}) at cycle {engine.cycle}")

        self.write("running in the background (pause to stop)")
        self._thread = threading.Thread(target=work, name="profeta-repl-run", daemon=True)
        self._thread.start()

    def cmd_pause(self, arg: str, col: int) -> None:
        self._no_arg("pause", arg, col)
        if not self.running:
            self.write("not running")
            return
        self._pause()

    def _pause(self, quiet: bool = False) -> None:
        thread = self._thread
        if thread is None or not thread.is_alive():
            return
        self.engine.stop()
        clock = self.engine.clock
        if isinstance(clock, PacedClock):
            clock.cancel.set()
        thread.join(timeout=5.0)
        self._thread = None
        if not quiet:
            self.write(f"paused at cycle {self.engine.cycle}, t={clock.now():.3f}")

    def cmd_wait(self, arg: str, col: int) -> None:
        timeout = 10.0
        if arg:
            try:
                timeout = float(arg)
            except ValueError:
                raise LineError("expected seconds: wait SECONDS", col, col + len(arg)) from None
        if not self.running:
            self.write("not running")
            return
        if not self.settle(timeout, with_sensors=True):
            self.write("still running")

    def settle(self, timeout: float = 5.0, *, with_sensors: bool = False) -> bool:
        """Wait (at most ``timeout`` s) until a background run has halted or sits idle.

        Used before each piped line, so that a script's output does not
        depend on thread timing. A program with sensors is never idle, so
        unless ``with_sensors`` it is not waited for.
        """
        thread = self._thread
        if thread is None:
            return True
        engine = self.engine
        if engine.sensors and not with_sensors:
            return False
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if not thread.is_alive():
                thread.join()
                self._thread = None
                return True
            if engine.idle() and not engine.sensors:
                cycle = engine.cycle
                time.sleep(0.02)
                if engine.idle() and engine.cycle == cycle:
                    return True
                continue
            time.sleep(0.005)
        return False

    def cmd_trace(self, arg: str, col: int) -> None:
        if arg not in ("on", "off"):
            raise LineError("expected on or off: trace on|off", col, col + max(1, len(arg)))
        on = arg == "on"
        if on and self._trace is None:
            self._trace = TextTrace(self.write, diagnostics=False)
            self.engine.add_observer(self._trace)
        elif not on and self._trace is not None:
            self.engine.remove_observer(self._trace)
            self._trace = None
        self.trace_on = on
        self.write(f"trace {arg}")
