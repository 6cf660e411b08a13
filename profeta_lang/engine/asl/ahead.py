"""Agents that nobody can reach run their next private cycles ahead of their turns (R29's order kept where seen).

A system's agents take their cycles in rounds, one each, in order (R29). An
agent that no other agent can ever send to, and whose next cycles only touch
its own state (``=``, ``-+b``, ``+b``, ``-b``, ``!g`` with a plan chosen by a
generated choice: :mod:`.lone`'s cycles), would do in those cycles what it
does now: nothing of the others' can reach it in between, and nothing of its
own is seen by them. So at its turn such an agent runs up to :data:`LIMIT` of
those cycles at once, while its state is still in the CPU's caches, and
*banks* them (``agent._ahead``, ``[round, failure]``): it is left out of the
rounds whose cycles it ran (:class:`~.schedule.Rounds` counts them as rounds
in which it did something), comes back at the round of the last one, and its
next cycle, the one that may be seen (``.send``, ``.print``, ``.stopMAS`` ...),
comes at its own turn of its own round. A step of theirs that fails is told
(its failure event, or the agent's warning) at the turn of its cycle, not
before. What the agents print and send, and in which order, is then the
order of the rounds, step for step; so is each agent's count of cycles at
the end of a run. What differs is only when an agent's own state is read
from outside between two rounds: a run with a cycle budget (the REPL's
``run N``, the pytest plugin), a tracer, an environment or a gateway (``.pfa``
agents, other processes) runs every cycle at its turn; and
after another agent's ``.stopMAS`` an agent's beliefs may be up to
:data:`LIMIT` private cycles further on.

Nobody can reach an agent when no program of the system sends to it by name
and every ``.send`` names its receivers (atoms, strings, lists of them), no
program asks from it (the answer would come back), and none makes, kills or
broadcasts to agents, adds or removes plans, runs a body held in a variable
or calls an internal action that is not this project's own (:func:`sealed`); an
agent that reads the clock (``system.time``) runs at its turns too.
"""

from __future__ import annotations

from typing import Any

from . import actions, hot
from . import program as P
from .intentions import Event
from .lone import run_lone
from .stdlib.registry import REGISTRY
from .terms import Arith, Struct

__all__ = ["ENABLED", "LIMIT", "run_ahead", "sealed", "settle"]

#: False: every agent runs each cycle at its turn (the tests compare both ways).
ENABLED = True

#: The most cycles an agent runs ahead of its turn: what an agent may be ahead when another stops the system.
LIMIT = 32

#: Performatives whose receiver sends nothing back.
_ONE_WAY = frozenset({"tell", "untell", "achieve", "unachieve", "signal", "tellHow", "untellHow"})

#: Internal actions that reach other agents or change a plan library: no agent is sealed where one is used.
_OPENING = frozenset({".broadcast", ".create_agent", ".kill_agent", ".add_plan", ".remove_plan"})

#: Arithmetic functions that read the clock.
_CLOCKED = frozenset({"system.time"})

_PLAIN = (str, int, float, bool, type(None))


def _names(term: Any) -> list[str] | None:
    """The agent names a ``.send``'s receiver argument gives as written; None when they are not all written."""
    if type(term) is Struct and not term.args:
        return [term.functor]
    if type(term) is str:
        return [term]
    if type(term) is tuple:  # (a list of names; a list in it is not one)
        out: list[str] = []
        for item in term:
            names = None if type(item) is tuple else _names(item)
            if names is None:
                return None
            out += names
        return out
    return None


def _own(name: str) -> bool:
    """True for an internal action of this project's own (its table, or the registry with our function)."""
    if name in actions.STEP or name in actions.CONTEXT:
        return True
    ia = REGISTRY.get(name)
    return ia is not None and getattr(ia.fn, "__module__", "").startswith("profeta_lang.")


