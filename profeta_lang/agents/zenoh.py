"""Messages between agents in different processes or machines, over Eclipse Zenoh (R23).

An optional extra: ``pip install "profeta_lang[zenoh]"`` (the package
``eclipse-zenoh``). Each agent opens one Zenoh session in peer mode, with
multicast scouting switched off: it finds its peers only through the
endpoints it is given (``--listen tcp/127.0.0.1:7447``, ``--connect
tcp/127.0.0.1:7448``). Or, given a router's client settings
(:func:`~profeta_lang.agents.fleet.client_settings`), it joins the fleet's
router (:mod:`.router`) as a client, logged in. Key expressions, under a fleet
name (default ``profeta``):

* ``<fleet>/agent/<shelf>/<name>/from/<sender>``: messages to the agent
  ``name`` from ``sender`` (``name`` subscribes to its inbox,
  ``<fleet>/agent/<shelf>/<name>/from/*``; ``<shelf>``, two key parts made
  from the name, keeps a router's key tree narrow: :mod:`.keys`);
* ``<fleet>/all/from/<sender>``: broadcasts;
* ``<fleet>/alive/<name>``: the agent's liveliness token, so peers see it
  join and leave (``+peer(name)`` / ``-peer(name)``), also when its process
  dies;
* ``<fleet>/clock/from/<name>``: kept for the fleet's clock;
* ``<fleet>/flush/<name>``: the agent's queryable that confirms it has taken
  everything sent to it before the query (see below).

The sender is the key's: a message whose ``from`` names another agent than its
key is dropped, as is one addressed to another agent than the inbox it came under, as is one whose key's sender is no agent name, one too large
or from a sender faster than its allowance, and one that is not a message,
each with a warning naming the sender, summed up rather than one line a message
(:mod:`.guard`). Through a router with
access control an agent can put under its own ``from/<name>`` only, so the
sender cannot be forged; in peer mode any process that reaches the network can
put under any name: peer mode trusts its network.

Delivery is reliable and in order per sender and key while both ends run
(a broadcast may overtake a message to one agent, or the other way). Zenoh's
default congestion control drops a put when its queue is full, silently: a
burst of large messages lost hundreds (issue 30). So publishers here are
reliable and block instead (a fast sender is slowed down to the network's
pace), and an agent that stops flushes before it closes its session: a query
to the ``flush`` queryables of its peers, answered on the same links after
every earlier put has been taken, so what was queued when it halted is not
lost with the session; a peer that does not confirm within
:data:`FLUSH_SECONDS` is warned about, and so is a put Zenoh refuses. There is
no persistence: a message to an agent that is not there is lost (the sender
warns). Zenoh's callbacks only hand a decoded message to the engine's input
queue (R15); the engine thread decides. :meth:`ZenohTransport.detach` closes
the session (an open session keeps the interpreter from exiting).
"""

from __future__ import annotations

import json
import sys
import threading
import time
from typing import Any, Callable

from ..core.messages import Message, MessageError, Transport
from .fleet import valid_agent_name
from .guard import BURST, MAX_BYTES, RATE, Admission
from .keys import inbox, key_receiver, key_sender, message_key

__all__ = ["FLUSH_SECONDS", "ZenohNodes", "ZenohTransport", "zenoh_available"]

#: How long a stopping agent waits for its peers to confirm what it sent them (its flush).
FLUSH_SECONDS = 10.0


def zenoh_available() -> bool:
    """True when the ``eclipse-zenoh`` package can be imported."""
    try:
        import zenoh  # noqa: F401
    except ImportError:
        return False
    return True


def _warn_on_stderr(text: str) -> None:
    sys.stderr.write(f"profeta: warning: {text}\n")
    sys.stderr.flush()


def _key_sender(key: Any) -> str | None:
    """The sender of a message's key (``.../from/<sender>``), None when that part is no agent name."""
    sender = key_sender(key)
    return sender if valid_agent_name(sender) else None


