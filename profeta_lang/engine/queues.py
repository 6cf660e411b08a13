"""What the engine's queues hold: events as plain tuples with their signs, the public Event view, and Intention.

EQ and the input queue hold an event as a plain tuple ``(sign, name, args,
belief kind's value or None, sender or None)`` made of strings and ground
values, which the cyclic GC stops tracking after a pass or two (an object
per event would be looked at by every collection while it waits: W3 queues
100,000 of them). The signs are the TriggerKind values (:data:`Q_ADD`,
:data:`Q_DEL`, :data:`Q_ACHIEVE`), compared by identity; the input queue
also holds an AsyncSensor's reading (:data:`Q_SENSE`), a sensor thread's
failure or recovery (:data:`Q_FAULT`) and a peer's message (:data:`Q_MSG`).
The sender is the peer whose message raised the event (R23); every event
has the fifth item, so that taking one is one unpacking, not a test first.
:class:`Event` is the public view of one; :class:`Intention` is an entry of IS.
Every part of the engine reads these from here, so that none imports another for them.
"""

from __future__ import annotations

from typing import Any

from ..core import ir
from ..core.ir import BeliefKind, TriggerKind
from ..core.terms import freeze_args

__all__ = ["Q_ADD", "Q_DEL", "Q_ACHIEVE", "Q_REACTOR", "Q_SENSE", "Q_FAULT", "Q_MSG", "Q_WAKE", "Q_NOTE", "Q_HELD", "KIND_OF",
           "BELIEF_KIND_OF",
           "Event", "Intention", "event_view"]

Q_ADD, Q_DEL, Q_ACHIEVE = TriggerKind.ADD._value_, TriggerKind.DEL._value_, TriggerKind.ACHIEVE._value_
#: A reactor's belief kind, as a queued +b holds it.
Q_REACTOR = BeliefKind.REACTOR._value_
#: An AsyncSensor's reading in the input queue: ``(Q_SENSE, sensor, result)`` (engine.workers).
Q_SENSE = "sense"
#: An AsyncSensor thread's failure (or, with None, its recovery): ``(Q_FAULT, sensor, exc)`` (R22).
Q_FAULT = "fault"
#: A message from a peer: ``(Q_MSG, message)`` (engine.messages, R23).
Q_MSG = "message"
#: An awaited AsyncAction ended: ``(Q_WAKE, waiter, exception or None)`` (engine.waits, R25).
Q_WAKE = "wake"
#: A warning from another thread (a transport's, about traffic it dropped): ``(Q_NOTE, text)``, said by the engine.
Q_NOTE = "note"
#: The marker of messages held back while EQ is full (engine.backlog, R38): ``(Q_HELD, ...)``, never recorded.
Q_HELD = "held"
#: A sign -> its TriggerKind; a belief kind's value -> its BeliefKind.
KIND_OF = {k._value_: k for k in TriggerKind}
BELIEF_KIND_OF = {k._value_: k for k in BeliefKind}


class Event:
    """An event in EQ: ``+b``, ``-b`` or a goal to achieve, with the values as raised (R04).

    This is the view given to observers and inspectors (``Engine.events()``);
    the engine queues events as plain tuples (see the module's docstring).
    """

    __slots__ = ("kind", "name", "args", "belief_kind")

    def __init__(self, kind: TriggerKind, name: str, args: tuple, belief_kind: ir.BeliefKind | None = None):
        self.kind = kind
        self.name = name
        self.args = args
        self.belief_kind = belief_kind

    def key(self) -> tuple:
        """The identity of the belief this event is about."""
        return (self.name, freeze_args(self.args))

    def __str__(self) -> str:
        prefix = {TriggerKind.ADD: "+", TriggerKind.DEL: "-", TriggerKind.ACHIEVE: "", TriggerKind.FAIL: "-"}
        return prefix[self.kind] + str(ir.Atom(self.name, self.args))

    def __repr__(self) -> str:
        return f"Event({self})"


class Intention:
    """An entry of IS: a chosen plan, its bindings, where it is, and why it runs.

    ``plan`` is the :class:`~profeta_lang.engine.plans.CompiledPlan` chosen
    (not imported here: the plans import the code generator, which makes
    intentions; this module stays below both). ``goal`` is ``(name, args)`` for a goal plan (the goal it achieves, R11,
    R12) and None otherwise; ``trigger`` is the event that chose it, for R09
    (as the engine queued it: a ``(sign, name, args, belief kind)`` tuple).
    """

    __slots__ = ("plan", "bindings", "pc", "trigger", "goal")

    def __init__(self, plan: Any, bindings: dict, trigger: tuple | None, goal: tuple | None):
        self.plan = plan
        self.bindings = bindings
        self.pc = 0
        self.trigger = trigger
        self.goal = goal

    def remaining(self) -> tuple:
        """The IR steps still to run."""
        return self.plan.plan.body[self.pc :]

    def __repr__(self) -> str:
        return f"Intention({self.plan.plan.trigger}, pc={self.pc})"


def event_view(item: tuple) -> Event:
    """The public :class:`Event` for a queued event tuple."""
    return Event(KIND_OF[item[0]], item[1], item[2], BELIEF_KIND_OF.get(item[3]))