def _reach(roots: Any) -> tuple[bool, set[str], bool]:
    """What the terms under ``roots`` may do to others: (opens the system, names sent to, its agents at their
    turns: they ask, an answer comes back, or they read the clock)."""
    sent: set[str] = set()
    asks = False
    seen: set[int] = set()
    stack = [roots]
    while stack:
        o = stack.pop()
        t = type(o)
        if t in _PLAIN or id(o) in seen:
            continue
        seen.add(id(o))
        if t is tuple or t is list:
            stack.extend(o)
            continue
        if t is dict:
            stack.extend(o.values())
            continue
        if (t is P.Action or t is P.PlanGoal) and type(o.term) is not Struct:
            return True, sent, asks  # (a body held in a variable: anything may run)
        if t is Arith and o.op in _CLOCKED:
            asks = True  # (a reading of the clock: a recording keeps the readings' order, so at its turns)
        if t is Struct and o.functor.startswith("."):
            name = o.functor
            if name in _OPENING or not _own(name):
                return True, sent, asks
            if name == ".send":
                names = _names(o.args[0]) if o.args else None
                if names is None:
                    return True, sent, asks
                sent.update(names)
                perf = o.args[1] if len(o.args) > 1 else None
                if not (type(perf) is Struct and not perf.args and perf.functor in _ONE_WAY):
                    asks = True
        for cls in t.__mro__:
            for slot in getattr(cls, "__slots__", ()):
                if not slot.startswith("__"):
                    stack.append(getattr(o, slot, None))
    return False, sent, asks


def sealed(agents: list) -> frozenset[int] | None:
    """The places (in ``agents``' order) of the agents nobody can reach; None when there are none."""
    if not agents:
        return None
    by_program: dict[int, tuple[bool, set[str], bool]] = {}
    sent: set[str] = set()
    askers: set[int] = set()
    for i, agent in enumerate(agents):
        program = agent.program
        own = len(agent.plans) != len(program.plans)  # (plans added since it started: its own to look at)
        key = id(agent) if own else id(program)
        found = by_program.get(key)
        if found is None:
            found = by_program[key] = _reach((agent.plans if own else program.plans, program.rules,
                                              program.beliefs, program.goals, agent.rules))
        opens, names, asks = found
        if opens:
            return None
        sent |= names
        if asks:
            askers.add(i)
    places = frozenset(i for i, agent in enumerate(agents) if agent.name not in sent and i not in askers)
    return places or None


def run_ahead(agent: Any, system: Any) -> bool:
    """After ``agent``'s turn: its next private cycles, up to :data:`LIMIT`, run now and banked; True when any ran.

    The agent has one running intention and no event, or no running intention and one event: that
    intention's own ``+b`` that no plan takes (a plan's ``+b``, whose intention waits for it). Its take
    is the next cycle's: made here, as :meth:`~.hot.HotCycle._take` makes it, that cycle's step is the
    first of :func:`.lone.run_lone`'s (or, when there is none, the agent's turn runs it).
    The bank is ``[how many, failure]``; the schedule makes the first the round of the last of them."""
    events, running = agent.events, agent.running
    taken = 0
    if events:
        if not _drops(agent, events[0]):
            return False
        hot.goes_on(agent, events.popleft().intention)  # (what _take does with a belief event no plan takes)
        if not running:  # (the intention ended: that cycle was the take alone)
            agent.cycles += 1
            taken = 1
    k = 0
    if running:
        failed: list = []
        agent._lone = ((), (), system)  # (its next cycle follows its last: see hot.AT_ONCE, fast_steps' -+b)
        try:
            k = run_lone(agent, system, (), (), LIMIT, hot.MAX_DEPTH, hot.hot_entry, failed)
        finally:
            agent._lone = None
    if not k and not taken:
        return False
    agent._ahead = [k + taken, failed[0] if k and failed else None]
    return True


def _drops(agent: Any, ev: Any) -> bool:
    """True when taking ``ev``, the one event of an agent with no running intention, in a hot cycle only drops it:
    its intention's own ``+b``/``-b`` that no plan takes (nothing else of the cycle's: no message, wait, goal
    state, ``[atomic]`` plan, tracer)."""
    if (type(ev) is not Event or ev.kind != "belief" or type(lit := ev.literal) is not Struct
            or (it := ev.intention) is None or not it.stack or len(agent.events) != 1 or agent.running
            or agent._meta_events or agent.waiting or agent.mailbox or agent._sleep_plans
            or agent._atomic is not None or agent.tracer is not None or agent.stopped):
        return False
    key = ev.key
    plans = agent._candidates.get(key if key is not None else (ev.op, ev.kind, lit.functor, len(lit.args), lit.neg))
    if plans is None:
        plans = agent.candidates(ev.op, ev.kind, lit)
    return not plans


def settle(agent: Any) -> None:
    """The turn of the last cycle run ahead: a step that failed in it is told now, as at that cycle."""
    bank = agent._ahead
    agent._ahead = None
    if bank[1] is not None:
        it, im, s, exc = bank[1]
        agent.current = it
        agent.current_step = s
        agent.step_failed(it, im, s, exc)
