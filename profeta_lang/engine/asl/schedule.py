"""Which agents of an :class:`~.mas.AslSystem` take a turn in a round: those that may do something.

The system runs its agents in rounds, one reasoning cycle each, in the order
they were added. An agent with nothing to do (no event, message, running or
waiting intention, goal-state event, environment, ``jag_sleeping`` plan) would
only count a cycle: such an agent is left out of the round, which is what
makes 2,000 agents of which one works cost one cycle a round, not 2,000.

An idle agent comes back when something reaches it from outside: a message
(:meth:`~.mas.AslSystem.send` and replies call :meth:`Rounds.poke`), a timer
(``.at``, a hard deadline), or a change of the agents. A poked agent that
comes after the running one in the order still takes its turn in this round,
as it would in a round over all agents; one before it, in the next. So the
order of cycles is the very one of a round over every agent.
"""

from __future__ import annotations

from heapq import heappop, heappush
from typing import Any

from . import ahead as _ahead
from .hot import run_cycles
from .terms import FUNCTION_CONTEXT

__all__ = ["Rounds", "may_work", "run_alone"]


def may_work(agent: Any) -> bool:
    """True when the agent's next cycle may do something (else it would only count itself)."""
    if agent.stopped:
        return False
    return bool(agent.events or agent.running or agent.mailbox or agent.waiting or agent._meta_events
                or agent._sleep_plans)


