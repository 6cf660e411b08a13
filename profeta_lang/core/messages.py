"""Messages between agents as values: performatives, the wire form, acceptance rules, the transport interface (R23).

A message is one of Jason's performatives applied to a belief or goal:
``tell`` (the receiver asserts the belief), ``untell`` (retracts it),
``achieve`` (the receiver gets the goal), ``signal`` (a one-shot reactor
event) and ``ask`` (the receiver's runtime answers from its KB, without
running a plan: a ``tell`` of the first match, or an ``untell`` when nothing
matches; one it does not accept, a ``refuse``, R35). Plans send with the built-ins ``send(To, Performative, Name,
args...)`` and ``broadcast(Performative, Name, args...)``.

A received message is external input (R15): it takes effect at the start of
the receiver's next cycle, in arrival order, and only when the receiver's
program accepts it (:class:`Acceptance`). A :class:`Transport` carries
messages between engines: :class:`~profeta_lang.agents.bus.LocalBus` in one
process (deterministic: delivery is a call),
:class:`~profeta_lang.agents.zenoh.ZenohTransport` across processes.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Iterable, NamedTuple

from .terms import format_term

__all__ = [
    "PERFORMATIVES",
    "PRESENCE",
    "REPLIES",
    "ANY",
    "Message",
    "MessageError",
    "Acceptance",
    "Transport",
    "encode_value",
    "decode_value",
    "read_wire",
]

#: What a message can ask of its receiver.
PERFORMATIVES = ("tell", "untell", "achieve", "signal", "ask")
#: Presence, sent by transports (not by plans): a peer joined or left.
PRESENCE = ("join", "leave")
#: Sent by a runtime, not by plans: ``refuse`` answers an ``ask`` the receiver does not accept (R35).
#: A new performative, not an ``untell`` with a flag: an asker of an older version would
#: take such an untell as "nothing matches" and retract its beliefs; it drops a refusal instead.
REPLIES = ("refuse",)


class _Any:
    """The wildcard of an ``ask``: an argument left unbound, which matches anything."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "_"

    def __reduce__(self) -> str:
        return "ANY"


ANY = _Any()


class MessageError(ValueError):
    """A message that cannot be sent or read (a value JSON cannot hold, a bad performative...)."""


# ---------------------------------------------------------------- values on the wire


