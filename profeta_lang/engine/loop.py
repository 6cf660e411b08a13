"""Running cycles (R16): run() loops over cycles until halted, stopped, a limit or idle, and waits without spinning."""

from __future__ import annotations

import os
import threading
import time
from enum import Enum
from typing import Any, Callable

from ..core.clock import RealClock
from ..core.trace import TraceKind
from .codegen.evpath import build_event_path
from .lazyevent import LazyEvent
from .running import RUNNING
from .shared import SET_EVENT

__all__ = ["RunLoop", "RunResult"]

class RunResult(Enum):
    """Why :meth:`Engine.run` returned."""

    HALTED = "halted"
    """``halt()`` ran."""
    STOPPED = "stopped"
    """``stop()`` was called."""
    CYCLE_LIMIT = "cycle_limit"
    """``max_cycles`` cycles ran."""
    TIME_LIMIT = "time_limit"
    """The engine clock reached ``until``, or ``wall_timeout`` real seconds passed."""
    IDLE = "idle"
    """Nothing left to do (only with ``stop_when_idle``)."""
    INTERRUPTED = "interrupted"
    """Ctrl-C (SIGINT), or :meth:`Engine.interrupt` out of user code."""
    TERMINATED = "terminated"
    """SIGTERM (set by ``profeta run``, which stops on it as on Ctrl-C)."""


# The outcomes as plain module globals: an Enum class's attribute goes through
# EnumType.__getattr__ (CPython 3.11), some 300 ns a read, and every run() of
# a many-agent system (W2) reads two of them.
_HALTED, _STOPPED, _IDLE = RunResult.HALTED, RunResult.STOPPED, RunResult.IDLE
_CYCLE_LIMIT, _TIME_LIMIT, _INTERRUPTED = RunResult.CYCLE_LIMIT, RunResult.TIME_LIMIT, RunResult.INTERRUPTED


def _general(engine: Any, stop_when_idle: bool) -> RunResult | None:
    """Up to 256 cycles of an unbounded run the general way (:attr:`RunLoop.event_paths` False)."""
    return engine._run_cycles(256, engine.cycle, None, None, None, stop_when_idle)


#: The longest real-time idle wait between two looks at the stop flag (see Engine._wait_real).
_WAIT_SLICE = 0.2


