"""Where Jason has a Java ``Environment``, an ``.asl`` system has a Python class.

Subclass :class:`Environment`, and name it in the ``.mas2j`` file
(``environment: warehouse_env.Warehouse``, a module found beside the project
file) or give it to :class:`~.mas.AslSystem`::

    from profeta_lang.asl import Environment, literal

    class Lights(Environment):
        def init(self, args):
            self.add_percept(literal("off"))          # every agent perceives off

        def execute_action(self, agent, action):      # action: a Struct, e.g. switch(on)
            if action.functor == "switch":
                self.clear_percepts()
                self.add_percept(action.args[0])
                return True
            return False                              # the action fails in the agent's plan

Percepts are literals; an agent's belief base follows them each cycle, with
``source(percept)``, and ``+b``/``-b`` events as they appear and go.
"""

from __future__ import annotations

import threading
from typing import Any

__all__ = ["Environment"]


class Environment:
    """The world an ``.asl`` system acts on: actions in, percepts out."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._common: list = []
        self._own: dict[str, list] = {}
        self.system: Any = None

    # ------------------------------------------------------------ what a subclass writes

    def init(self, args: tuple) -> None:
        """Called once, with the arguments the ``.mas2j`` gives (``environment: Env(3, "x")``)."""

    def execute_action(self, agent: str, action: Any) -> bool:
        """Perform ``action`` (a :class:`~.terms.Struct`) for ``agent``; False makes it fail in the plan."""
        return False

    def stop(self) -> None:
        """Called when the system stops."""

    # ------------------------------------------------------------ percepts

    def add_percept(self, *literals: Any, agent: str | None = None) -> None:
        """Add percepts for every agent (or one)."""
        with self._lock:
            target = self._common if agent is None else self._own.setdefault(agent, [])
            for lit in literals:
                if lit not in target:
                    target.append(lit)

    def remove_percept(self, *literals: Any, agent: str | None = None) -> None:
        with self._lock:
            target = self._common if agent is None else self._own.get(agent, [])
            for lit in literals:
                if lit in target:
                    target.remove(lit)

    def clear_percepts(self, agent: str | None = None) -> None:
        with self._lock:
            if agent is None:
                self._common.clear()
            else:
                self._own.pop(agent, None)

    def percepts_list(self, agent: str) -> list:
        """What ``agent`` perceives now, in the order added."""
        with self._lock:
            return list(self._common) + list(self._own.get(agent, ()))

    def percepts_for(self, agent: str) -> set:
        return set(self.percepts_list(agent))