def encode_value(value: Any, where: str = "argument") -> Any:
    """A term as JSON: strings, numbers, booleans, None, lists; tuples tagged; the ask wildcard tagged."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, float)):
        if isinstance(value, float) and value != value or value in (float("inf"), float("-inf")):
            raise MessageError(f"{where} {value!r} is not a JSON number")
        return value
    if value is ANY:
        return {"any": True}
    if isinstance(value, tuple):
        return {"tuple": [encode_value(v, where) for v in value]}
    if isinstance(value, list):
        return [encode_value(v, where) for v in value]
    raise MessageError(f"{where} {value!r} ({type(value).__name__}) cannot be sent: a message holds strings, "
                       "numbers, booleans, None, tuples and lists")


def decode_value(value: Any, depth: int = 0) -> Any:
    """The inverse of :func:`encode_value`; :class:`MessageError` for what it never makes."""
    if depth > 64:
        raise MessageError("a value nested more than 64 deep")
    if value is None or isinstance(value, (bool, str, int, float)):
        return value
    if isinstance(value, list):
        return [decode_value(v, depth + 1) for v in value]
    if isinstance(value, dict):
        if value == {"any": True}:
            return ANY
        if set(value) == {"tuple"} and isinstance(value["tuple"], list):
            return tuple(decode_value(v, depth + 1) for v in value["tuple"])
    raise MessageError(f"not a message value: {value!r}")


def _no_constant(name: str) -> Any:
    raise MessageError(f"{name} is not a JSON number: a message holds finite numbers only")


def _finite_float(text: str) -> float:
    value = float(text)
    if value in (_INF, -_INF):  # 1e999: JSON's grammar allows it, but it reads as infinity
        raise MessageError(f"{text} is not a finite number: a message holds finite numbers only")
    return value


_INF = float("inf")


def read_wire(data: bytes) -> Any:
    """The JSON of a message off the wire, refusing what :func:`encode_value` never sends.

    ``NaN``, ``Infinity`` (Python's JSON reads them) and a number too large
    for a float (``1e999``, read as infinity) are :class:`MessageError`:
    refused at the transport, with its warning, rather than acted on. A
    recording (JSON, read back by the replay) cannot hold them either, so a
    message with one would be taken in the run and missing from its replay
    (issue 30); no sender of this project sends one.
    """
    try:
        return json.loads(data.decode("utf-8"), parse_constant=_no_constant, parse_float=_finite_float)
    except MessageError:
        raise
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise MessageError(f"not a message: {exc}") from None


# ---------------------------------------------------------------- messages


class Message(NamedTuple):
    """One message: ``performative name(args)`` from ``sender`` to ``receiver`` (None: everyone).

    ``id`` is ``"sender:n"``, unique per sender, so traces of two agents can
    be joined; ``reply_to`` is the id of the ``ask`` an answer answers.
    (A named tuple: made for every send, it must be cheap, W9.)
    """

    id: str
    sender: str
    receiver: str | None
    performative: str
    name: str
    args: tuple = ()
    reply_to: str | None = None

    def describe(self) -> str:
        """``tell pallet(3, 4)``, as reports say it."""
        return f"{self.performative} {self.name}({', '.join(format_term(a) if a is not ANY else '_' for a in self.args)})"

    def to_json(self) -> dict:
        """The message as a JSON object (what transports send and recordings keep)."""
        out = {
            "id": self.id,
            "from": self.sender,
            "to": self.receiver,
            "performative": self.performative,
            "name": self.name,
            "args": [encode_value(a, f"argument {i + 1} of {self.name}") for i, a in enumerate(self.args)],
        }
        if self.reply_to is not None:
            out["reply_to"] = self.reply_to
        return out

    def encode(self) -> bytes:
        """The message as UTF-8 JSON bytes."""
        return json.dumps(self.to_json(), ensure_ascii=False, separators=(",", ":")).encode("utf-8")

    @classmethod
    def from_json(cls, obj: Any) -> "Message":
        """A message from its JSON object; :class:`MessageError` naming what is wrong."""
        if not isinstance(obj, dict):
            raise MessageError("a message is a JSON object")
        for key in ("id", "from", "performative", "name"):
            if not isinstance(obj.get(key), str) or not obj.get(key):
                raise MessageError(f'a message needs "{key}" as a non-empty string')
        receiver = obj.get("to")
        if receiver is not None and not isinstance(receiver, str):
            raise MessageError('"to" must be a string or null')
        if obj["performative"] not in _READ:
            raise MessageError(f"unknown performative {obj['performative']!r}")
        args = obj.get("args", [])
        if not isinstance(args, list):
            raise MessageError('"args" must be a list')
        reply_to = obj.get("reply_to")
        if reply_to is not None and not isinstance(reply_to, str):
            raise MessageError('"reply_to" must be a string')
        return cls(obj["id"], obj["from"], receiver, obj["performative"], obj["name"],
                   tuple(decode_value(a) for a in args), reply_to)

    @classmethod
    def decode(cls, data: bytes) -> "Message":
        """A message from bytes; :class:`MessageError` when they are not one (or hold NaN or infinity)."""
        return cls.from_json(read_wire(data))


#: Every performative a message read from a wire or a recording may have.
_READ = frozenset(PERFORMATIVES + PRESENCE + REPLIES)

# ---------------------------------------------------------------- acceptance


@dataclass
class Acceptance:
    """What an agent takes from its peers: nothing unless the program says so (R23).

    ``rules`` maps ``(performative, name, arity)`` to the senders allowed
    (None: any peer). An ``ask`` is answered only for what the program
    accepts to be asked (``accept ask pallet/2``); answers to this agent's
    own asks are accepted as tells and untells of that name.
    """

    rules: dict[tuple[str, str, int], frozenset[str] | None] = field(default_factory=dict)

    def allow(self, performative: str, name: str, arity: int, senders: Iterable[str] | None = None) -> None:
        """Accept ``performative name/arity`` from ``senders`` (None: from any peer)."""
        if performative not in PERFORMATIVES:
            raise ValueError(f"unknown performative {performative!r}: one of {', '.join(PERFORMATIVES)}")
        key = (performative, name, int(arity))
        if senders is None:
            self.rules[key] = None
            return
        old = self.rules.get(key, frozenset())
        if old is None:
            return  # already from anyone
        self.rules[key] = old | frozenset(senders)

    def accepts(self, msg: Message) -> bool:
        """Whether ``msg`` is taken."""
        _, sender, _, performative, name, args, _ = msg  # one unpacking, not four field look-ups (W9)
        allowed = self.rules.get((performative, name, len(args)), False)
        if allowed is False:
            return False
        return allowed is None or sender in allowed

    def __bool__(self) -> bool:
        return bool(self.rules)


# ---------------------------------------------------------------- transports


class Transport:
    """Carries messages between engines. An engine joins with :meth:`attach`.

    A transport delivers a message by calling ``engine.receive(msg)`` (the
    R15 path: thread-safe, applied at the receiver's next cycle), and tells
    engines of peers that join or leave with presence messages.
    """

    def attach(self, engine: Any) -> None:
        """Let ``engine`` (named ``engine.name``) send and receive."""
        raise NotImplementedError

    def detach(self, engine: Any) -> None:
        """``engine`` leaves: its peers are told (``-peer(name)``)."""
        raise NotImplementedError

    def send(self, msg: Message) -> bool:
        """Send ``msg``; False when nobody could receive it (the sender warns)."""
        raise NotImplementedError

    def peers(self, engine: Any) -> list[str]:
        """The names of the agents ``engine`` can reach now."""
        raise NotImplementedError
