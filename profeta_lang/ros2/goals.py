"""Which ROS 2 action goals belong to which intentions, and cancelling them when those are dropped.

A plan that sends a goal (``navigate(T)``) goes on at once, so by the end of
the cycle its intention has ended (R01, R07); the goal still runs for the
purpose that intention served. That purpose is what the tracker records as
the goal's *owners*, at the moment the goal is sent:

* the trigger of the plan that sent it, with its bindings: ``("goal",
  name, args)`` for a goal plan, ``("belief", name, args)`` for ``+b``;
* every goal and belief trigger of the intentions below it on IS (its
  callers).

The goal is cancelled when an owner goes away: a ``-g`` step drops that
goal (R11), that goal fails (R12), the belief is retracted (R09's
``-b``; a reactor's silent removal does not count), or the program stops.
The tracker learns this from the engine's trace events (it observes the
engine only while goals are active), so the engine needs no hook for it.
"""

from __future__ import annotations

import threading
from typing import Any, Callable

from ..core.ir import Atom, DropGoal, TriggerKind
from ..core.terms import Var
from ..core.trace import TraceEvent, TraceKind

__all__ = ["GoalRecord", "GoalTracker", "instantiate"]


def instantiate(atom: Atom, bindings: dict) -> tuple | None:
    """The ground arguments of ``atom`` under ``bindings``; None if one is unbound or ``_``."""
    out = []
    for arg in atom.args:
        if type(arg) is Var:
            if arg.name == "_" or arg.name not in bindings:
                return None
            out.append(bindings[arg.name])
        else:
            out.append(arg)
    return tuple(out)


class GoalRecord:
    """One goal sent to an action server: whose it is, its handle once accepted, its fate."""

    def __init__(self, name: str, args: tuple, owners: frozenset):
        self.name = name
        self.args = args
        self.owners = owners
        self.handle: Any = None
        self.cancel_wanted: str | None = None  # why, once cancelling was asked for
        self.cancel_future: Any = None
        self.done = False
        self.lock = threading.Lock()

    def request_cancel(self, why: str) -> None:
        """Ask the server to cancel (now if accepted, else as soon as it is)."""
        with self.lock:
            if self.done or self.cancel_wanted is not None:
                return
            self.cancel_wanted = why
            handle = self.handle
        if handle is not None:
            self.cancel_future = handle.cancel_goal_async()

    def accepted(self, handle: Any) -> None:
        """The server accepted the goal; a cancel asked for meanwhile is sent now."""
        with self.lock:
            self.handle = handle
            wanted = self.cancel_wanted is not None and not self.done
        if wanted:
            self.cancel_future = handle.cancel_goal_async()


class GoalTracker:
    """The active goals of one engine, and the trace observer that cancels them."""

    def __init__(self, engine: Any, on_cancel: Callable[[GoalRecord, str], None] | None = None):
        self.engine = engine
        self.active: list[GoalRecord] = []
        self._lock = threading.Lock()
        self._last_step: tuple | None = None  # (ir.Plan, bindings) of the step running now
        self._observing = False
        self.on_cancel = on_cancel

    # ------------------------------------------------------------ recording

    def owners_now(self) -> frozenset:
        """The owners of a goal sent by the action step running now (engine thread)."""
        owners = set()
        if self._last_step is not None:
            plan, bindings = self._last_step
            owner = _trigger_owner(plan.trigger.kind, plan.trigger.atom, bindings)
            if owner is not None:
                owners.add(owner)
        for intention in self.engine.intentions():
            if intention.goal is not None:
                owners.add(("goal", intention.goal[0], tuple(intention.goal[1])))
            trig = intention.trigger
            if trig is not None and trig[0] == TriggerKind.ADD.value:
                owners.add(("belief", trig[1], tuple(trig[2])))
        return frozenset(owners)

    def add(self, record: GoalRecord) -> None:
        with self._lock:
            self.active.append(record)

    def finished(self, record: GoalRecord) -> None:
        with record.lock:
            record.done = True
        with self._lock:
            if record in self.active:
                self.active.remove(record)

    # ------------------------------------------------------------ observing

    def observe(self) -> None:
        """Start watching the engine's trace (while ROS actions are declared)."""
        if not self._observing:
            self._observing = True
            self.engine.add_observer(self)

    def unobserve(self) -> None:
        if self._observing:
            self._observing = False
            try:
                self.engine.remove_observer(self)
            except ValueError:
                pass

    def __call__(self, event: TraceEvent) -> None:
        kind = event.kind
        if kind is TraceKind.STEP:
            data = event.data
            self._last_step = (data["plan"], data["bindings"])
            step = data["step"]
            if type(step) is DropGoal and self.active:
                args = instantiate(step.atom, data["bindings"])
                if args is not None:
                    self._cancel_owned(("goal", step.atom.name, args), f"-{Atom(step.atom.name, args)} dropped it")
        elif not self.active:
            return
        elif kind is TraceKind.FAILURE:
            goal = event.data.get("goal")
            if goal is not None:
                self._cancel_owned(("goal", goal[0], tuple(goal[1])), f"goal {Atom(goal[0], tuple(goal[1]))} failed")
        elif kind is TraceKind.BELIEF_REMOVED and not event.data.get("silent"):
            fact = event.data["fact"]
            self._cancel_owned(("belief", fact.name, tuple(fact.args)), f"{Atom(fact.name, tuple(fact.args))} was retracted")

    def _cancel_owned(self, owner: tuple, why: str) -> None:
        with self._lock:
            hit = [r for r in self.active if owner in r.owners]
        for record in hit:
            record.request_cancel(why)
            if self.on_cancel is not None:
                self.on_cancel(record, why)

    def cancel_all(self, why: str) -> list[GoalRecord]:
        """Cancel every active goal (the program stops); the records, to wait for their answers."""
        with self._lock:
            records = list(self.active)
        for record in records:
            record.request_cancel(why)
        return records


def _trigger_owner(kind: TriggerKind, atom: Atom, bindings: dict) -> tuple | None:
    if kind is TriggerKind.ACHIEVE:
        tag = "goal"
    elif kind is TriggerKind.ADD:
        tag = "belief"
    else:
        return None
    args = instantiate(atom, bindings)
    return None if args is None else (tag, atom.name, args)
