"""Intentions that wait (R24), and AsyncActions whose end returns to the plan that awaits them (R25).

A ``wait(...)`` step suspends the running intention: its plans leave IS
together, and the engine goes on with its cycles (sensors polled, events
taken, other intentions run). The wait ends when an event that matches its
pattern is taken (R01 2; the match's bindings flow into the rest of the
body), when the AsyncAction it awaits ends, or when its time is up: a plain
``wait(S)`` then goes on, the others fail (R12). An intention whose wait
ended is *ready*: after the cycle's own intentions have run (R01 3), the
ready ones run in the order their waits ended, each until it ends or waits
again. A program that never waits takes none of these paths.
"""

from __future__ import annotations

import copy
import heapq
from collections import deque
from typing import Any

from ..core import ir
from ..core.errors import PlanFailure, Severity
from ..core.faults import describe
from ..core.terms import Var, freeze_args, match_args
from ..core.trace import TraceKind
from .queues import Q_ADD, Q_WAKE, Intention
from .recovery import code_span
from .steps import substitute
from .workers import IN_ACTION

__all__ = ["Waits", "Waiter", "WaitingIntention"]

_WAITING, _READY, _OVER = "waiting", "ready", "over"


class Waiter:
    """A suspended intention: its plans, what it waits for, and how its wait ended."""

    __slots__ = ("seq", "frames", "current", "step", "sign", "name", "pattern", "key", "action", "entry", "state",
                 "failure", "what", "since", "until", "reason", "seconds")

    def __init__(self, seq: int, frames: list, current: Intention, step: tuple, since: float) -> None:
        self.seq = seq
        self.frames = frames  # IS as it was, bottom first (R07 may have popped ``current`` already)
        self.current = current  # the plan whose step waits: its bindings get the match's
        self.step = step
        self.sign: Any = None  # an event's sign (Q_ADD or Q_DEL), or None
        self.name: str | None = None
        self.pattern: tuple = ()
        self.key: Any = None  # the pattern's values when it is ground (an index key), else None
        self.action: Any = None  # the AsyncAction awaited (R25), or None
        self.entry: list | None = None  # its limit in the timer heap, or None
        self.state = _WAITING
        self.failure: BaseException | None = None
        self.what = ""
        self.since = since
        self.until: float | None = None
        self.reason = ""
        self.seconds: float | None = None


class WaitingIntention:
    """What :meth:`Waits.waiting` shows of an intention that waits (REPLs, inspectors, tests).

    Attributes:
        waiting_for: the event pattern (``+arrived("c8")``), the action awaited
            (``go_to("c8")``) or the time (``2.5 s``), as the language writes it.
        since: when the wait began, on the engine's clock.
        until: when it times out (None: never).
        intentions: its plans, bottom first, as :meth:`Engine.intentions` lists IS.
    """

    __slots__ = ("waiting_for", "since", "until", "intentions")

    def __init__(self, w: Waiter) -> None:
        self.waiting_for = w.what
        self.since = w.since
        self.until = w.until
        self.intentions = list(w.frames) + ([] if any(f is w.current for f in w.frames) else [w.current])

    def __repr__(self) -> str:
        limit = f" until t={self.until:g}" if self.until is not None else ""
        return f"<waiting for {self.waiting_for} since t={self.since:g}{limit}>"


class _Index:
    """The waiters of one event name: by their pattern's values when ground, else in a list to match one by one."""

    __slots__ = ("ground", "open")

    def __init__(self) -> None:
        self.ground: dict[Any, list[Waiter]] = {}
        self.open: list[Waiter] = []


def _seconds(value: Any, bindings: dict, what: str) -> float:
    """A wait's limit or time, substituted and checked: a finite number of seconds above 0 (R24)."""
    if type(value) is Var:
        if value.name not in bindings:
            raise PlanFailure(f"the time of {what} is the unbound variable \"{value.name}\" (R14)")
        value = bindings[value.name]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < float("inf"):
        raise PlanFailure(f"{what} needs a positive number of seconds, got {value!r}")
    return float(value)