class Rounds:
    """The agents due in the next round, by their place in the system's order."""

    __slots__ = ("agents", "_index", "_due", "_heap", "_at", "every", "sealed", "_wake", "_waking")

    def alone(self) -> Any:
        """The one agent due in the next round (nothing else is), or None."""
        due = self._due
        if len(due) != 1 or self.every or self._heap or self._wake:
            return None
        for i in due:
            agent = self.agents[i]
            return agent if agent._ahead is None else None  # (its banked turns are spent in rounds)
        return None

    def __init__(self, agents: list) -> None:
        self.agents = agents
        self._index = {id(a): i for i, a in enumerate(agents)}
        self._due: set[int] = set(range(len(agents)))  # every agent takes its first turn
        self._heap: list[int] = []
        self._at = -1  # the place of the agent whose turn it is (-1: between rounds)
        self.every = False  # an environment: each agent perceives each cycle, so all take every round
        self.sealed: frozenset[int] | None = None  # the places of agents that may run ahead (ahead.py), or None
        # An agent whose cycles of the next rounds were run ahead is left out of them: it comes back at the
        # round of its last one (the system's round number -> places), to tell a failure and go on.
        self._wake: dict[int, list[int]] = {}
        self._waking: set[int] = set()

    def poke(self, agent: Any) -> None:
        """Something reached ``agent`` (a message, an event from outside): it takes a turn again."""
        i = self._index.get(id(agent))
        if i is None:
            return
        if i > self._at >= 0:  # (a place twice in the heap is taken once: see run_round)
            heappush(self._heap, i)
        else:
            self._due.add(i)

    def turn(self) -> Any:
        """The agent whose turn it is in the round that runs (None between rounds): what a function reads."""
        return self.agents[self._at] if self._at >= 0 else None

    def poke_all(self) -> None:
        self._due.update(range(len(self.agents)))

    def run_round(self, system: Any) -> bool:
        """One round: a cycle of each agent due, in order; True when one of them did something."""
        agents = self.agents
        if self.every:
            self._due.update(range(len(agents)))
        due = self._due
        wake = self._wake
        if wake and (back := wake.pop(system.rounds, None)) is not None:
            due.update(back)
            self._waking.difference_update(back)
        order = [due.pop()] if len(due) == 1 else sorted(due)
        due.clear()
        # (an agent away till a later round did something in this one: its cycle, run ahead)
        return self._run_heap(system, order, -1) or bool(wake)

    def _away(self, i: int, until: int) -> None:
        """Place ``i`` takes no turn before round ``until``, whose turn is the last of those it ran ahead."""
        self._wake.setdefault(until, []).append(i)
        self._waking.add(i)

    def _run_heap(self, system: Any, order: list, last: int, ahead: bool = True) -> bool:
        """The rest of a round: a cycle of each agent of ``order`` (places, ascending) and of those poked
        meanwhile after the running one (``self._heap``), in place order (``last``: the place that ran last).

        The round's order is walked as a list, not popped from a heap: the heap
        holds only the agents poked during the round (usually none), merged in
        at their place. The function context (``arith.FUNCTION_CONTEXT``) is
        the schedule itself, set once a round: :meth:`turn` says whose turn it
        is, when a function (``math.random``) asks; a ContextVar's set each
        turn would cost 0.15 us a cycle.
        """
        agents, due, heap = self.agents, self._due, self._heap
        sealed = self.sealed if ahead else None
        now = system.rounds  # (the round that runs: AslSystem counts it after)
        did = False
        k, n = 0, len(order)
        token = FUNCTION_CONTEXT.set(self)
        try:
            while True:
                if heap and (k >= n or heap[0] < order[k]):
                    i = heappop(heap)
                elif k < n:
                    i = order[k]
                    k += 1
                else:
                    break
                if i == last:  # (a place twice, in the order and poked, or poked twice: taken once)
                    continue
                last = self._at = i
                agent = agents[i]
                if agent.stopped:  # (its cycle would do nothing; may_work would leave it out)
                    continue
                bank = agent._ahead
                if bank is not None:  # this turn's cycle was run ahead (ahead.py): spent, doing nothing now
                    did = True
                    if bank[0] > now:  # (here before its round: every agent poked, a new schedule)
                        if i not in self._waking:
                            self._away(i, bank[0])
                        continue
                    try:
                        _ahead.settle(agent)
                    except Exception as exc:  # (as a cycle's, below)
                        system._fault(agent, exc)
                    if may_work(agent):
                        due.add(i)
                    continue
                try:
                    if agent._cycle():
                        did = True
                    if (sealed is not None and i in sealed and len(agent.running) + len(agent.events) == 1
                            and not system._stopped and not system._timers and _ahead.run_ahead(agent, system)):
                        did = True
                        bank = agent._ahead
                        bank[0] += now  # (the round of its last cycle run ahead)
                        self._away(i, bank[0])
                        continue
                except Exception as exc:  # a fault of the engine's own: said, and that agent's intention dropped
                    system._fault(agent, exc)
                    did = True
                if may_work(agent):  # (looked up each time: tests/test_asl_fast.py puts the general way there)
                    due.add(i)
                if system._stopped:
                    due.update(order[k:])
                    due.update(heap)
                    break
        finally:
            FUNCTION_CONTEXT.reset(token)
            self._at = -1
            heap.clear()
        return did


def run_alone(system: Any, rounds: Rounds, agent: Any, budget: int | None) -> tuple[int, bool]:
    """Rounds in which ``agent`` alone is due, run back to back (at most ``budget``): how many ran, and
    whether the last did something.

    Each is the round :meth:`Rounds.run_round` would run, a cycle of that agent,
    without the round's own bookkeeping: it stops before a round in which
    anything else may happen (another agent poked, a timer set, a message from
    outside) and after a cycle that did nothing or that stopped the system, so
    that the caller's loop takes over just where a round over every agent would be.
    """
    due = rounds._due
    heap = rounds._heap
    i = rounds._index[id(agent)]
    n = 0
    did = True
    token = FUNCTION_CONTEXT.set(agent)  # once for all these cycles, not once a cycle
    try:
        rounds._at = i
        due.clear()
        n, did, stays = run_cycles(agent, system, due, heap, budget)
        if stays is None:  # (the budget ran out)
            due.add(i)
        else:
            if stays:
                due.add(i)
            if heap and not system._stopped:  # agents after this one poked: their turns in this round
                did = rounds._run_heap(system, [], i, False) or did  # (no round number here: none run ahead)
    finally:
        FUNCTION_CONTEXT.reset(token)
        rounds._at = -1
        heap.clear()
    return n, did