class RunLoop:
    """R16 for :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    #: Whether an unbounded :meth:`run` goes through the program's event path (codegen.evpath, docs/compile.md);
    #: False (or the environment's PROFETA_EVENT_PATHS=0): through the general cycle only. The same program
    #: gives the same lines and traces either way.
    event_paths = os.environ.get("PROFETA_EVENT_PATHS", "1") != "0"

    def idle(self) -> bool:
        """True when EQ, IS, the input queue and the timers are empty and no async work is pending.

        The event path (codegen.evpath) writes this test out: a change here is a change there.
        """
        return (not self._eq and not self._is and not self._inbox and (not self._timers or self._no_live_timers())
                and self._async_pending == 0 and self._ready is None)

    def run(
        self,
        max_cycles: int | None = None,
        until: float | None = None,
        wall_timeout: float | None = None,
        stop_when_idle: bool = False,
    ) -> RunResult:
        """Run cycles until halted, stopped, a limit is reached, or (optionally) idle (R16).

        Args:
            max_cycles: stop after this many cycles (counted from this call).
            until: stop when the engine clock reaches this time.
            wall_timeout: stop after this many real seconds (checked between
                steps too, so a cycle that loops is cut short, R21).
            stop_when_idle: return IDLE when nothing is left to do and no
                sensor or timer could ever change that.

        A :meth:`stop` made before the call makes it return ``STOPPED`` at
        once; every return clears it. A halted engine is shut down (R20).
        """
        start_cycle = self.cycle
        wall_end = None if wall_timeout is None else time.monotonic() + wall_timeout
        self._runner = threading.get_ident()
        self._wall_end = wall_end
        outer = getattr(RUNNING, "engine", None)  # what now() reads meanwhile (engine/running.py)
        RUNNING.engine = self
        try:
            if not self._started:
                self.start()
            if self._async_sensors:
                self._start_sensor_threads()
            if max_cycles is None and until is None and wall_end is None:
                # Unbounded: the program's event path (codegen.evpath), made for its plans and stage at the
                # first such run; it runs each cycle as _cycle would, the general way whenever it must.
                while True:
                    path = self._library.evpaths.get(self.stage)
                    if path is None:
                        path = self._event_path()
                    outcome = path(self, stop_when_idle)
                    if outcome is not None:
                        break
            else:
                while True:  # in short calls, for the reason given in _run_steps
                    outcome = self._run_cycles(256, start_cycle, max_cycles, until, wall_end, stop_when_idle)
                    if outcome is not None:
                        break
            if outcome is _IDLE and self._pending_add:
                self._release_pending()
        except KeyboardInterrupt:
            outcome = _INTERRUPTED
        finally:
            RUNNING.engine = outer
            self._runner = None
            self._wall_end = None
            room = self._room
            if room is not SET_EVENT and not room.is_set():  # set() takes the Event's lock: W3a runs once per event
                room.set()  # producers waiting for room go on: nobody empties the queue now
            if self._sensor_threads or self._executor is not None:
                self._stop_threads()
            self._stopping = False
        self._last_outcome = outcome
        if outcome is _HALTED:
            self.shutdown("halt")
        return outcome

    def _release_pending(self) -> None:
        """Idle, with no event queued: give back R05's tables of queued ``+b``, empty now but still sized
        for what they held (W2's engines: 670 of their 4,650 bytes). Run on the engine's thread, in run()."""
        pending = self._pending_add
        if not any(pending.values()):
            self._pending_add = {}

    def _event_path(self) -> Callable[[Any, bool], RunResult | None]:
        """The event path of the engine's plans in its stage, made now and kept by its library (one for all its engines).

        With :attr:`event_paths` False, the general loop (every cycle :meth:`_cycle`): tests run programs both ways.
        """
        library, stage = self._library, self.stage
        if not self.event_paths:
            return _general
        path = library.evpaths[stage] = build_event_path(library, stage, (_HALTED, _STOPPED, _IDLE), TraceKind.HALT)
        return path

    def _run_cycles(
        self,
        budget: int,
        start_cycle: int,
        max_cycles: int | None,
        until: float | None,
        wall_end: float | None,
        stop_when_idle: bool,
    ) -> RunResult | None:
        """Up to ``budget`` cycles of :meth:`run`; why it must return, or None to go on."""
        clock = self.clock
        bounded = max_cycles is not None
        limited = bounded or until is not None or wall_end is not None
        while budget:
            budget -= 1
            if self._halted:
                return _HALTED
            if self._stopping:
                return _STOPPED
            if limited:
                if max_cycles is not None and self.cycle - start_cycle >= max_cycles:
                    return _CYCLE_LIMIT
                if (until is not None and clock.now() >= until) or (wall_end is not None and time.monotonic() >= wall_end):
                    return _TIME_LIMIT
            # The cycle's start matters only to an idle wait that sleeps out a polling period.
            started = clock.now() if (self._sensors or bounded) else 0.0
            self._cycle()  # run() checked halted and started; it waits below, not step()'s way
            if self._eq or self._inbox or self._stopping:
                continue  # R16: while EQ holds events, cycles follow at once (a halt is seen at the top)
            if self._halted:
                return _HALTED
            if stop_when_idle and not (self._sensors or self._async_sensors) and self.idle():
                return _IDLE
            self._idle_wait(started, until, wall_end, bounded, stop_when_idle)
        return None

    def _idle_wait(self, started: float, until: float | None, wall_end: float | None, bounded: bool, stop_when_idle: bool) -> None:
        """Wait without spinning: the rest of the polling period, until the next timer, or until input arrives.

        With a cycle limit (``bounded``) an idle cycle lasts at most one
        polling period, so that the limit is reached even with no input.
        The wake-up Event is cleared here, and what may have set it since the
        last look is looked at again, so that no wake-up is lost.
        """
        wake = self._wake
        if wake.is_set():
            if wake is SET_EVENT:  # the shared one, which nobody clears: the engine's own from now on, unset
                wake = self._wake = LazyEvent()
            else:
                wake.clear()
            if self._inbox or self._halted or self._stopping:
                return
            if stop_when_idle and self.idle() and not (self._sensors or self._async_sensors):
                return  # async work ended since run() looked: it returns IDLE now
        clock = self.clock
        timeout: float | None = None
        if self._sensors or bounded:
            timeout = max(0.0, self.poll_period - (clock.now() - started))
        elif self._async_sensors and not self._sensor_threads:
            timeout = max(0.0, min(due for _, due in self._async_sensors) - clock.now())
        if self._timers:  # R17: wake for the next timer (or the next wait's limit, R24)
            self._prune_timers()
        if self._timers:
            left = max(0.0, self._timers[0][0] - clock.now())
            timeout = left if timeout is None else min(timeout, left)
        if until is not None:
            left = until - clock.now()
            timeout = left if timeout is None else min(timeout, left)
        if clock.virtual:
            if timeout is not None:
                clock.wait(wake, timeout)
                return
            # Nothing timed: only another thread can bring work; wait in real time.
            real = None if wall_end is None else max(0.0, wall_end - time.monotonic())
            self._wait_real(wake.wait, real)
            return
        if wall_end is not None:
            left = max(0.0, wall_end - time.monotonic())
            timeout = left if timeout is None else min(timeout, left)
        if type(clock) is RealClock:
            self._wait_real(wake.wait, timeout)
        else:
            clock.wait(wake, timeout)

    def _wait_real(self, wait: Callable[[float], bool], timeout: float | None) -> None:
        """Wait on the wake-up for ``timeout`` real seconds (None: until woken), in slices of 0.2 s.

        A signal handler's :meth:`interrupt` cannot always set the wake-up
        (see there): between slices the stop flag is looked at, so a stop is
        seen within a slice.
        """
        end = None if timeout is None else time.monotonic() + timeout
        while not self._stopping:
            left = _WAIT_SLICE if end is None else min(_WAIT_SLICE, end - time.monotonic())
            if left <= 0 or wait(left):
                return