def decode_checked(engine: Any, sample: Any, admission: Admission) -> Message | None:
    """The message of ``sample`` for ``engine``, or None when it is dropped, with a warning naming the sender
    (:class:`~.guard.Admission`): its key names no agent, it is too large or comes too fast, it is not a message,
    its ``from`` is not its key's sender, or the agent's input queue is full."""
    key = sample.key_expr
    sender = _key_sender(key)
    if sender is None:
        admission.refuse("an unnamed sender", f"the key {key} names no agent")
        return None
    payload = sample.payload
    if not admission.take(sender, len(payload)):
        return None
    # An engine may read the wire itself (a Jason agent's node keeps the "asl" part, R32).
    decode = getattr(engine, "decode_message", None) or Message.decode
    try:
        msg = decode(payload.to_bytes())
    except MessageError as exc:
        text = str(exc)
        why = f"not JSON ({text[len('not a message: '):]})" if text.startswith("not a message: ") else text
        admission.refuse(sender, why, "a payload that is not a message")
        return None
    if msg.sender != sender:
        admission.refuse(sender, f"it says it is from {msg.sender!r}, but a sender is the one its key names")
        return None
    to = key_receiver(key)
    if msg.receiver != to:  # (a broadcast is for everyone; a message under one inbox, for that agent only)
        admission.refuse(sender, f"it is addressed to {msg.receiver!r}, but it came under "
                                 + ("the broadcasts' key" if to is None else f"{to}'s inbox"))
        return None
    full = getattr(engine, "input_full", None)
    if full is not None and full():  # (never wait in Zenoh's thread: the agent is not keeping up)
        admission.refuse(sender, "the agent's input queue is full (it takes messages slower than they come)",
                         msg.describe())
        return None
    return msg


