"""An engine's messages to and from its peers (R23), mixed into :class:`~profeta_lang.engine.Engine`.

Sending is a step of a plan (the built-ins ``send`` and ``broadcast``).
Receiving is external input (R15): a transport hands a message to
:meth:`Messaging.receive` from any thread, and the message takes effect at
the start of the next cycle, in arrival order, if the program accepts it:

* ``tell b`` asserts ``b``, ``untell b`` retracts it (every match, for an
  answer to an ``ask`` whose arguments were left open);
* ``achieve g`` queues the goal ``g``; ``signal r`` asserts the reactor ``r``;
* ``ask b`` is answered by the runtime, from the KB, without running a plan.

The event a message raises carries its sender: while plans are chosen for
it, the belief ``source(Sender)`` holds, so ``+b / source("S") >> [...]``
binds ``S`` (and can reply to it).
"""

from __future__ import annotations

from typing import Any

from ..core import ir
from ..core.errors import Severity
from ..core.ir import BeliefKind
from ..core.messages import ANY, PERFORMATIVES, Acceptance, Message, MessageError, Transport, encode_value
from ..core.terms import ANON, freeze_args
from ..core.trace import TraceKind
from .asks import expect_answer, peer_left, refused, take_answer
from .queues import Q_ACHIEVE, Q_ADD, Q_MSG, Q_REACTOR
from .rules import queried

__all__ = ["Messaging"]

#: Argument types a message holds as they are (the others are checked by encoding them).
_PLAIN = frozenset((str, int, bool, type(None)))
_PERFORMATIVES = frozenset(PERFORMATIVES)
_new_message = tuple.__new__

_REACTOR = BeliefKind.REACTOR

# What an engine holds until it accepts, receives from or asks a peer: shared and
# never changed (most agents of a big system never message), so each writer below
# makes the engine's own first. Readers may read them, and pop() from the empty dict.
NOTHING_ACCEPTED = Acceptance()
NO_ENTRIES: dict = {}


