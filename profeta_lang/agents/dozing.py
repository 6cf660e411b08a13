"""Agents of a :class:`~.system.System` that have nothing to do are not stepped until something comes (W14).

A round of a system is one cycle of each agent (R23). The cycle of an agent
with nothing queued, no intention, no sensor, no timer, no observer and no
action in flight does nothing but count itself (``Engine._cycle``), and only
input from outside can change that: a message, a belief or goal asserted, a
timer added, a stop, an awaited action ending. Every one of those paths sets
the engine's ``_wake`` (``inputs.py``, ``messages.py``, ``timers.py``,
``lifecycle.py``, ``workers.py``, ``asks.py``).

So a system lets such an agent *doze*: it leaves the round, its ``_wake`` is
a :class:`Rouse` for the time, and the first ``set()`` puts it back at its
place in the order of the agents, in the same round when its turn has not
come yet, else in the next; its cycle count is made up for the rounds it
slept, so every number is what stepping it would have given. In a fleet
process of 125 agents that wait for messages, a round costs the agents that
have work instead of all 125 (85 us a round before, with a message taking
two or three rounds).

Dozing and waking cost an agent about as much as seven idle cycles (a
measured 1.4 us against 0.2 us), so only systems of more than
:data:`DOZE_AFTER` agents let them doze (two agents that answer each other
every round, W9, would pay for nothing), and only after a run's first
:data:`DOZE_FROM` rounds (a run that ends at once, a REPL's ``step``, a
caller that runs a system until idle after each input, pays nothing). A
run gives every agent back when it returns: what is done to an agent between
runs needs no care.
"""

from __future__ import annotations

from bisect import bisect_left
from collections import deque
from typing import Any

from ..engine.lazyevent import set_from_handler

__all__ = ["DOZE_AFTER", "DOZE_FROM", "Rouse", "doze", "insert", "is_idle", "wake_all", "wake_up"]

#: Systems of at most this many agents step them all (dozing pays only where many wait).
DOZE_AFTER = 4
#: The first rounds of a run step every agent.
DOZE_FROM = 8


def is_idle(agent: Any) -> bool:
    """Whether ``agent``'s next cycle would only count itself, whatever time it is, until input comes."""
    return not (agent._is or agent._eq or agent._inbox or agent._sensors or agent._timers or agent._async_sensors
                or agent._observers or agent._ready is not None or agent._reports_held or agent._async_pending
                or agent._stopping or agent._halted or agent._backlog is not None)


class Rouse:
    """A dozing agent's ``_wake``: its first ``set()`` queues the agent to be put back in the rounds.

    ``flag`` is False while the agent dozes, so that an input path, which reads
    it after queuing its input and calls ``set()`` when it is False, never
    skips the call (as with :class:`~profeta_lang.engine.lazyevent.LazyEvent`).
    """

    __slots__ = ("flag", "agent", "since", "original", "_roused", "_wake")

    def __init__(self, agent: Any, since: int, roused: deque, wake: Any):
        self.flag = False
        self.agent = agent
        #: the round of the agent's last cycle
        self.since = since
        #: the engine's own ``_wake``, given back when it wakes
        self.original = agent._wake
        self._roused = roused
        self._wake = wake

    def set(self) -> None:
        """Input came: the agent goes back in the rounds (from any thread)."""
        if not self.flag:
            self.flag = True
            self._roused.append(self)
            self._wake.set()

    def set_from_handler(self) -> bool:
        """As :meth:`set`, from a signal handler (never blocking; see ``Engine.interrupt``)."""
        if not self.flag:
            self.flag = True
            self._roused.append(self)  # (a deque's append takes no lock a handler could wait for)
            set_from_handler(self._wake)
        return True

    def is_set(self) -> bool:
        return self.flag

    def clear(self) -> None:
        """Nothing: a dozing agent's wake-up is cleared by giving the engine its own back."""

    def wait(self, timeout: float | None = None) -> bool:
        """Nothing waits on a dozing agent (it runs in its system's thread): the flag as it is."""
        return self.flag


def doze(agent: Any, round_no: int, roused: deque, wake: Any, dozing: dict) -> bool:
    """Let ``agent`` doze after its cycle of round ``round_no``; False when input came meanwhile (it stays)."""
    rouse = Rouse(agent, round_no, roused, wake)
    agent._wake = rouse
    # Asked again after the swap: an input queued before it read the engine's own wake-up (set,
    # so its set() was skipped) and is seen here; one queued after reads the Rouse and sets it.
    if not is_idle(agent):
        agent._wake = rouse.original
        return False
    dozing[agent] = rouse
    return True


def wake_up(rouse: Rouse, dozing: dict, round_no: int) -> Any:
    """The agent of ``rouse`` back from dozing, to be cycled in round ``round_no``; None when it is already back.

    Its cycle count is made up for the rounds in between, in which it would have
    cycled and done nothing else.
    """
    agent = rouse.agent
    if dozing.pop(agent, None) is not rouse:
        return None
    agent._wake = rouse.original
    agent.cycle += round_no - rouse.since - 1
    return agent


def insert(agents: list, agent: Any, position: dict) -> int:
    """Put ``agent`` into ``agents`` (kept in the system's order) at its place; that place."""
    at = bisect_left([position[a] for a in agents], position[agent])
    agents.insert(at, agent)
    return at


def wake_all(dozing: dict, roused: deque, last_round: int, position: dict, stepped: Any) -> None:
    """Every dozing agent back, its cycle count made up to ``last_round`` (when a run returns).

    ``stepped``: in a round left in the middle (an interrupt), the agent whose
    cycle it was in: those after it had not cycled in that round.
    """
    cut = None if stepped is None else position[stepped]
    for agent, rouse in dozing.items():
        agent._wake = rouse.original
        upto = last_round - 1 if cut is not None and position[agent] > cut else last_round
        agent.cycle += upto - rouse.since
    dozing.clear()
    roused.clear()