class ZenohTransport(Transport):
    """One engine's Zenoh session: peer mode, no multicast scouting, explicit endpoints; or a router's client.

    Args:
        listen: endpoints to listen on (``tcp/127.0.0.1:7447``).
        connect: endpoints of peers to connect to.
        fleet: the first part of every key, so that fleets do not hear each other.
        client: Zenoh settings to join a fleet's router instead
            (:func:`~profeta_lang.agents.fleet.client_settings`: client mode, its
            endpoint, the login and TLS files); they override ``listen``/``connect``.
        warn: where warnings about dropped traffic go when the engine has no ``warn_later`` (an
            :class:`~profeta_lang.engine.Engine` has: its warnings are its own, in its trace); default stderr.
        max_bytes, rate, burst: what :class:`~.guard.Admission` lets through (a payload's size; a
            sender's messages a second, and its bursts); None: no limit.
    """

    def __init__(self, listen: list[str] | tuple = (), connect: list[str] | tuple = (), fleet: str = "profeta",
                 client: dict[str, Any] | None = None, warn: Callable[[str], None] = _warn_on_stderr,
                 max_bytes: int | None = MAX_BYTES, rate: float | None = RATE, burst: int = BURST):
        try:
            import zenoh
        except ImportError:
            raise RuntimeError('messages over Zenoh need the zenoh extra: pip install "profeta_lang[zenoh]"') from None
        self._zenoh = zenoh
        self.listen = list(listen)
        self.connect = list(connect)
        self.fleet = fleet
        self.client = dict(client or {})
        self._warn = warn
        #: The gate for bad traffic (its warnings go through the engine once it attaches, when it can).
        self.admission = Admission(warn, max_bytes=max_bytes, rate=rate, burst=burst)
        self._session: Any = None
        self._engine: Any = None
        self._keep: list[Any] = []  # subscribers and the token, held until detach
        self._peers: set[str] = set()
        # Agents a message came from whose token is not heard yet: under load a peer's first message can
        # overtake its liveliness token, and an answer to it is not sent to "no agent" (see _reachable).
        self._heard: set[str] = set()
        self._publishers: dict[str, Any] = {}  # key -> its declared publisher (a put through one skips resolving the key)
        self._unflushed: set[str | None] = set()  # receivers (None: everyone) sent to: the flush at detach confirms them
        self._lock = threading.Lock()

    def _config(self) -> Any:
        config = self._zenoh.Config()
        config.insert_json5("mode", '"peer"')
        # Never multicast: peers are found only through the endpoints given.
        config.insert_json5("scouting/multicast/enabled", "false")
        config.insert_json5("scouting/gossip/enabled", "false")
        config.insert_json5("listen/endpoints", json.dumps(self.listen))
        config.insert_json5("connect/endpoints", json.dumps(self.connect))
        for path, value in self.client.items():  # through a router: client mode, the login, TLS
            config.insert_json5(path, json.dumps(value))
        return config

    def attach(self, engine: Any) -> None:
        if self._session is not None:
            raise RuntimeError("a ZenohTransport carries one engine's messages")
        self._engine = engine
        self._watch(engine)
        self._session = self._zenoh.open(self._config())
        me = engine.name
        session = self._session
        self._keep.append(session.declare_subscriber(inbox(self.fleet, me), self._on_message))
        self._keep.append(session.declare_subscriber(f"{self.fleet}/all/from/*", self._on_message))
        self._keep.append(session.liveliness().declare_subscriber(f"{self.fleet}/alive/*", self._on_presence, history=True))
        self._keep.append(session.liveliness().declare_token(f"{self.fleet}/alive/{me}"))
        self._keep.append(self._flush_queryable(me))

    def _flush_queryable(self, me: str) -> Any:
        """``me``'s answer to a stopping peer's flush: an empty reply, sent after every earlier put was taken."""
        key = f"{self.fleet}/flush/{me}"

        def confirm(query: Any) -> None:
            try:
                query.reply(key, b"")
            except Exception:  # noqa: BLE001 - the asker gave up or left: nothing to confirm to
                pass

        return self._session.declare_queryable(key, confirm)

    # Callbacks: Zenoh's threads only decode and hand over (R15); the engine thread decides.

    def _on_message(self, sample: Any) -> None:
        engine = self._engine
        if engine is None:
            return
        msg = decode_checked(engine, sample, self.admission)
        if msg is not None and msg.sender != engine.name:  # our own broadcast comes back on <fleet>/all/from/<me>
            self._heard_from(msg.sender)
            self._deliver(engine, msg)

    def _heard_from(self, name: str) -> None:
        """A message came from ``name`` (the key's sender, checked): it is there, whether or not its token is heard."""
        if name not in self._peers:
            with self._lock:
                self._heard.add(name)

    def _reachable(self, receiver: str | None) -> bool:
        """Whether a message to ``receiver`` (None: everyone) can reach an agent: a peer, or one just heard from."""
        with self._lock:
            if receiver is None:
                return bool(self._peers or self._heard)
            return receiver in self._peers or receiver in self._heard

    def _deliver(self, engine: Any, msg: Message) -> None:
        """Hand a message from a peer to ``engine`` (a lock-step fleet holds it back instead, agents/lockstep.py)."""
        engine.receive(msg)

    def _on_presence(self, sample: Any) -> None:
        engine = self._engine
        if engine is None:
            return
        name = str(sample.key_expr).rsplit("/", 1)[-1]
        if name == engine.name or not valid_agent_name(name):  # (in peer mode anyone may hold any token)
            return
        joined = sample.kind == self._zenoh.SampleKind.PUT
        with self._lock:
            self._heard.discard(name)  # its token is heard now, or its leave
            if joined == (name in self._peers):
                return
            (self._peers.add if joined else self._peers.discard)(name)
        self._announce(engine, name, joined)

    def _announce(self, engine: Any, name: str, joined: bool) -> None:
        """Tell ``engine`` that ``name`` joined or left (a lock-step fleet says it itself, in turn)."""
        kind = "join" if joined else "leave"
        engine.receive(Message(f"{name}:{kind}", name, engine.name, kind, "peer", (name,)))

    def send(self, msg: Message) -> bool:
        session = self._session
        if session is None:
            return False
        reachable = self._reachable(msg.receiver)
        publisher = self._publishers.get(self._publisher_id(msg))
        try:
            if publisher is None:  # the first message to this receiver (None: everyone)
                zenoh = self._zenoh
                # Reliable, and blocking rather than dropping when Zenoh's queue is full (see the module's docstring).
                publisher = self._publishers[self._publisher_id(msg)] = session.declare_publisher(
                    self._key(msg), congestion_control=zenoh.CongestionControl.BLOCK,
                    reliability=zenoh.Reliability.RELIABLE)
            publisher.put(msg.encode())
        except Exception as exc:  # noqa: BLE001 - the session is closing, or Zenoh refused the put
            self._say(f"could not send {msg.describe()} to {msg.receiver or 'every agent'}: {exc}")
            return False
        self._unflushed.add(msg.receiver)
        return reachable

    def _say(self, text: str) -> None:
        """A warning from the engine's thread (its own, in its trace), else where ``warn`` says."""
        engine = self._engine
        say = getattr(engine, "warn", None) if engine is not None else None
        (say or self._warn)(text)

    def _publisher_id(self, msg: Message) -> Any:
        return msg.receiver  # one sender: one publisher per receiver

    def _key(self, msg: Message) -> str:
        """The key ``msg`` goes under: its receiver's inbox (or the broadcasts), from its sender."""
        return message_key(self.fleet, msg.receiver, msg.sender)

    def peers(self, engine: Any) -> list[str]:
        with self._lock:
            return sorted(self._peers)

    def _flush(self) -> list[str]:
        """Wait (at most :data:`FLUSH_SECONDS`) until the peers sent to confirm they took it all; a warning
        for each that did not: what it was sent may be lost when this session closes.

        A peer that leaves meanwhile (its liveliness token gone) is not waited for: it took what it took, and
        a peer stopping at the same moment as this agent would otherwise hold its stop up for the whole wait
        (its flush queryable undeclared while the query was on its way: issue 30, seen in CI under load).
        """
        sent, self._unflushed = self._unflushed, set()
        with self._lock:
            peers = set(self._peers)
        wanted = peers if None in sent else {n for n in sent if n is not None} & peers
        confirmed: list[str] = []  # appended by the thread reading the replies
        answered = threading.Event()
        try:
            zenoh = self._zenoh
            # Each confirmation as it comes (consolidation NONE): the default for a key with a wildcard holds
            # every reply back until all the queryables it reached have finished, so one peer closing its
            # session as it answered could hold the others' answers up to the timeout.
            replies = self._session.get(f"{self.fleet}/flush/*", target=zenoh.QueryTarget.ALL, timeout=FLUSH_SECONDS,
                                        consolidation=zenoh.ConsolidationMode.NONE,
                                        allowed_destination=zenoh.Locality.REMOTE)  # (not this session's own)
        except Exception:  # noqa: BLE001 - the session is going: nobody can confirm now
            replies = ()

        def read() -> None:
            try:
                for reply in replies:
                    if reply.ok is not None:
                        confirmed.append(str(reply.ok.key_expr).rsplit("/", 1)[-1])
            except Exception:  # noqa: BLE001 - the session is going: what came, came
                pass
            finally:
                answered.set()

        threading.Thread(target=read, name="profeta-flush", daemon=True).start()
        deadline = time.monotonic() + FLUSH_SECONDS
        while not answered.wait(0.02) and time.monotonic() < deadline:
            with self._lock:
                present = set(self._peers)
            if not (wanted - set(confirmed[:])) & present:  # each confirmed or left
                break
        with self._lock:
            present = set(self._peers)
        waiting = sorted((wanted - set(confirmed[:])) & present)
        if waiting:  # a peer that stopped meanwhile (its leave not heard yet) took what it took: not worth a warning
            waiting = [name for name in waiting if self._still_there(name)]
        return [f"messages sent to {name} may be lost: it did not confirm it took them within "
                f"{FLUSH_SECONDS:g} s before this agent closed its session" for name in waiting]

    def _still_there(self, name: str) -> bool:
        """Whether ``name``'s liveliness token is still held (asked of the network, at most half a second)."""
        try:
            replies = self._session.liveliness().get(f"{self.fleet}/alive/{name}", timeout=0.5)
            return any(reply.ok is not None for reply in replies)
        except Exception:  # noqa: BLE001 - the session is going: say what is known
            return True

    def _watch(self, engine: Any) -> None:
        """Warn of dropped traffic through ``engine`` when it can (an Engine's ``warn_later``: its own warnings,
        in its trace, quiet with -q), else where ``warn`` says."""
        self.admission.warn = getattr(engine, "warn_later", None) or self._warn

    def detach(self, engine: Any) -> None:
        """Undeclare everything and close the session (peers see this agent leave); what was dropped and not
        said yet is said now (on the engine's thread, which is stopping: not queued)."""
        say = getattr(engine, "warn", None) or self._warn
        if self._session is not None and self._unflushed:
            for text in self._flush():
                say(text)
        session, self._session = self._session, None
        self._engine = None
        for text in self.admission.close():
            say(text)
        keep, self._keep = self._keep + list(self._publishers.values()), []
        self._publishers = {}
        for entity in reversed(keep):
            try:
                entity.undeclare()
            except Exception:  # already gone with its session
                pass
        if session is not None:
            try:
                session.close()
            except Exception:
                pass


