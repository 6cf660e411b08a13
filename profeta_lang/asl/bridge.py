"""Jason's agents on the project's transports (R32): beside ``.pfa`` agents on one bus, and over Zenoh.

An :class:`~profeta_lang.engine.asl.mas.AslSystem` delivers messages between
its own agents itself. :class:`Bridge` is its gateway to everything else:
each of its agents gets an :class:`AslNode` on a
:class:`~profeta_lang.core.messages.Transport` (the
:class:`~profeta_lang.agents.bus.LocalBus` of a mixed system, or one
:class:`~profeta_lang.agents.zenoh.ZenohTransport` per process), so a
``.send`` to a name the system does not hold goes out as a
:class:`~profeta_lang.core.messages.Message`, and what comes in is put in a
mailbox, as from a Jason peer.

How terms cross (R32): a literal ``price(10)[a]`` goes out as the message
``price`` with the arguments ``(10,)`` (annotations dropped: the sender is
the message's own); an atom is a string, a string stays one, numbers stay
numbers, lists are lists, a compound argument is its Jason text, an unbound
variable of an ``askOne`` is the ``ask``'s wildcard. Back, a string that
reads as a Jason atom (``apple``) is that atom, any other stays a string,
``True``/``False`` are the atoms ``true``/``false``, ``None`` is ``null``,
lists and tuples are lists. A :class:`JasonMessage` also carries the whole
Jason message (performative, content in Jason's text, ids), so two Jason
agents over Zenoh lose nothing, ``askAll``, ``tellHow`` and ``askHow``
included.
"""

from __future__ import annotations

import re
from collections import deque
from typing import Any, Callable

from ..core.messages import ANY, Message, MessageError, Transport, read_wire
from ..engine.asl.intentions import PlanFailed
from ..engine.asl.mas import AslSystem
from ..engine.asl.mas import Message as AslMessage
from ..engine.asl.terms import Struct, Var, to_text

__all__ = ["AslNode", "Bridge", "JasonMessage", "from_pfa", "to_pfa"]

#: A string a .pfa agent sends that reads as a Jason atom becomes that atom.
_ATOM = re.compile(r"[a-z][A-Za-z0-9_]*\Z")
#: Jason's performatives a .pfa agent has a counterpart for (askOne is its ``ask``).
_OUTER = {"tell": "tell", "untell": "untell", "achieve": "achieve", "askOne": "ask"}
_FALSE = Struct("false")


def to_pfa(t: Any) -> Any:
    """A Jason term as a .pfa message value (R32): atoms and strings as strings, compounds as their text."""
    tt = type(t)
    if tt is str or tt is int or tt is float:
        return t
    if tt is Struct:
        return t.functor if not t.args and not t.neg else to_text(t)
    if tt is tuple:
        return [to_pfa(x) for x in t]
    if tt is Var:
        return ANY
    return to_text(t)  # a list with an open tail, a plan, a formula: its text


def from_pfa(v: Any) -> Any:
    """A .pfa message value as a Jason term (R32): atom-like strings are atoms, the ask's wildcard a new variable."""
    if type(v) is str:
        return Struct(v) if _ATOM.match(v) else v
    if v is True or v is False:
        return Struct("true" if v else "false")
    if v is None:
        return Struct("null")
    if v is ANY:
        return Var("_")
    if isinstance(v, (list, tuple)):
        return tuple(from_pfa(x) for x in v)
    return v


class JasonMessage(Message):
    """A message from a Jason agent: what a .pfa agent reads, and the whole Jason message in :attr:`asl`.

    ``asl`` is a dict: ``performative`` (Jason's), ``content`` (a term, or
    its text when it came over a wire), ``id`` and ``in_reply_to`` (Jason's
    message ids). On the wire it is the message's JSON with an ``"asl"`` key;
    a .pfa agent's decoder reads the rest and ignores it.
    """

    def to_json(self) -> dict:
        out = super().to_json()
        ext = dict(self.asl)
        if type(ext["content"]) is not str or ext.get("text") is not True:
            ext["content"], ext["text"] = to_text(ext["content"]), True
        out["asl"] = ext
        return out


def _jason_message(fields: tuple, asl: dict) -> JasonMessage:
    msg = JasonMessage(*fields)
    msg.asl = asl
    return msg


