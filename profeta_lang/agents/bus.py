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
        self._listening: set[str] = set()  # agents told of presence (see presence_for)

    def attach(self, engine: Any) -> None:
        with self._lock:
            name = engine.name
            if name in self._engines and self._engines[name] is not engine:
                raise ValueError(f"an agent named {name!r} is on this bus already: agents need distinct names")
            self._engines[name] = engine
            listening = [e for n, e in self._engines.items() if n != name and n in self._listening]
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
            self._listening.add(engine.name)
            others = [n for n in self._engines if n != engine.name]
        for name in others:
            engine.receive(_presence("join", name, engine.name))

    def detach(self, engine: Any) -> None:
        with self._lock:
            if self._engines.get(engine.name) is not engine:
                return
            del self._engines[engine.name]
            others = [e for e in self._engines.values() if e.name in self._listening]
            self._listening.discard(engine.name)
        for other in others:
            other.receive(_presence("leave", engine.name, other.name))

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