class ZenohNodes(ZenohTransport):
    """One Zenoh session carrying several agents of one process (the Jason agents of a ``.mas2j``, R32).

    Each node attached is an agent of the fleet under its own name (its
    subscriber, its liveliness token); the session opens at the first attach
    and closes at the last detach. The nodes' peers are the agents of other
    processes: a message between two nodes of this session never comes here
    (their system delivers it itself).
    """

    def __init__(self, listen: list[str] | tuple = (), connect: list[str] | tuple = (), fleet: str = "profeta",
                 client: dict[str, Any] | None = None, warn: Callable[[str], None] = _warn_on_stderr,
                 max_bytes: int | None = MAX_BYTES, rate: float | None = RATE, burst: int = BURST):
        super().__init__(listen, connect, fleet, client, warn, max_bytes, rate, burst)
        self._nodes: dict[str, Any] = {}
        self._own: dict[str, list[Any]] = {}  # a node's subscriber and token

    def attach(self, engine: Any) -> None:
        me = engine.name
        if self._session is None:
            self._session = self._zenoh.open(self._config())
            self._engine = engine  # presence news go to the first node (the nodes share one gateway)
            self._watch(engine)
            self._keep.append(self._session.declare_subscriber(f"{self.fleet}/all/from/*", self._on_broadcast))
            self._keep.append(self._session.liveliness().declare_subscriber(
                f"{self.fleet}/alive/*", self._on_presence, history=True))
        self._nodes[me] = engine
        session = self._session
        self._own[me] = [session.declare_subscriber(inbox(self.fleet, me), lambda s, n=engine: self._to(n, s)),
                         session.liveliness().declare_token(f"{self.fleet}/alive/{me}"),
                         self._flush_queryable(me)]

    def _to(self, engine: Any, sample: Any) -> None:
        msg = decode_checked(engine, sample, self.admission)
        if msg is not None and msg.sender not in self._nodes:  # not one of ours (a broadcast of ours comes back)
            engine.receive(msg)

    def _publisher_id(self, msg: Message) -> Any:
        return msg.sender, msg.receiver  # each node publishes under its own from/<name>

    def _on_broadcast(self, sample: Any) -> None:
        for engine in list(self._nodes.values()):
            self._to(engine, sample)

    def _on_presence(self, sample: Any) -> None:
        if str(sample.key_expr).rsplit("/", 1)[-1] in self._nodes:
            return  # one of ours
        super()._on_presence(sample)

    def detach(self, engine: Any) -> None:
        """The node leaves (its token is undeclared); the last one closes the session."""
        self._nodes.pop(engine.name, None)
        for entity in reversed(self._own.pop(engine.name, [])):
            try:
                entity.undeclare()
            except Exception:
                pass
        if not self._nodes:
            super().detach(engine)
