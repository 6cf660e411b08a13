"""A system's bus that reaches other processes: several ``.pfa`` agents of one process on one Zenoh session (R23).

``profeta run a=r.pfa b=r.pfa --router tcp/host:7447 --user site1`` runs its
agents as one :class:`~profeta_lang.agents.system.System` (one thread, one
clock) whose bus is a :class:`ZenohBus`: a message between two agents of the
process is a call, as on the :class:`~profeta_lang.agents.bus.LocalBus`; one
to an agent elsewhere goes over the process's one session, under
``<fleet>/agent/<shelf>/<to>/from/<sender>`` (:mod:`.keys`), as each agent's own
:class:`~profeta_lang.agents.zenoh.ZenohTransport` would put it. Each agent
holds its own inbox subscriber and liveliness token, so peers see every agent
join and leave; a router's login carries all the process's agent names
(``names`` in the fleet file). One session a process rather than one an agent
is what lets a router carry a thousand agents: each session costs the router
the propagation of every other session's declarations.
"""

from __future__ import annotations

from typing import Any, Callable

from ..core.messages import Message
from .zenoh import ZenohNodes, decode_checked

__all__ = ["ZenohBus"]


class ZenohBus(ZenohNodes):
    """The :class:`ZenohNodes` of ``.pfa`` engines: local delivery, and each engine its own presence news.

    Args:
        wake: called after a message or presence news from another process is handed to an engine (a
            :class:`~profeta_lang.agents.system.System`'s ``wake``, so its wait on a real clock ends).
        The others: as for :class:`~profeta_lang.agents.zenoh.ZenohTransport`.
    """

    def __init__(self, *args: Any, wake: Callable[[], None] = lambda: None, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self._wake = wake
        self._listening: set[str] = set()  # local agents whose plans read presence (Engine.wants_presence)

    def attach(self, engine: Any) -> None:
        if engine.name in self._nodes and self._nodes[engine.name] is not engine:
            raise ValueError(f"an agent named {engine.name!r} is on this bus already: agents need distinct names")
        super().attach(engine)
        for name in list(self._listening):
            if name != engine.name:
                self._nodes[name].receive(_presence("join", engine.name, name))

    def presence_for(self, engine: Any) -> None:
        """Tell ``engine`` of its peers, here and elsewhere, from now on, if its plans read ``peer(...)``."""
        if not engine.wants_presence():
            return
        self._listening.add(engine.name)
        with self._lock:
            remote = sorted(self._peers)
        for name in sorted(set(self._nodes) - {engine.name}) + remote:
            engine.receive(_presence("join", name, engine.name))

    def _to(self, engine: Any, sample: Any) -> None:
        msg = decode_checked(engine, sample, self.admission)
        if msg is not None and msg.sender not in self._nodes:  # (our own broadcast comes back)
            self._heard_from(msg.sender)
            engine.receive(msg)
            self._wake()

    def _on_broadcast(self, sample: Any) -> None:
        nodes = list(self._nodes.values())
        if not nodes:
            return
        msg = decode_checked(nodes[0], sample, self.admission)  # once for all (one sender's allowance, once)
        if msg is None or msg.sender in self._nodes:
            return
        self._heard_from(msg.sender)
        for node in nodes:
            node.receive(msg)
        self._wake()

    def _announce(self, engine: Any, name: str, joined: bool) -> None:
        kind = "join" if joined else "leave"
        for local in list(self._listening):
            node = self._nodes.get(local)
            if node is not None:
                node.receive(_presence(kind, name, local))
        self._wake()

    def send(self, msg: Message) -> bool:
        receiver = msg.receiver
        if receiver is not None:
            target = self._nodes.get(receiver)
            if target is not None:
                target.receive(msg)
                return True
            return self._put(msg)
        local = [e for n, e in list(self._nodes.items()) if n != msg.sender]
        for target in local:
            target.receive(msg)
        return self._put(msg) or bool(local)

    def _put(self, msg: Message) -> bool:
        """Put ``msg`` on the session, without a publisher: a process of many agents would declare one for each
        pair of sender and receiver, each a declaration the router passes to every other session."""
        session = self._session
        if session is None:
            return False
        reachable = self._reachable(msg.receiver)
        zenoh = self._zenoh
        try:  # blocking rather than dropping when Zenoh's queue is full, as a publisher is (a put is reliable)
            session.put(self._key(msg), msg.encode(), congestion_control=zenoh.CongestionControl.BLOCK)
        except Exception as exc:  # noqa: BLE001 - the session is closing, or Zenoh refused the put
            self._say(f"could not send {msg.describe()} to {msg.receiver or 'every agent'}: {exc}")
            return False
        self._unflushed.add(msg.receiver)  # (the last agent to leave flushes, agents/zenoh.py)
        return reachable

    def peers(self, engine: Any) -> list[str]:
        with self._lock:
            remote = set(self._peers)
        return sorted((set(self._nodes) | remote) - {engine.name})

    def detach(self, engine: Any) -> None:
        """The agent leaves (its token is undeclared: peers elsewhere see it go; those here are told)."""
        if self._nodes.get(engine.name) is not engine:
            return
        self._listening.discard(engine.name)
        super().detach(engine)
        for name in list(self._listening):
            node = self._nodes.get(name)
            if node is not None:
                node.receive(_presence("leave", engine.name, name))


def _presence(kind: str, peer: str, receiver: str) -> Message:
    return Message(f"{peer}:{kind}", peer, receiver, kind, "peer", (peer,))
