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

from ..core.ir import BeliefKind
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

__all__ = ["Watch", "Pacer", "MAX_LOG"]

#: How many messages and diagnostics an agent's log keeps (the newest).
MAX_LOG = 2000

_ADDED, _REPLACED, _REMOVED = TraceKind.BELIEF_ADDED, TraceKind.BELIEF_REPLACED, TraceKind.BELIEF_REMOVED
_EVENT, _PLAN, _NO_PLAN = TraceKind.EVENT, TraceKind.PLAN, TraceKind.NO_PLAN
_SINGLETON = BeliefKind.SINGLETON


class Watch:
    """One engine watched: its timeline, log and latest timers/sensors/actions, kept from its trace.

    Args:
        engine: the engine (its KB is copied once, now, as the timeline's base).
        lock: the inspector's lock, held while a frame is handed over and while readers copy.
        limit: frames kept (None: all, for a recording).
        on_frame: called on the engine's thread, under no lock, after a frame is closed in whose
            cycle a breakpoint's plan was selected, with ``(watch, frame, plan id)``.
        seq: the inspector's change counter, a one-item list, bumped under ``lock`` with each frame.
    """

    def __init__(self, engine: Any, lock: threading.Lock, limit: int | None,
                 on_frame: Callable[["Watch", Frame, int], None], seq: list[int]):
        self.engine = engine
        self.name = engine.name
        self.lock = lock
        self.seq = seq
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
        self._last_reading: dict[str, TraceEvent] = {}
        self._told: dict[tuple, str] = {}  # (name, args) -> sender: a tell's belief, until it is added (R23)
        self._handlers = {_ADDED: self._belief_changed, _REPLACED: self._belief_changed, _REMOVED: self._belief_removed,
                          _EVENT: self._event_taken, _PLAN: self._chosen, _NO_PLAN: self._chosen,
                          TraceKind.SENSOR: self._reading, TraceKind.SEND: self._message,
                          TraceKind.RECEIVE: self._message, TraceKind.FAILURE: self._diagnostic,
                          TraceKind.WARNING: self._diagnostic}
        get = self._handlers.get

        def observe(ev: TraceEvent) -> None:  # what the engine calls: a closure is the cheapest call (every event)
            handler = get(ev.kind)
            if handler is not None:
                handler(ev)

        self._observe = observe
        self._latest_at = 0.0  # when timers, sensors and actions were last copied (monotonic)
        self._reset()
        self._original: Any = None
        self.pace: Callable[[], bool] | None = None  # set by the inspector while a paced run runs (Pacer)
        self._close(time_of=engine.clock.now())  # frame of the cycle the engine is at: what a paused start shows

    # ------------------------------------------------------------ attaching

    def attach(self) -> None:
        """Observe the engine and wrap its cycle."""
        engine = self.engine
        engine.add_observer(self._observe)
        self._original = type(engine)._cycle.__get__(engine)
        engine._cycle = self._cycle  # an instance attribute: this engine only (see the module's docstring)

    def detach(self) -> None:
        """Stop observing; the engine's own cycle is its class's again (a second call changes nothing)."""
        engine = self.engine
        if self._observe in engine._observers:
            engine.remove_observer(self._observe)
        if engine.__dict__.get("_cycle") == self._cycle:
            del engine.__dict__["_cycle"]

    def _cycle(self) -> None:
        pace = self.pace
        if pace is not None and not pace():
            return  # a pause came during the paced wait: this cycle is left for later (see Pacer)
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
        handler = self._handlers.get(ev.kind)  # one probe: most events of a cycle are a sensor's reading
        if handler is not None:
            handler(ev)

    def _belief_changed(self, ev: TraceEvent) -> None:
        fact = ev.data["fact"]
        name, args, kind = fact.name, fact.args, fact.kind
        told = self._told.pop((name, args), None) if self._told else None
        key = name if kind is _SINGLETON else belief_key(name, args, kind)
        delta = self._delta
        if self._removed and delta.get(key, 0) is None:  # removed, then back within the cycle
            self._removed = [e for e in self._removed if belief_key(e[0], e[1], _kind(e)) != key]
        delta[key] = (name, args, kind._value_, told)
        changed = self._changed
        if key not in changed:
            changed[key] = "added" if ev.kind is _ADDED else "replaced"
        elif ev.kind is _ADDED:
            changed[key] = "added"

    def _belief_removed(self, ev: TraceEvent) -> None:
        fact = ev.data["fact"]
        key = belief_key(fact.name, fact.args, fact.kind)
        self._delta[key] = None
        self._changed.pop(key, None)
        self._removed.append(belief_entry(fact.name, fact.args, fact.kind))

    def _event_taken(self, ev: TraceEvent) -> None:
        self._event = ev.data.get("event")

    def _chosen(self, ev: TraceEvent) -> None:
        pid = self.plans.id_of(ev.data["plan"]) if ev.kind is _PLAN else None
        if self._event is not None:  # the choice for the event taken (a subgoal's has no EVENT before it)
            self._decision = explain(self.engine, self._event, self.plans, pid)
            self._event = None
        if pid is not None and pid in self.breakpoints:
            self._hit = pid

    def _reading(self, ev: TraceEvent) -> None:
        # Kept as it came, made text only when the sensors are shown (most readings never are).
        self._last_reading[ev.data.get("sensor")] = ev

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
        """Close the frame of the engine's current cycle (on the engine's thread) and hand it over.

        Only what the cycle touched is copied: an empty queue and stack cost
        nothing; timers, sensors and actions (shown as they are now, not per
        cycle) are copied at most 20 times a second here, and whenever the
        run stops (:meth:`refresh`).
        """
        engine = self.engine
        # (every key of _changed has a delta that is not None: _belief_removed takes it out of _changed)
        frame = Frame(engine.cycle, engine.clock.now() if time_of is None else time_of, engine.stage,
                      engine._halted, self._delta, self._changed, self._removed,
                      event_items(engine) if engine._eq else _NONE,
                      self._decision, intention_items(engine, self.plans) if (engine._is or engine._waiting) else _NONE)
        hit = self._hit
        # _reset(), written out: this runs every cycle
        self._delta = {}
        self._changed = {}
        if self._removed:
            self._removed = []
        self._decision = self._event = self._hit = None
        now = time.monotonic()
        latest = self._latest(engine) if now - self._latest_at >= 0.05 else None
        with self.lock:
            self.timeline.append(frame)
            self.seq[0] += 1
            if latest is not None:
                self.timers, self.sensors, self.actions = latest
                self._latest_at = now
        if hit is not None:
            self._on_frame(self, frame, hit)

    def _latest(self, engine: Any) -> tuple:
        last = {name: ", ".join(event_record(ev).get("changes") or []) for name, ev in self._last_reading.items()}
        return (timer_items(engine) if engine._timers else [],
                sensor_items(engine, last) if (engine._sensors or engine._async_sensors) else [],
                action_items(engine) if engine._waiting else [])

    def refresh(self) -> None:
        """Copy timers, sensors and actions now (the run stopped: on the thread that ran it)."""
        latest = self._latest(self.engine)
        with self.lock:
            self.timers, self.sensors, self.actions = latest
            self.seq[0] += 1


