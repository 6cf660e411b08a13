"""Timers (R17): beliefs asserted after a delay or every period, on the engine's clock."""

from __future__ import annotations

import heapq

from ..core import ir
from ..core.ir import BeliefKind
from ..core.trace import TraceKind
from .asks import PendingAsk, timed_out
from .workers import MIN_PERIOD

__all__ = ["Timers"]

_REACTOR = BeliefKind.REACTOR


class Timers:
    """R17 for :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    def add_timer(self, seconds: float, name: str, args: tuple = (), *, every: bool = False) -> None:
        """R17: assert ``name(*args)`` after ``seconds`` on the engine's clock (``every``: each ``seconds``).

        The belief is asserted at the start of the first cycle at or after
        its time, with the kind its name is declared with (a reactor when
        undeclared), as external input is; nothing blocks meanwhile: sensors
        are polled and events handled. On a virtual clock the idle engine
        moves time straight to the next timer. The built-ins ``after``,
        ``every`` and ``cancel_timer`` call this.
        """
        seconds = float(seconds)
        if not seconds >= 0 or seconds == float("inf"):
            raise ValueError(f"a timer needs a finite, non-negative number of seconds, got {seconds!r}")
        if every and seconds < MIN_PERIOD:
            raise ValueError(f"a periodic timer needs a period of at least {MIN_PERIOD} s, got {seconds!r}")
        if not isinstance(name, str) or not name:
            raise ValueError(f"a timer names the belief it asserts, as a string; got {name!r}")
        self._timer_seq += 1
        clock = self.clock
        heapq.heappush(self._own_list("_timers"), [clock.plus(clock.now(), seconds), self._timer_seq, name, tuple(args), seconds if every else None])
        self._wake.set()

    def cancel_timers(self, name: str) -> int:
        """R17: cancel every timer that would assert ``name``; how many there were."""
        kept = [t for t in self._timers if t[2] != name]
        cancelled = len(self._timers) - len(kept)
        if cancelled:
            heapq.heapify(kept)
            self._timers = kept
        return cancelled

    def timers(self) -> list[tuple[float, str, tuple, float | None]]:
        """The timers waiting, soonest first: ``(due time, name, args, period or None)``."""
        return [(t[0], t[2], t[3], t[4]) for t in sorted(self._timers) if t[2] is not None]  # (not waits' limits)

    def _prune_timers(self) -> None:
        """Drop the limits of waits that ended from the top of the heap (they are left in it when a wait ends early)."""
        timers = self._timers
        while timers and timers[0][2] is None and timers[0][3] is None:
            heapq.heappop(timers)

    def _no_live_timers(self) -> bool:
        """True when every timer left is the limit of a wait that ended (R24): none will ever fire."""
        self._prune_timers()
        return not self._timers

    def _fire_timers(self) -> None:
        """R17: the timers due by now assert their beliefs, in order of due time, before other input."""
        timers = self._timers
        now = self.clock.now()
        while timers and timers[0][0] <= now:
            due, _, name, args, period = timers[0]
            if name is None:  # a wait's limit (R24) or an ask's (R35): its waiter, None once it ended
                heapq.heappop(timers)
                if type(args) is PendingAsk:
                    timed_out(self, args)
                elif args is not None:
                    self._wait_timed_out(args)
                continue
            if period is None:
                heapq.heappop(timers)
            else:  # a ticker: the next time is counted from the last due time, so it does not drift
                timers[0][0] = self.clock.plus(due, period * (int((now - due) / period) + 1))
                heapq.heapreplace(timers, timers[0])
            kind = self._kinds.get(name, _REACTOR)
            if self._observers:
                self._emit(TraceKind.INPUT, op="add", atom=ir.Atom(name, args), belief_kind=kind, source="timer")
            self._assert(name, args, kind)
