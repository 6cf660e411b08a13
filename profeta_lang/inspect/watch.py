"""The trace observer that turns one engine's cycles into :class:`~profeta_lang.inspect.timeline.Frame` s.

A :class:`Watch` is added to an engine with ``Engine.add_observer`` and, for
the length of the inspection, wraps the engine's ``_cycle`` (an attribute of
the instance, so the class and every other engine are untouched: an engine
with no inspector pays nothing). During a cycle it gathers, from the trace
events, what the cycle changed in the KB (BELIEF_ADDED / REPLACED / REMOVED:
the KB itself is never copied), the decision (EVENT, then PLAN or NO_PLAN),
messages, diagnostics and sensor readings; when the cycle returns it closes
the frame: the queue, the intentions, the stage and the time, read on the
engine's thread, handed to the timeline under the inspector's lock.

Closing at the cycle's end, not at the next CYCLE event, means a frame is
never left open while the engine idles (a real-time agent waiting for
input). A step made while paused goes through the same wrapper.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from typing import Any, Callable

from ..core.trace import TraceEvent, TraceKind
from ..views.trace import event_record
from .state import (
    PlanIndex,
    action_items,
    belief_entry,
    belief_key,
    event_items,
    explain,
    intention_items,
    sensor_items,
    timer_items,
)
from .timeline import Frame, Timeline

__all__ = ["Watch", "MAX_LOG"]

#: How many messages and diagnostics an agent's log keeps (the newest).
MAX_LOG = 2000

_ADDED, _REPLACED, _REMOVED = TraceKind.BELIEF_ADDED, TraceKind.BELIEF_REPLACED, TraceKind.BELIEF_REMOVED
_EVENT, _PLAN, _NO_PLAN = TraceKind.EVENT, TraceKind.PLAN, TraceKind.NO_PLAN


class Watch:
    """One engine watched: its timeline, log and latest timers/sensors/actions, kept from its trace.

    Args:
        engine: the engine (its KB is copied once, now, as the timeline's base).
        lock: the inspector's lock, held while a frame is handed over and while readers copy.
        limit: frames kept (None: all, for a recording).
        on_frame: called on the engine's thread, under no lock, after each frame is closed,
            with ``(watch, frame, plan or None)``: the plan id when a breakpoint's plan was selected.
    """

    def __init__(self, engine: Any, lock: threading.Lock, limit: int | None,
                 on_frame: Callable[["Watch", Frame, int | None], None]):
        self.engine = engine
        self.name = engine.name
        self.lock = lock
        self.plans = PlanIndex(engine)
        base = {belief_key(f.name, f.args, f.kind): belief_entry(f.name, f.args, f.kind) for f in engine.kb}
        self.timeline = Timeline(limit, base)
        self.messages: deque[dict] = deque(maxlen=MAX_LOG)
        self.diagnostics: deque[dict] = deque(maxlen=MAX_LOG)
        self.timers: list[dict] = []
        self.sensors: list[dict] = []
        self.actions: list[dict] = []
        self.breakpoints: set[int] = set()
        self._on_frame = on_frame
        self._last_reading: dict[str, str] = {}
        self._told: dict[tuple, str] = {}  # (name, args) -> sender: a tell's belief, until it is added (R23)
        self._reset()
        self._original: Any = None
        self.pace: Callable[[], None] | None = None  # set by the inspector while a paced run runs
        self._close(time_of=engine.clock.now())  # frame of the cycle the engine is at: what a paused start shows

    # ------------------------------------------------------------ attaching

    def attach(self) -> None:
        """Observe the engine and wrap its cycle."""
        engine = self.engine
        engine.add_observer(self)
        self._original = type(engine)._cycle.__get__(engine)
        engine._cycle = self._cycle  # an instance attribute: this engine only (see the module's docstring)

    def detach(self) -> None:
        """Stop observing; the engine's own cycle is its class's again."""
        engine = self.engine
        engine.remove_observer(self)
        if engine.__dict__.get("_cycle") == self._cycle:
            del engine.__dict__["_cycle"]

    def _cycle(self) -> None:
        pace = self.pace
        if pace is not None:
            pace()
        try:
            self._original()
        finally:
            self._close()

    # ------------------------------------------------------------ the trace

    def _reset(self) -> None:
        self._delta: dict = {}
        self._changed: dict = {}
        self._removed: list = []
        self._decision: dict | None = None
        self._event: Any = None
        self._hit: int | None = None

    def __call__(self, ev: TraceEvent) -> None:
        k = ev.kind
        d = ev.data
        if k is _ADDED or k is _REPLACED:
            fact = d["fact"]
            told = self._told.pop((fact.name, fact.args), None) if self._told else None
            key = belief_key(fact.name, fact.args, fact.kind)
            if key in self._delta and self._delta[key] is None:
                self._removed = [e for e in self._removed if belief_key(e[0], e[1], _kind(e)) != key]
            self._delta[key] = belief_entry(fact.name, fact.args, fact.kind, told)
            if self._changed.get(key) != "added":
                self._changed[key] = "added" if k is _ADDED else "replaced"
        elif k is _REMOVED:
            fact = d["fact"]
            key = belief_key(fact.name, fact.args, fact.kind)
            self._delta[key] = None
            self._changed.pop(key, None)
            self._removed.append(belief_entry(fact.name, fact.args, fact.kind))
        elif k is _EVENT:
            self._event = d.get("event")
        elif k is _PLAN or k is _NO_PLAN:
            pid = self.plans.id_of(d["plan"]) if k is _PLAN else None
            if self._event is not None:  # the choice for the event taken (a subgoal's has no EVENT before it)
                self._decision = explain(self.engine, self._event, self.plans, pid)
                self._event = None
            if pid is not None and pid in self.breakpoints:
                self._hit = pid
        elif k is TraceKind.SEND or k is TraceKind.RECEIVE:
            self._message(ev)
        elif k is TraceKind.FAILURE or k is TraceKind.WARNING:
            self._diagnostic(ev)
        elif k is TraceKind.SENSOR:
            self._last_reading[str(d.get("sensor"))] = ", ".join(event_record(ev).get("changes") or [])

    def _message(self, ev: TraceEvent) -> None:
        msg = ev.data["message"]
        incoming = ev.kind is TraceKind.RECEIVE
        accepted = bool(ev.data.get("accepted", True)) if incoming else bool(ev.data.get("delivered", True))
        if incoming and accepted and msg.performative == "tell":
            if len(self._told) > 1000:  # tells whose belief was present already never reach BELIEF_ADDED
                self._told.clear()
            self._told[(msg.name, tuple(msg.args))] = msg.sender
        from ..core import ir

        self.messages.append({"dir": "in" if incoming else "out", "cycle": ev.cycle,
                              "peer": msg.sender if incoming else msg.receiver, "performative": msg.performative,
                              "content": str(ir.Atom(msg.name, tuple(msg.args))), "accepted": accepted})

    def _diagnostic(self, ev: TraceEvent) -> None:
        diag = ev.data.get("diagnostic")
        span = getattr(diag, "span", None)
        plan = ev.data.get("plan")
        pid = None
        if plan is not None:
            pid = self.plans.id_of(getattr(plan, "plan", plan))
        elif span is not None:  # the plan whose source the report points into, when one does
            for c in self.plans.by_id.values():
                ps = c.plan.span
                if ps is not None and ps.file == span.file and ps.line == span.line:
                    pid = c.order
                    break
        severity = getattr(getattr(diag, "severity", None), "value", "error")
        self.diagnostics.append({"cycle": ev.cycle, "severity": severity,
                                 "message": getattr(diag, "message", str(diag)),
                                 "file": span.file if span else None, "line": span.line if span else None,
                                 "col": span.column if span else None, "plan": pid})

    # ------------------------------------------------------------ frames

    def _close(self, time_of: float | None = None) -> None:
        """Close the frame of the engine's current cycle (on the engine's thread) and hand it over."""
        engine = self.engine
        frame = Frame(engine.cycle, engine.clock.now() if time_of is None else time_of, engine.stage,
                      engine._halted, self._delta,
                      {k: v for k, v in self._changed.items() if self._delta.get(k) is not None},
                      self._removed, event_items(engine), self._decision, intention_items(engine, self.plans))
        timers = timer_items(engine) if engine._timers else []
        sensors = sensor_items(engine, self._last_reading) if (engine._sensors or engine._async_sensors) else []
        actions = action_items(engine) if engine._waiting else []
        hit = self._hit
        self._reset()
        with self.lock:
            self.timeline.append(frame)
            self.timers, self.sensors, self.actions = timers, sensors, actions
        self._on_frame(self, frame, hit)


def _kind(entry: tuple) -> Any:
    from ..core.ir import BeliefKind

    return BeliefKind(entry[2])


def pacer(clock: Any, speed: float, cancel: threading.Event) -> Callable[[], None]:
    """A function that, called before each cycle, holds virtual time to ``speed`` virtual seconds per wall second.

    The first call sets the origin; each later one sleeps (in wall time, cut
    short by ``cancel``) until the wall clock has caught up with the virtual
    time the engine is at. ``speed`` 1.0 is real time, as the REPL's
    :class:`~profeta_lang.repl.clock.PacedClock` runs a background ``run``.
    """
    origin: list[float] = []

    def pace() -> None:
        now = clock.now()
        if not origin:
            origin.extend((now, time.monotonic()))
            return
        delay = origin[1] + (now - origin[0]) / speed - time.monotonic()
        if delay > 0:
            cancel.wait(delay)

    return pace
