"""The outcome of an agent's ``ask`` (R35): answered, refused, timed out, or nobody there.

An ``ask`` to one agent (``send("P", "ask", ...)``) ends in one of four ways,
and the asker's program can react to each failure through the built-in
reactor ``ask_failed(To, Name, Reason)``:

* answered: the receiver's runtime answers with a ``tell`` or an ``untell``
  (R23); nothing more;
* ``"refused"``: the receiver does not accept the ask and its runtime answers
  with a ``refuse`` (a message no plan sends);
* ``"timeout"``: neither came within the engine's ``ask_timeout`` seconds on
  its clock (``option ask_timeout``; ``DEFAULT_ASK_TIMEOUT``; None or 0: no limit);
* ``"unreachable"``: the transport knew no agent of that name when the ask
  went out, or that agent left before it answered.

A broadcast ask keeps R23 alone: answers as they come, no timeout (how many
peers would answer is not known), refusals taken as no answer.

The timeout is an entry of the engine's timer heap (R17), so a virtual clock
moves straight to it, and a replay, which sends the ask again, makes it again.
"""

from __future__ import annotations

import heapq
from typing import Any

from ..core import ir
from ..core.ir import BeliefKind
from ..core.messages import Message
from ..core.trace import TraceKind
from .queues import Q_ADD, Q_REACTOR

__all__ = ["DEFAULT_ASK_TIMEOUT", "PendingAsk", "expect_answer", "take_answer", "refused", "timed_out", "peer_left"]

#: Seconds, on the asker's clock, an ask to one agent waits for its answer when nothing says otherwise.
DEFAULT_ASK_TIMEOUT = 10.0

_REACTOR = BeliefKind.REACTOR


class PendingAsk:
    """An ask of this agent waiting for its answer: to whom, what, and its timeout's timer entry (or None)."""

    __slots__ = ("receiver", "name", "arity", "entry")

    def __init__(self, receiver: str | None, name: str, arity: int) -> None:
        self.receiver = receiver
        self.name = name
        self.arity = arity
        self.entry: list | None = None

    def cancel(self, engine: Any) -> None:
        """Its timeout will not fire: the entry leaves the heap.

        Taken out, not left dead in it as an ended wait's limit is (R24): a
        system reads its agents' soonest timer to move a virtual clock, and
        would move it to a timeout that no longer counts.
        """
        entry, self.entry = self.entry, None
        if entry is not None:
            timers = engine._timers
            try:
                timers.remove(entry)
            except ValueError:  # (fired meanwhile)
                return
            heapq.heapify(timers)


def expect_answer(engine: Any, msg: Message, delivered: bool) -> None:
    """After ``engine`` sent the ask ``msg``: wait for its answer, or raise ``ask_failed`` when nobody took it."""
    pending = PendingAsk(msg.receiver, msg.name, len(msg.args))
    if msg.receiver is not None and not delivered:
        _failed(engine, pending, "unreachable", None)
        return
    engine._asked[msg.id] = pending  # (the caller made the engine's own table)
    seconds = engine.ask_timeout
    if msg.receiver is not None and seconds:
        clock = engine.clock
        engine._timer_seq += 1
        # A timer entry whose name is None calls back with its fourth item (timers.py): this PendingAsk.
        pending.entry = [clock.plus(clock.now(), float(seconds)), engine._timer_seq, None, pending, None]
        heapq.heappush(engine._own_list("_timers"), pending.entry)
        engine._wake.set()


def take_answer(engine: Any, msg: Message) -> bool:
    """True when ``msg`` (a tell or untell) answers one of ``engine``'s asks: the ask ends (R23, R35)."""
    asked = engine._asked
    pending = asked.get(msg.reply_to)
    if pending is None or pending.name != msg.name or pending.arity != len(msg.args):
        return False
    del asked[msg.reply_to]
    pending.cancel(engine)
    return True


def refused(engine: Any, msg: Message) -> None:
    """A ``refuse`` came: the ask it answers fails with ``"refused"`` (a stray or a broadcast's one is only traced)."""
    pending = engine._asked.get(msg.reply_to)
    mine = pending is not None and pending.receiver is not None and pending.receiver == msg.sender
    if engine._observers:
        engine._emit(TraceKind.RECEIVE, message=msg, accepted=mine)
    if mine:
        del engine._asked[msg.reply_to]
        pending.cancel(engine)
        _failed(engine, pending, "refused", msg.sender)


def timed_out(engine: Any, pending: PendingAsk) -> None:
    """The timeout of an ask came before its answer (called by the timers, R17)."""
    pending.entry = None
    for key, other in engine._asked.items():
        if other is pending:
            del engine._asked[key]
            break
    else:
        return
    if engine._observers:
        engine._emit(TraceKind.INPUT, op="add", atom=_atom(pending, "timeout"), belief_kind=_REACTOR, source="timer")
    _failed(engine, pending, "timeout", None)


def peer_left(engine: Any, peer: str) -> None:
    """``peer`` left: each ask to it still waiting fails with ``"unreachable"``."""
    gone = [key for key, p in engine._asked.items() if p.receiver == peer]
    for key in gone:
        pending = engine._asked.pop(key)
        pending.cancel(engine)
        _failed(engine, pending, "unreachable", None)


def _atom(pending: PendingAsk, reason: str) -> ir.Atom:
    return ir.Atom("ask_failed", (pending.receiver, pending.name, reason))


def _failed(engine: Any, pending: PendingAsk, reason: str, sender: str | None) -> None:
    """Raise the reactor ``ask_failed(To, Name, Reason)``; ``sender``: the refusing peer, for ``source(...)``.

    One event for each failure, as for a signal (R23): two asks of the same
    that fail together are two events, not one reactor already waiting.
    """
    args = (pending.receiver, pending.name, reason)
    item = (Q_ADD, "ask_failed", args, Q_REACTOR, sender)
    eq = engine._eq
    engine._assert("ask_failed", args, _REACTOR, item)
    if not eq or eq[-1] is not item:
        engine._queue_again(item)
