"""A lone intention's cycles, run back to back in one function while nothing else can happen.

:func:`.hot.run_cycles` runs a lone agent's cycles in a loop that, each
cycle, checks what may have come (messages, timers, other agents due) and
looks at every queue of the agent. When the agent has one intention and no
event, and each of its steps has a closure (:mod:`.fast_steps`), the cycles
that follow are known: each runs that intention's next step. :func:`run_lone`
runs them here, and when a step ``!g`` posts the intention's own goal, the
next cycle's take of that event too (the first applicable plan of its key,
its intended means pushed with Jason's tail call, and that cycle's step),
without the Event object, which nothing sees in between.

Before each cycle it checks what the loop's own tests would see: the budget,
anything from outside (a message, a timer, an agent due, a stop), and that
the next cycle is a hot one with only this intention in it (no other event,
intention, wait, goal-state event, ``[atomic]`` plan, tracer). Anything else,
and it hands back to the loop at that cycle's start, the intention where the
loop would have it. A take is done here only when it is certain to be the
loop's own: a goal event of this intention with ``source(self)`` alone, each
plan tried (up to the one that applies) with a generated choice
(:mod:`.plan_code`), no rules in the belief base (so a choice only reads
beliefs and compares), a non-``[atomic]`` plan applying, room on the stack.
Otherwise the event is queued for the loop, which chooses again and gets the
same plan (or says that none applies). What a cycle does, and in
which order, is the same either way (``tests/test_asl_lone.py`` runs programs
both ways and compares what they printed, each agent's cycles, beliefs, events
and intentions, after every number of cycles). A Ctrl-C in here leaves the
intention in running, where the loop holds it between two cycles, so that a
REPL's next ``run`` goes on with it.
"""

from __future__ import annotations

from typing import Any

from . import program as P
from .fast_steps import ACHIEVE, REPLACE
from .intentions import IM, SELF_ONLY, SRC_SELF, Intention, PlanFailed
from .terms import Struct

__all__ = ["ENABLED", "run_lone"]

#: False: the loop of hot.run_cycles runs every cycle (the tests compare both).
ENABLED = True

_ACHIEVE = P.Achieve
_new = object.__new__


def run_lone(agent: Any, system: Any, due: Any, heap: Any, limit: int | None, max_depth: int,
             entry_of: Any, failed: list | None = None) -> int:
    """Run the cycles of ``agent``'s one running intention (nothing else queued) while they can be run here; how many.

    ``limit``: the most cycles left in the caller's budget (None: no budget).
    ``entry_of(agent, key, literal)`` is :func:`.hot.hot_entry` (passed in: hot
    imports this module). 0: none was run, the intention is where it was.

    ``failed`` (a list): the cycles are run ahead of the agent's turns (:mod:`.ahead`, with ``due`` and
    ``heap`` empty): a step that fails is not told to the agent but put there, ``(it, im, step, exc)``,
    and it is the last cycle run. A goal's plan whose first step is not one of these cycles' own is
    taken here, its cycle not counted: the agent's turn for it runs that step, the event already taken
    (nothing can come between, and a take only reads the agent's own beliefs), so that every step run
    here stays one nobody else can see.
    """
    running = agent.running
    it: Intention = running.popleft()
    try:
        return _cycles(agent, it, system, due, heap, limit, max_depth, entry_of, failed)
    except BaseException:
        # Ctrl-C, or a fault of the engine's own, here: the loop holds the intention in running between two cycles,
        # so it is given back there, unless it is somewhere already (it waits for its event, or ended).
        if it.stack and it not in running and it not in agent.waiting and all(
                ev.intention is not it for ev in agent.events):
            running.append(it)
        raise