class Messaging:
    """R23 for :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    # ------------------------------------------------------------ set-up

    def connect(self, transport: Transport) -> None:
        """Join ``transport`` (a :class:`~profeta_lang.agents.bus.LocalBus`, a Zenoh transport...)."""
        if self._transport is not None and self._transport is not transport:
            self._transport.detach(self)
        self._transport = transport
        transport.attach(self)
        if self._started:
            self._presence()

    def _presence(self) -> None:
        """Ask the transport for presence news (at start: the plans are known by then)."""
        ask = getattr(self._transport, "presence_for", None)
        if ask is not None:
            ask(self)

    def disconnect(self) -> None:
        """Leave the transport: peers see ``-peer(name)``. Done by :meth:`shutdown`."""
        transport, self._transport = self._transport, None
        if transport is not None:
            transport.detach(self)

    def accept(self, performative: str, name: str, arity: int, senders: Any = None) -> None:
        """Accept ``performative name/arity`` from ``senders`` (None: any peer); nothing else is taken (R23)."""
        self.acceptance.allow(performative, name, arity, senders)

    @property
    def acceptance(self) -> Acceptance:
        """What this agent takes from its peers (its own: the caller may change it)."""
        if self._acceptance is NOTHING_ACCEPTED:
            self._acceptance = Acceptance()
        return self._acceptance

    def wants_presence(self) -> bool:
        """True when a plan mentions ``peer(...)`` (as its trigger or in its context).

        The in-process bus tells only these agents of peers joining and
        leaving: in a system of a thousand agents, the million presence
        messages no plan reads would cost more than the work itself.
        """
        for plan in self._library.plans:
            if plan.trigger.atom.name == "peer":
                return True
            if any(atom.name == "peer" for atom in queried(plan.context)):
                return True
        return any(atom.name == "peer" for rule in self.kb.rules() for atom in queried(rule.body))

    def peers(self) -> list[str]:
        """The agents this one can reach now."""
        return self._transport.peers(self) if self._transport is not None else []

    # ------------------------------------------------------------ receiving

    def receive(self, msg: Message) -> None:
        """Take a message from a peer (thread-safe, R15): applied at the start of the next cycle.

        The engine's ``_queue_input`` but for one thing: a message is never
        noted as an action's input. On the in-process bus it arrives while the
        sender's ``send`` action runs, on the sender's thread, yet it is the
        receiver's input from a peer, recorded and replayed as such (R23); the
        note also outlived the message, whose id a later input could reuse.
        """
        inbox = self._inbox
        limit = self.input_limit
        if limit is not None and len(inbox) + (0 if self._backlog is None else self._backlog.count) >= limit:
            self._wait_for_room()  # (the messages held back count too, R38)
        inbox.append((Q_MSG, msg, None, None))
        wake = self._wake
        if not wake.flag:  # as Engine._queue_input reads it
            wake.set()

    def _apply_message(self, msg: Message) -> None:
        """R23: a message from the input queue takes effect, or is dropped with a report.

        The event a message raises is queued with its sender as its fifth item,
        ``(sign, name, args, kind, sender)`` (None for other events), which ``_take_event`` reads to
        make ``source(Sender)`` hold (no table on the side: W9).
        """
        _, sender, _, perf, name, args, reply_to = msg  # one unpacking: a named tuple's fields cost a look-up each
        if perf == "join" or perf == "leave":  # presence, from the transport
            if self._observers:
                self._emit(TraceKind.RECEIVE, message=msg, accepted=True)
            if perf == "join":
                self._assert("peer", (sender,), BeliefKind.BELIEF)
            else:
                self._retract("peer", (sender,))
                if self._asked:
                    peer_left(self, sender)  # its asks will get no answer (R35)
            return
        if perf == "refuse":  # a peer does not accept this agent's ask (R35)
            refused(self, msg)
            return
        if reply_to is not None and self._asked and take_answer(self, msg):
            accepted = True  # the answer to this agent's own ask
        else:
            accepted = self._acceptance.accepts(msg)
        if self._observers:
            self._emit(TraceKind.RECEIVE, message=msg, accepted=accepted)
        if not accepted:
            self._dropped(msg)
            if perf == "ask":  # the asker's runtime ends its ask as refused (R35)
                self._transmit(Message(self._next_id(), self.name, sender, "refuse", name, args, msg.id))
        elif perf == "signal":  # one event for every signal, even while an earlier one waits
            item = (Q_ADD, name, args, Q_REACTOR, sender)
            eq = self._eq
            self._assert(name, args, _REACTOR, item)
            if not eq or eq[-1] is not item:  # the reactor was there already (its +r waits): queued all the same
                self._queue_again(item)
        elif perf == "tell":
            kind = self._kinds.get(name, BeliefKind.BELIEF)
            self._assert(name, args, kind, (Q_ADD, name, args, kind._value_, sender))
        elif perf == "achieve":
            self._eq.append((Q_ACHIEVE, name, args, None, sender))
        elif perf == "untell":
            pattern = tuple(ANON if a is ANY else a for a in args)
            facts = self.kb.query(ir.Atom(name, pattern)) if ANY in args else [ir.Atom(name, args)]
            eq = self._eq
            for fact in facts:
                queued = len(eq)
                if self._retract(name, fact.args) and len(eq) > queued:  # a -b queued (not a +b cancelled)
                    eq[-1] = eq[-1][:4] + (sender,)
        elif perf == "ask":
            self._answer(msg)

    def _dropped(self, msg: Message) -> None:
        """The warning for a message the program does not accept (R23)."""
        perf, name, sender, arity = msg.performative, msg.name, msg.sender, len(msg.args)
        self._report(Severity.WARNING, f"dropped a message from {sender}: {msg.describe()} "
                     f"(the program does not accept {perf} {name}/{arity}"
                     + ("" if (perf, name, arity) not in self._acceptance.rules else f" from {sender}") + ")", None,
                     hint=f"to take it, declare: accept {perf} {name}/{arity}"
                          + ("" if perf != "ask" else " (then ask is answered from the KB)"))

    def _queue_again(self, item: tuple) -> None:
        """Queue ``+r`` for a reactor already waiting in the KB (R05's table then holds both events)."""
        self._eq.append(item)
        waiting = self._pending_add.setdefault(item[1], {})
        key = freeze_args(item[2])
        other = waiting.get(key)
        waiting[key] = item if other is None else (other if type(other) is list else [other]) + [item]

    def _answer(self, msg: Message) -> None:
        """R23: an ``ask`` is answered from the KB, no plan run: a tell of the first match, or an untell."""
        pattern = tuple(ANON if a is ANY else a for a in msg.args)
        facts = self.kb.query(ir.Atom(msg.name, pattern))
        perf, args = ("tell", facts[0].args) if facts else ("untell", msg.args)
        self._transmit(Message(self._next_id(), self.name, msg.sender, perf, msg.name, tuple(args), msg.id))

    # ------------------------------------------------------------ sending

    def send_message(self, receiver: str | None, performative: str, name: str, args: tuple = ()) -> Message:
        """Send ``performative name(args)`` to ``receiver`` (None: every peer); the message sent.

        Raises :class:`~profeta_lang.core.messages.MessageError` (a failure of the
        plan that sends, R12) for a bad performative, an argument a message
        cannot hold, or an unbound argument outside an ``ask``.
        """
        if performative not in _PERFORMATIVES:
            raise MessageError(f"{performative!r} is not a performative: one of {', '.join(PERFORMATIVES)}")
        if type(name) is not str or not name:
            if not isinstance(name, str) or not name:
                raise MessageError(f"a message names a belief or goal (a string), not {name!r}")
        if receiver is not None and (type(receiver) is not str or not receiver):
            if not isinstance(receiver, str) or not receiver:
                raise MessageError(f"a message goes to an agent's name (a string), not {receiver!r}")
        if type(args) is not tuple:
            args = tuple(args)
        for a in args:
            if type(a) not in _PLAIN:  # looked at again, by position, only when one is not plain
                _check_args(performative, name, args)
                break
        self._msg_seq += 1
        # tuple.__new__ directly: a named tuple's own __new__ is one more Python call per send (W9).
        msg = _new_message(Message, (f"{self.name}:{self._msg_seq}", self.name, receiver, performative, name, args, None))
        if performative == "ask":
            return self._send_ask(msg)
        transport = self._transport  # _transmit, inlined for the common case: delivered, not observed
        if transport is None or not transport.send(msg):
            self._sent(msg, False)
        elif self._observers:
            self._sent(msg, True)
        return msg

    def _send_ask(self, msg: Message) -> Message:
        """Send an ask and wait for its outcome (R35): its answer is applied on this engine's thread, after this step."""
        if self._asked is NO_ENTRIES:
            self._asked = {}
        transport = self._transport
        delivered = transport is not None and transport.send(msg)
        self._sent(msg, delivered)
        expect_answer(self, msg, delivered)
        return msg

    def _next_id(self) -> str:
        self._msg_seq += 1
        return f"{self.name}:{self._msg_seq}"

    def _transmit(self, msg: Message) -> None:
        transport = self._transport
        self._sent(msg, transport.send(msg) if transport is not None else False)

    def _sent(self, msg: Message, delivered: bool) -> None:
        """After a send: the SEND trace event, and a warning when it reached nobody."""
        transport = self._transport
        if self._observers:
            self._emit(TraceKind.SEND, message=msg, delivered=delivered)
        if not delivered:
            to = f"agent {msg.receiver}" if msg.receiver is not None else "any agent"
            alone = "" if transport is not None else " (this agent is on no transport: run several programs together, or use --listen/--connect)"
            self._report(Severity.WARNING, f"{msg.describe()} reached no {to}{alone}", None)


def _check_args(performative: str, name: str, args: tuple) -> None:
    """:class:`MessageError` for an argument a message cannot hold, or an unbound one outside an ``ask``."""
    for i, a in enumerate(args):
        if type(a) not in _PLAIN:
            if a is ANY:
                if performative != "ask":
                    raise MessageError(f"argument {i + 1} of {name} is unbound: only an ask may leave arguments open")
            else:
                encode_value(a, f"argument {i + 1} of {name}")  # MessageError when JSON cannot hold it