class AslNode:
    """One Jason agent as a transport sees it: a name, and where messages for it go.

    It takes no presence news (Jason has no ``peer`` beliefs): the bridge
    asks the transport for the peers it can reach.
    """

    def __init__(self, bridge: "Bridge", name: str, transport: Transport):
        self.name = name
        self.transport = transport
        self._bridge = bridge

    def receive(self, msg: Message) -> None:
        """From any thread: queued for the system's next round (R15)."""
        perf = msg.performative
        if perf == "leave":
            self._bridge._heard.discard(msg.sender)
        elif perf != "join":
            self._bridge._heard.add(msg.sender)
            self._bridge._arrived(self.name, msg)

    def wants_presence(self) -> bool:
        return False

    def decode_message(self, data: bytes) -> Message:
        """A message off the wire; a Jason peer's keeps its ``"asl"`` part (a .pfa decoder would drop it)."""
        obj = read_wire(data)  # (NaN and infinity refused, as for a .pfa agent)
        ext = obj.get("asl") if isinstance(obj, dict) else None
        if not isinstance(ext, dict):
            return Message.from_json(obj)
        for key in ("id", "from", "performative"):
            if not isinstance(obj.get(key), str):
                raise MessageError(f'a message needs "{key}" as a string')
        if not isinstance(ext.get("performative"), str) or not isinstance(ext.get("content"), str):
            raise MessageError("a Jason message needs its performative and content as strings")
        return _jason_message((obj["id"], obj["from"], obj.get("to"), obj["performative"], str(obj.get("name", "")),
                               (), obj.get("reply_to")), ext)