class Waits:
    """R24, R25 for :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    _wait_seq = 0

    # ---------------------------------------------------------------- starting a wait

    def _wait(self, current: Intention, step: tuple) -> None:
        """The step ``wait(...)`` of ``current``: the running intention leaves IS and waits (R24, R25).

        Called by the plan's generated code; a bad time or an unbound action
        argument raises here, before anything is suspended (a failure, R12).
        """
        node: ir.Wait = step[1]
        b = current.bindings
        event, awaited = node.event, node.action
        if event is None and awaited is None:
            limit = _seconds(node.timeout, b, "wait")
        else:
            limit = None if node.timeout is None else _seconds(node.timeout, b, "the limit of wait")
        action = None
        if awaited is not None:
            args = substitute(awaited.atom.args, b)  # R14: an awaited action's arguments are ground
            action = copy.copy(step[4])
            action._args = args
            action._engine = self
        self._wait_seq += 1
        clock = self.clock
        now = clock.now()
        w = Waiter(self._wait_seq, list(self._is), current, step, now)
        self._is.clear()  # the whole intention waits: IS is free for the others
        if event is not None:
            w.sign = event.kind._value_
            w.name = event.atom.name
            w.pattern = event.atom.args
            values = tuple(b.get(a.name, a) if type(a) is Var else a for a in w.pattern)
            w.what = ("+" if w.sign is Q_ADD else "-") + str(ir.Atom(w.name, values))
            if not any(type(v) is Var for v in values):
                w.key = values
            self._index_waiter(w)
        elif action is not None:
            w.action = action
            w.what = str(ir.Atom(awaited.atom.name, action._args))
        else:
            w.what = f"{limit:g} s"
        waiting = self._waiting
        if waiting is None:  # (None while nothing waits)
            waiting = self._waiting = {}
        waiting[w.seq] = w
        if limit is not None:
            w.seconds = limit
            w.until = clock.plus(now, limit)
            self._timer_seq += 1
            w.entry = [w.until, self._timer_seq, None, w, None]  # a timer entry of no name: see _fire_timers
            heapq.heappush(self._own_list("_timers"), w.entry)
        if self._observers:
            self._emit(TraceKind.WAIT, waiting_for=w.what, until=w.until, plan=current.plan.plan)
        if action is not None:
            self._start_awaited(w, step)

    def _index_waiter(self, w: Waiter) -> None:
        index = self._awaited_events
        if index is None:
            index = self._awaited_events = {}
        entry = index.get(w.name)
        if entry is None:
            entry = index[w.name] = _Index()
        if w.key is not None:
            try:
                entry.ground.setdefault(freeze_args(w.key), []).append(w)
                return
            except TypeError:
                w.key = None
        entry.open.append(w)

    def _start_awaited(self, w: Waiter, step: tuple) -> None:
        """R25: run the awaited AsyncAction; its end comes back through the input queue, on every clock."""
        action = w.action

        def done(exc: BaseException | None) -> None:
            active = getattr(IN_ACTION, "active", False)
            IN_ACTION.active = True  # the engine's own doing: a replay runs the action again
            try:
                self._queue_input((Q_WAKE, w, exc, None, None))
            finally:
                IN_ACTION.active = active

        if not self.clock.virtual:
            self._submit_async(action, step, done)
            return
        # On a virtual clock it runs here, taking no time, and ends at the next cycle as on a worker.
        active = getattr(IN_ACTION, "active", False)
        IN_ACTION.active = True
        try:
            action.execute()
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # noqa: BLE001 - the awaiting intention's failure (R25)
            done(exc)
        else:
            done(None)
        finally:
            IN_ACTION.active = active

    # ---------------------------------------------------------------- ending a wait

    def _wake_waiters(self, sign: Any, name: str, args: tuple) -> None:
        """R24: the event just taken ends the waits whose pattern it matches, oldest first."""
        entry = self._awaited_events.get(name)
        if entry is None:
            return
        found: list[Waiter] = []
        if entry.ground:
            try:
                found.extend(w for w in entry.ground.get(freeze_args(args), ()) if w.sign is sign)
            except TypeError:
                pass
        matched: dict[int, dict] = {}
        for w in entry.open:
            if w.sign is sign:
                bindings = match_args(w.pattern, args, w.current.bindings)
                if bindings is not None:
                    found.append(w)
                    matched[w.seq] = bindings
        if len(found) > 1:
            found.sort(key=lambda w: w.seq)
        for w in found:
            bindings = matched.get(w.seq)
            if bindings is not None:
                w.current.bindings = bindings  # the match's bindings flow into the rest of the body
            self._end_wait(w, "event")

    def _wait_timed_out(self, w: Waiter) -> None:
        """R24, R25: a wait's time is up: a plain wait goes on; a wait for an event or an action fails (R12)."""
        if w.state is not _WAITING:
            return
        w.entry = None
        if w.name is None and w.action is None:
            self._end_wait(w, "time")
            return
        message = f"timed out after {w.seconds:g} s waiting for {w.what}"
        if w.action is not None:
            self._cancel_awaited(w)
            message += " (the action was cancelled)"
        self._end_wait(w, "timeout", PlanFailure(message))

    def _action_ended(self, w: Waiter, exc: BaseException | None) -> None:
        """R25: the awaited action ended (or raised); the intention that awaits it goes on (or fails)."""
        if w.state is not _WAITING:
            return  # its wait timed out or its goal was dropped meanwhile
        failure = None
        if exc is not None:
            failure = _ActionFailed(f"{w.what} raised {describe(exc)}", exc)
        self._end_wait(w, "ended" if exc is None else "failed", failure)

    def _end_wait(self, w: Waiter, reason: str, failure: BaseException | None = None) -> None:
        """``w`` is ready: it runs after this cycle's intentions (R24)."""
        self._forget_waiter(w)
        w.state = _READY
        w.reason = reason
        w.failure = failure
        ready = self._ready
        if ready is None:
            ready = self._ready = deque()
        ready.append(w)

    def _forget_waiter(self, w: Waiter) -> None:
        """``w`` waits no more: out of the waiting intentions, the event index, and the timer heap."""
        waiting = self._waiting
        if waiting is not None:
            waiting.pop(w.seq, None)
            if not waiting:
                self._waiting = None
        if w.entry is not None:
            w.entry[3] = None  # dead: _fire_timers passes over it, the heap's top is pruned
            w.entry = None
        if w.name is not None:
            entry = self._awaited_events.get(w.name)
            if entry is not None:
                if w.key is not None:
                    key = freeze_args(w.key)
                    waiters = entry.ground.get(key)
                    if waiters is not None:
                        waiters.remove(w)
                        if not waiters:
                            del entry.ground[key]
                else:
                    entry.open.remove(w)
                if not entry.ground and not entry.open:
                    del self._awaited_events[w.name]
                    if not self._awaited_events:
                        self._awaited_events = None

    def _resume_ready(self) -> None:
        """R24: the intentions whose wait ended run, in the order their waits ended, each to its end or next wait.

        Only on an empty IS (a cycle cut short by a stop or the watchdog
        leaves the ready ones for the next cycle).
        """
        ready = self._ready
        stack = self._is
        while ready and not stack and not self._halted and not self._stopping:
            w = ready.popleft()
            w.state = _OVER
            stack.extend(w.frames)
            if self._observers:
                self._emit(TraceKind.RESUME, waiting_for=w.what, reason=w.reason, plan=w.current.plan.plan,
                           bindings=dict(w.current.bindings))
            if w.failure is not None:  # R12 at the wait step: its goal fails, -g plans run
                exc = w.failure
                if isinstance(exc, _ActionFailed):
                    self._fail(w.current, w.step, str(exc), exc.error)
                else:
                    self._fail(w.current, w.step, str(exc))
            if stack and self._run_steps(256) and stack:
                self._run_intentions()
        if not ready and self._ready is ready:
            self._ready = None  # (None while nothing is ready)

    # ---------------------------------------------------------------- R11 and the end of a program, on waiting intentions

    def _cancel_awaited(self, w: Waiter) -> None:
        """R25: the awaited action's ``cancel()`` hook, when it has one; what it raises is reported."""
        action = w.action
        cancel = getattr(action, "cancel", None)
        if cancel is None:
            return
        try:
            cancel()
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # noqa: BLE001 - a hook must not take the engine down
            self._report(Severity.ERROR, f"cancel() of {w.what} raised {describe(exc)}",
                         code_span(getattr(type(action), "cancel", None)), exc=exc)

    def _drop_waiting(self, w: Waiter, reason: str) -> None:
        """``w`` is dropped, never to resume: its action is cancelled, its wait forgotten."""
        self._forget_waiter(w)
        w.state = _OVER
        if w.action is not None:
            self._cancel_awaited(w)
        if self._observers:
            self._emit(TraceKind.INTENTIONS_DROPPED, count=len(w.frames) + (w.current not in w.frames), reason=reason)

    def _drop_waiting_goal(self, name: str, args: tuple) -> bool:
        """R11 for a goal that a waiting intention achieves (the one that waited last); True when one did.

        Its plans from the goal's up are dropped (its wait ends, its action is
        cancelled), the first applicable ``-goal`` plan is pushed on what is
        left, and it is ready: it runs after this cycle's intentions.
        """
        goal = (name, args)
        for w in reversed(list(self._waiting.values())):
            frames = w.frames
            at = next((i for i in range(len(frames) - 1, -1, -1) if frames[i].goal == goal), None)
            if at is None and w.current.goal == goal and not any(f is w.current for f in frames):
                at = len(frames)  # the waiting plan itself achieves it (R07 popped it before its last step)
            if at is None:
                continue
            self._drop_waiting(w, f"-{ir.Atom(name, args)}")
            rest = frames[:at]
            handler = self._select(ir.TriggerKind.FAIL, name, args)
            if handler is not None:
                rest.append(handler)
            if rest:
                w.frames = rest
                w.failure = None
                w.reason = "dropped"
                w.state = _READY
                ready = self._ready
                if ready is None:
                    ready = self._ready = deque()
                ready.append(w)
            return True
        return False

    # ---------------------------------------------------------------- inspection

    def waiting(self) -> list[WaitingIntention]:
        """The intentions that wait, in the order they began (R24)."""
        return [WaitingIntention(w) for w in self._waiting.values()] if self._waiting is not None else []


class _ActionFailed(PlanFailure):
    """An awaited action raised: the awaiting intention fails with the action's error (R25)."""

    def __init__(self, message: str, error: BaseException) -> None:
        super().__init__(message)
        self.error = error
