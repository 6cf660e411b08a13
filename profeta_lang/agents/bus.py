"""Every engine of one process on one bus: delivery is a call, exactly once and in order (R23).

:class:`LocalBus` is the transport of :class:`~profeta_lang.agents.system.System`
and of engines connected by hand (``engine.connect(bus)``).
"""

from __future__ import annotations

import threading
from typing import Any

from ..core.messages import Message, Transport

__all__ = ["LocalBus"]


class LocalBus(Transport):
    """Every engine of one process on one bus: delivery is a call, exactly once and in order.

    Deterministic when the engines are stepped in one thread (see
    :class:`~profeta_lang.agents.system.System`).
    """

    def __init__(self) -> None:
        self._engines: dict[str, Any] = {}
        self._lock = threading.Lock()
        # Agents told of presence (see presence_for), name -> when it attached: a join or leave is
        # told to these alone, in the order they attached (as a walk of every engine would).
        self._listening: dict[str, int] = {}
        self._order: dict[str, int] = {}
        self._attached = 0

    def attach(self, engine: Any) -> None:
        with self._lock:
            name = engine.name
            if name in self._engines and self._engines[name] is not engine:
                raise ValueError(f"an agent named {name!r} is on this bus already: agents need distinct names")
            if self._engines.get(name) is not engine:
                self._attached += 1
                self._order[name] = self._attached
            self._engines[name] = engine
            # Only the agents that read presence are told: those are walked, not every engine, so
            # that a system of 100,000 agents, most of which never read peer(...), is built in linear time.
            listening = self._told(name)
        for other in listening:
            other.receive(_presence("join", name, other.name))

    def presence_for(self, engine: Any) -> None:
        """Start telling ``engine`` of peers joining and leaving, if its plans mention ``peer(...)``.

        Called when the engine starts (Engine.start): only agents whose plans
        read presence get it (Engine.wants_presence), so that a system of a
        thousand agents does not pass a million presence messages no plan reads.
        """
        if not engine.wants_presence():
            return
        with self._lock:
            self._listening[engine.name] = self._order.get(engine.name, 0)
            others = [n for n in self._engines if n != engine.name]
        for name in others:
            engine.receive(_presence("join", name, engine.name))

    def detach(self, engine: Any) -> None:
        with self._lock:
            if self._engines.get(engine.name) is not engine:
                return
            del self._engines[engine.name]
            self._order.pop(engine.name, None)
            self._listening.pop(engine.name, None)
            others = self._told(engine.name)
        for other in others:
            other.receive(_presence("leave", engine.name, other.name))

    def _told(self, name: str) -> list[Any]:
        """The engines to tell that ``name`` joined or left: those listening, in the order they attached."""
        engines = self._engines
        names = sorted((n for n in self._listening if n != name and n in engines), key=self._listening.__getitem__)
        return [engines[n] for n in names]

    def send(self, msg: Message) -> bool:
        receiver = msg.receiver
        if receiver is not None:
            # One dict lookup, atomic under the GIL: no lock for the common case (W9).
            target = self._engines.get(receiver)
            if target is None:
                return False
            target.receive(msg)
            return True
        with self._lock:
            if msg.receiver is None:
                targets = [e for n, e in self._engines.items() if n != msg.sender]
            else:
                target = self._engines.get(msg.receiver)
                targets = [target] if target is not None else []
        for target in targets:
            target.receive(msg)
        return bool(targets)

    def engine(self, name: str) -> Any:
        """The engine (or other member, such as a Jason agent's node) named ``name`` on this bus, or None."""
        return self._engines.get(name)

    def peers(self, engine: Any) -> list[str]:
        with self._lock:
            return [n for n in self._engines if n != engine.name]


def _presence(kind: str, peer: str, receiver: str) -> Message:
    return Message(f"{peer}:{kind}", peer, receiver, kind, "peer", (peer,))