_NONE: list = []  # a frame's empty queue or stack: one shared list, never changed (readers copy)


def _kind(entry: tuple) -> Any:
    return BeliefKind(entry[2])


class Pacer:
    """Called before each cycle (a System: each round), holds virtual time to ``speed`` virtual seconds per wall second.

    Each run (a start, a resume) begins from the virtual time of the last
    cycle that ran; then each call sleeps, in wall time, until the wall clock
    has caught up with the virtual time the engine is at. ``speed`` 1.0 is
    real time, as the REPL's :class:`~profeta_lang.repl.clock.PacedClock`
    runs a background ``run``. A virtual clock jumps over an idle wait, so the
    sleep comes after the jump, before the cycle that the jump led to: when
    ``cancel`` (a pause) cuts it short, the call returns False and that cycle
    is not run (the page still shows the cycle before, at its time).
    """

    def __init__(self, clock: Any, speed: float, cancel: threading.Event):
        self.clock = clock
        self.speed = speed
        self.cancel = cancel
        self.origin: tuple[float, float] | None = None  # (virtual, wall) when this run began
        self.last: float | None = None  # the virtual time of the last cycle let through

    def restart(self) -> None:
        """A new run: it starts counting from the last cycle's virtual time, now."""
        self.origin = None

    def __call__(self) -> bool:
        now = self.clock.now()
        if self.origin is None:
            self.origin = (self.last if self.last is not None else now, time.monotonic())
        delay = self.origin[1] + (now - self.origin[0]) / self.speed - time.monotonic()
        if delay > 0 and self.cancel.wait(delay):
            return False
        self.last = now
        return True