class Bridge:
    """The gateway of an AslSystem (R32): its agents' nodes on transports, messages both ways.

    Args:
        system: the Jason agents' system; this bridge becomes its ``gateway``.
        transport_for: the transport of an agent's node, given its name (one
            bus for all, or a Zenoh session each).
        wake: called when a message arrives (from any thread), so a waiting loop looks.
    """

    def __init__(self, system: AslSystem, transport_for: Callable[[str], Transport],
                 wake: Callable[[], None] | None = None):
        self.system = system
        self.nodes: dict[str, AslNode] = {}
        self._pending: deque = deque()
        self._asks: dict[str, tuple[str, tuple]] = {}  # a .pfa ask's id -> its name and pattern, for the answer
        self._heard: set[str] = set()  # peers a message came from (there, whatever presence says yet)
        self._wake = wake
        #: Called with each message handed to a mailbox (a recording keeps them, replay/asl_gateway.py).
        self.on_deliver: Callable[[AslMessage], None] | None = None
        system.gateway = self
        for name in list(system.agents):
            node = AslNode(self, name, transport_for(name))
            self.nodes[name] = node
            node.transport.attach(node)

    # ------------------------------------------------------------ out

    def send(self, sender: str, receiver: str, performative: str, content: Any, msg_id: str,
             in_reply_to: str | None) -> bool:
        """A Jason agent's message to one outside; False when no transport reaches ``receiver``.

        Raises PlanFailed (the ``.send`` fails) for what a .pfa agent on the
        same bus cannot take.
        """
        node = self.nodes.get(sender)
        if node is None:
            return False
        transport = node.transport
        if performative in ("tell", "untell") and type(content) is tuple and in_reply_to is None:
            # a list of literals: one message each (a .pfa message holds one)
            sent = [self.send(sender, receiver, performative, lit, msg_id, None) for lit in content]
            return all(sent) if sent else True
        fields = self._outer(sender, receiver, performative, content, msg_id, in_reply_to)
        msg = _jason_message(fields, {"performative": performative, "content": content, "id": msg_id,
                                      "in_reply_to": in_reply_to})
        lookup = getattr(transport, "engine", None)  # a bus knows its members; Zenoh, only who is there
        if lookup is not None:
            target = lookup(receiver)
            if target is None:
                return False
            if not isinstance(target, AslNode):
                self._check_for_pfa(receiver, performative, content)
            return transport.send(msg)
        if receiver not in self._heard and receiver not in transport.peers(node):
            return False  # not put on the wire at all: the .send fails, and a retry does not send it twice
        transport.send(msg)  # a peer we heard from is there, even before its liveliness token arrives
        return True

    def _check_for_pfa(self, receiver: str, performative: str, content: Any) -> None:
        if performative not in _OUTER:
            raise PlanFailed("ia_failed", f"{receiver} is a .pfa agent: it takes tell, untell, achieve and askOne, "
                                          f"not {performative} (docs/jason.md)")
        if type(content) is not Struct or (content.neg and performative != "tell"):
            raise PlanFailed("ia_failed", f"{receiver} is a .pfa agent: a message to it holds a literal, "
                                          f"not {to_text(content)}")
        if performative != "askOne" and any(type(a) is Var for a in content.args):
            raise PlanFailed("ia_failed", f"{to_text(content)} has an unbound argument: only an askOne to a .pfa "
                                          "agent may leave arguments open")

    def _outer(self, sender: str, receiver: str, perf: str, content: Any, msg_id: str,
               in_reply_to: str | None) -> tuple:
        """The message as a .pfa agent reads it: (id, from, to, performative, name, args, reply_to)."""
        reply_to = None
        if in_reply_to is not None:
            reply_to = in_reply_to if ":" in in_reply_to else f"{receiver}:{in_reply_to}"
            asked = self._asks.pop(in_reply_to, None)
            if asked is not None and content == _FALSE:  # nothing known: a .pfa ask's answer is an untell
                return (f"{sender}:{msg_id}", sender, receiver, "untell", asked[0], asked[1], reply_to)
        outer = _OUTER.get(perf, perf)
        if type(content) is Struct:
            name = ("~" if content.neg else "") + content.functor
            return (f"{sender}:{msg_id}", sender, receiver, outer, name, tuple(to_pfa(a) for a in content.args),
                    reply_to)
        return (f"{sender}:{msg_id}", sender, receiver, outer, "jason", (), reply_to)

    def peers(self) -> list[str]:
        """The agents outside this system that its agents' transports reach now."""
        names: list[str] = []
        for node in self.nodes.values():
            for n in node.transport.peers(node):
                if n not in names and n not in self.system.agents:
                    names.append(n)
        return names

    # ------------------------------------------------------------ in

    def _arrived(self, receiver: str, msg: Message) -> None:
        self._pending.append((receiver, msg))
        if self._wake is not None:
            self._wake()

    def has_pending(self) -> bool:
        return bool(self._pending)

    def drain(self) -> bool:
        """Hand what arrived to the receivers' mailboxes (on the system's thread); True when something did."""
        pending = self._pending
        did = False
        while pending:
            receiver, msg = pending.popleft()
            try:
                translated = self._inward(receiver, msg)
            except Exception as exc:  # a peer's message this side cannot read: said, and dropped
                self.system.print_line(f"[{receiver}] dropped a message from {msg.sender}: {exc}")
                continue
            if translated is not None and self.system.deliver(translated):
                did = True
                if self.on_deliver is not None:
                    self.on_deliver(translated)
        return did

    def _inward(self, receiver: str, msg: Message) -> AslMessage | None:
        ext = getattr(msg, "asl", None)
        if ext is not None:  # from a Jason agent: the whole message
            content = ext["content"]
            if ext.get("text") is True and type(content) is str:
                parse = self.system.parse_term
                if parse is None:
                    raise MessageError("this system cannot read terms")
                content = parse(content)
            return AslMessage(msg.sender, receiver, ext["performative"], content, str(ext.get("id") or msg.id),
                              _own(ext.get("in_reply_to"), receiver))
        _, sender, _, perf, name, args, reply_to = msg
        content = Struct(name, tuple(from_pfa(a) for a in args))
        in_reply_to = _own(reply_to, receiver)
        if in_reply_to is not None:  # the answer to one of our askOnes: untell is Jason's false
            return AslMessage(sender, receiver, "tell", content if perf == "tell" else _FALSE, msg.id, in_reply_to)
        if perf == "ask":
            self._asks[msg.id] = (name, args)
            perf = "askOne"
        return AslMessage(sender, receiver, perf, content, msg.id)

    def close(self) -> None:
        """Every node leaves its transport (a Zenoh session is closed)."""
        for node in self.nodes.values():
            try:
                node.transport.detach(node)
            except Exception:  # a transport already gone
                pass


def _own(reply_to: Any, receiver: str) -> str | None:
    """A reply's id as the asker knows it: ``seller:mid3`` is ``mid3`` to seller."""
    if type(reply_to) is not str:
        return None
    prefix = receiver + ":"
    return reply_to[len(prefix):] if reply_to.startswith(prefix) else reply_to