def _cycles(agent: Any, it: Intention, system: Any, due: Any, heap: Any, limit: int | None, max_depth: int,
            entry_of: Any, failed: list | None) -> int:
    """:func:`run_lone`'s cycles, ``it`` taken out of running."""
    events, running, chosen = agent.events, agent.running, agent._chosen
    stack = it.stack
    k = 0
    taken = False  # True: this cycle's event was taken here, its step comes next
    # What makes a cycle other than a hot one of this intention alone. A step's closure (fast_steps.py: =, -+, +, -,
    # !g, their general way too) may post events and, through goal states, goal-state events; it never makes a wait,
    # an [atomic] intention or a jag_sleeping plan: those are looked at once, here. What may come from outside (a
    # message, a stop, a timer, an agent poked, a tracer attached) is looked at before each cycle.
    if agent.waiting or agent._sleep_plans or agent._atomic is not None or agent.tracer is not None:
        running.appendleft(it)
        return 0
    im = stack[-1]  # (the top of the stack, kept here: only a take below or a closure's general way changes it)
    while True:
        if not taken:
            if limit is not None:
                if k >= limit:
                    break
                if k + 1 >= limit:  # (the loop's last cycle: none follows it at once, see hot.AT_ONCE)
                    agent._lone = None
            if (events or running or due or heap or agent._meta_events or agent.mailbox or agent.stopped
                    or system._stopped or system._timers or agent.tracer is not None):
                break
        todo = im.todo
        fast = im.fast
        if not todo or fast is None or (f := fast.get(id(s := todo[-1]))) is None:
            if taken:  # (this cycle's step, the general way: it requeues or clears the intention itself)
                agent.step(it)
                return k
            break
        if not taken:
            k += 1
            agent.cycles += 1
        taken = False
        todo.pop()
        agent.current = it
        agent.current_step = s
        keep = True
        queued = True
        spec = f[2]
        if spec is not None:  # the closure's usual case inline (its other cases: the closure, below)
            kind = spec[0]
            if kind is ACHIEVE:  # !g: the step back on the means, the goal's event not made (taken below, or made)
                if not agent._meta_plans:  # (the closure's own test: goal states go through post_goal)
                    todo.append(s)
                    keep = queued = False
                    lit = spec[1]
                    key = spec[2]
            elif kind is REPLACE and agent._lone is not None:  # -+b(X), no plan for -b, +b
                _, x, functor, neg, key, minus, plus = spec
                v = im.env.get(x)
                tv = type(v)
                cands = agent._candidates
                if (tv is int or tv is float or tv is str) and (p := cands.get(minus)) is not None and not p \
                        and (p := cands.get(plus)) is not None and not p \
                        and (bucket := agent.bb._by_key.get(key)) is not None and len(front := bucket.front) == 1 \
                        and not bucket.back:
                    for removed in front.values():
                        break
                    annots = removed.annots
                    if type(annots) is tuple and len(annots) == 1 and (annots[0] is SRC_SELF or annots[0] == SRC_SELF):
                        lit = _new(Struct)  # (as the closure makes it: fast_steps._replace)
                        lit.functor = functor
                        lit.args = vals = (v,)
                        lit.annots = SELF_ONLY
                        lit.neg = neg
                        lit._hash = None
                        del front[removed.args]
                        front[vals] = lit
                        keep = None  # (+b taken at once, as the closure does it: hot.AT_ONCE)
        if keep is True:
            try:
                keep = f[1](agent, it, im)
            except Exception as exc:  # (as Steps.step)
                if failed is None:
                    agent.step_failed(it, im, s, exc)
                else:
                    failed.append((it, im, s, exc))  # (told at the agent's turn for this cycle: ahead.py)
                return k
            if keep is not False:
                if not stack:
                    agent.clear(it)
                    return k
                im = stack[-1]
        if keep is not False:
            if im.todo:
                continue
            agent.clear(it)
            return k
        # The intention waits: for its own event (!g, or a belief event), or it failed. The next cycle's take of
        # a goal event it posted is done here when that is certain to be what the loop would do.
        if queued:  # (by the closure: the Event is in the queue)
            if len(events) != 1 or running:
                return k
            ev = events[0]
            key = ev.key
            lit = ev.literal
            if ev.intention is not it or key is None or key[1] != "achieve" or lit.annots is not SELF_ONLY:
                return k
        found = None
        late = False
        if not agent.rules and (limit is None or k < limit) and not (
                due or heap or agent._meta_events or agent.mailbox or agent.stopped or system._stopped
                or system._timers or agent.tracer is not None):
            entry = chosen.get(key)
            if entry is None:
                entry = entry_of(agent, key, lit)
            if entry is not False:
                for plan, choose, _match, _context, steps, atomic, body in entry[1]:
                    if choose is None:  # (a context of closures may run an internal action: the loop's to run, once)
                        break
                    try:
                        env = choose(agent, lit)  # (no rules: it reads beliefs and compares: the loop finds the same)
                    except (PlanFailed, RecursionError):
                        break
                    if env is False or env is None:
                        continue
                    if not atomic:
                        found = plan
                        # (ahead, a first step that is not one of these cycles': the take is made here, the
                        # cycle left to the agent's turn, where it runs that step, the take already made)
                        late = failed is not None and not (body and steps is not None and (
                            first := steps.get(id(body[-1]))) is not None and first[0] is body[-1])
                    break
        if found is not None:
            todo = im.todo
            tail = False
            if len(todo) == 1 and im.op == "+" and im.kind == "achieve" and im.fail_base is None:
                s = todo[0]  # (hot.HotCycle._take's tail call: the means ends with the !g that posted this event)
                tl = im.literal
                tail = (type(s) is _ACHIEVE and not s.new and type(tl) is Struct and tl.functor == lit.functor
                        and len(tl.args) == len(lit.args))
            if len(stack) - tail >= max_depth:
                found = None
        if found is None:  # (the loop's to take, or to say that no plan applies)
            if not queued:  # (the !g step's closure posts its event: the step, pushed back above, taken off again)
                im.todo.pop()
                f[1](agent, it, im)
            return k
        # The next cycle, from here: its event taken, then its step (at the top of the loop).
        # (late: the cycle is counted at the agent's turn, where _cycle, with no event left to take, runs the step)
        if not late and limit is not None and k + 1 >= limit:
            agent._lone = None
        if queued:
            events.popleft()
        if not late:
            k += 1
            agent.cycles += 1
        if tail:
            stack.pop()
        im = _new(IM)  # (as hot.run_cycles makes it)
        im.plan = found
        im.env = env
        im.todo = list(body)
        im.literal = lit
        im.op = "+"
        im.kind = "achieve"
        im.fail_base = None
        im.reply_to = None
        im.fast = steps
        im.atomic = atomic
        stack.append(im)
        if late:
            break
        taken = True
    running.append(it)  # (handed back where the loop holds it: alone in running)
    return k
