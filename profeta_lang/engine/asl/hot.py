"""The Jason agent's reasoning cycle on its hot path: a cycle that has nothing but an event and an intention.

Part of :class:`~.agent.AslAgent` (a mixin). Most cycles of most programs
take one event and run one step of one intention, with no message, no goal
state, no wait, no environment, no ``[atomic]`` plan and no tracer. Such a
cycle is run here as one function, with what :meth:`~.agent.AslAgent.handle_event`,
:meth:`~.agent.AslAgent._no_plan` and :meth:`~.steps.Steps.step` do in that
case written inline (a Python call is what such a cycle costs most). Any other
cycle, and any event or step off that path, goes the general way
(``_full_cycle``, ``handle_event``, ``step``): what a cycle does, and in which
order, is the same either way (``tests/test_asl_fast.py`` runs programs both ways).
A lone agent's cycles (:func:`run_cycles`) take their events inline as well, the
candidate plans of an event's key and their closures found in one look-up
(:func:`hot_entry`); when one intention is left and no event, after a step
:mod:`.lone` knows, the cycles that follow run there, back to back.
"""

from __future__ import annotations

from typing import Any

from . import lone
from . import program as P
from .compiled import compiled
from .intentions import IM, SELF_ONLY, SRC_SELF, Event, Intention, PlanFailed, hard_deadline
from .plan_code import keyed
from .terms import Struct

__all__ = ["HotCycle", "MAX_DEPTH", "goes_on", "hot_entry", "run_cycles"]

#: The most intended means an intention may hold: a deeper one is dropped, not left to take all memory.
MAX_DEPTH = 100_000

_ACHIEVE = P.Achieve

#: False: every cycle goes the general way (the tests compare both).
ENABLED = True

#: False: run_cycles takes no event inline, each goes through HotCycle._take (the tests compare both).
INLINE = True

#: False: a belief event no plan takes is always posted, to be taken next cycle (the tests compare both).
#:
#: True: while :func:`run_cycles` runs a lone agent, ``-+b`` (fast_steps.py) whose ``+b`` no plan takes,
#: posted into an empty event queue, does not post it: the step ends there and its intention goes on at
#: once, at the end of ``running``. That is the same in every order one can see. Posted, the event would
#: be the first of the next cycle, which would take it before anything else and do only this with it:
#: drop it and put the intention at the end of ``running`` (no plan, no wait, no tracer, no goal states to
#: see it). Nothing comes between the step and that take: the step is a cycle's last act, and the agent's
#: next cycle follows at once (no agent due, no timer, no message, nothing stopped, cycles left in the
#: budget, no [atomic] intention, no jag_sleeping plans: the step checks all of those); no plan can come
#: for +b in between, and what a later step reads (.count, .desire, .intention) no longer holds the event
#: in both ways. So both ways run the same cycles, each with the same intention in the same place; the
#: event is only not made. Any of those conditions not met: the event is posted, as before.
AT_ONCE = True

new_im = object.__new__


class HotCycle:
    """The hot path of an :class:`~.agent.AslAgent`'s cycle (``_cycle``); ``_full_cycle`` is the general one."""

    # The state is AslAgent's slots; ``_lone`` is ``(due, heap, system)`` while :func:`run_cycles` runs
    # the agent alone with a next cycle to come (see AT_ONCE), else None.
    __slots__ = ()

    def _cycle(self: Any) -> bool:
        if (self._meta_events or self.waiting or self.mailbox or self._sleep_plans or self._atomic is not None
                or self.tracer is not None or not ENABLED or self.runtime.environment is not None):
            return self._full_cycle()
        self.cycles += 1
        did = False
        if self.events:
            self._take(self.events.popleft())
            did = True
            if self._atomic is not None:  # the plan just chosen is [atomic]: its intention runs first
                atomic = self._atomic_intention()
                if self.running:
                    it = self._select_intention(atomic)
                    if it is not None:
                        self.step(it)
                return True
        running = self.running
        if not running:
            return did or bool(self._meta_events)
        it = running.popleft()
        stack = it.stack
        im = stack[-1]
        todo = im.todo
        fast = im.fast
        if not todo or fast is None:
            self.step(it)
            return True
        s = todo[-1]
        f = fast.get(id(s))
        if f is None or f[0] is not s:
            self.step(it)
            return True
        todo.pop()
        self.current = it
        self.current_step = s
        try:
            keep = f[1](self, it, im)
        except Exception as exc:  # (as Steps.step)
            self.step_failed(it, im, s, exc)
            return True
        if keep is False:
            return True  # the intention waits for an event of its own (!g, ?g)
        if stack and stack[-1].todo:
            running.append(it)
        else:
            self.clear(it)
        return True

    def _take(self: Any, ev: Event) -> None:
        """:meth:`~.agent.AslAgent.handle_event` (no tracer): a belief event no plan takes, or the first
        applicable plan of a belief event or a goal ``+!g``, without the general method's calls; anything
        else (``-!g``, ``+?g``, a message, goal states, a deadline), that method."""
        lit = ev.literal
        if type(lit) is not Struct or type(ev) is not Event:
            self.handle_event(ev)
            return
        key = ev.key
        if key is None:
            key = (ev.op, ev.kind, lit.functor, len(lit.args), lit.neg)
        plans = self._candidates.get(key)
        if plans is None:
            plans = self.candidates(ev.op, ev.kind, lit)
        if not plans:
            if ev.kind != "belief":
                self.handle_event(ev)
                return
            it = ev.intention  # (what _no_plan does for a belief event: dropped; its intention goes on)
            if it is not None and it.stack:
                goes_on(self, it)
            return
        op, kind = ev.op, ev.kind
        goal = kind == "achieve"
        if goal:  # +!g: no goal states to post, no deadline to set (-!g, ^!g: the general method)
            if op != "+" or self._meta_plans:
                self.handle_event(ev)
                return
            annots = lit.annots
            if annots and annots is not SELF_ONLY and not (
                    type(annots) is tuple and len(annots) == 1 and annots[0] is SRC_SELF) \
                    and hard_deadline(lit) is not None:
                self.handle_event(ev)
                return
        elif kind != "belief":  # (+?g: the general method)
            self.handle_event(ev)
            return
        made = self._compiled
        relevant = False
        for plan in plans:
            cp = made.get(plan) or compiled(self, plan)
            if cp is None:  # (compiled plans switched off: the general method)
                self.handle_event(ev)
                return
            context = cp.context
            if cp.choose is not None:  # (the match, done by choose with the context: False when it fails)
                env, context = lit, cp.choose
            else:
                env = cp.match(lit)
                if env is None:
                    continue
            if context is not None:
                try:
                    env = context(self, env)
                except (PlanFailed, RecursionError) as exc:  # (as handle_event says it)
                    env = self.context_failed(plan, exc)
                if env is False:
                    continue
            relevant = True
            if env is None:
                continue
            it = ev.intention
            if it is None:
                it = Intention()
            stack = it.stack
            if stack:
                top = stack[-1]
                todo = top.todo
                if goal and len(todo) == 1 and top.op == "+" and top.kind == "achieve" and top.fail_base is None:
                    # tail_call(stack, lit), inline: the means ends with the !g that posted this event
                    step = todo[0]
                    tl = top.literal
                    if type(step) is _ACHIEVE and not step.new and type(tl) is Struct and tl.functor == lit.functor \
                            and len(tl.args) == len(lit.args):
                        stack.pop()
                if len(stack) >= MAX_DEPTH:
                    self.drop_too_deep(it)
                    return
            im = new_im(IM)  # (IM.__init__, with the plan's steps reversed once: as run_cycles makes it)
            im.plan = plan
            im.env = env
            im.todo = list(cp.body)
            im.literal = lit
            im.op = op
            im.kind = kind
            im.fail_base = None
            im.reply_to = None
            im.fast = cp.steps
            im.atomic = cp.atomic
            stack.append(im)
            if cp.atomic:
                self._atomic = it
            self.running.append(it)
            return
        self._none_applies(ev, relevant)


def goes_on(agent: Any, it: Intention) -> None:
    """What a belief event no plan takes leaves its intention (``it``, with a stack): the step that posted it
    done, and the intention on at the end of ``running``, or cleared when that was its last step."""
    todo = it.stack[-1].todo
    if todo:
        todo.pop()
    if todo:
        agent.running.append(it)
    else:
        agent.clear(it)


def hot_entry(agent: Any, key: tuple, lit: Struct) -> Any:
    """What :func:`run_cycles` needs to take an event of ``key`` inline, made once a key until a plan comes or
    goes (kept in ``agent._chosen``): ``(goal, plans)`` with each candidate plan as ``(plan, choose, match,
    context, steps, atomic, body)`` (its compiled closures, ``choose`` the one of plan_code.keyed, ``body``
    its steps last first), or False when an event of that key goes through :meth:`HotCycle._take` (``-!g``,
    ``+?g``, no plan for a goal, compiled plans switched off, goal states)."""
    op, kind = key[0], key[1]
    goal = kind == "achieve"
    entry: Any = False
    if (kind == "belief" or (goal and op == "+" and not agent._meta_plans)):
        plans = agent._candidates.get(key)
        if plans is None:
            plans = agent.candidates(op, kind, lit)
        made = []
        for plan in plans:
            cp = compiled(agent, plan)
            if cp is None:
                made = None
                break
            choose = keyed(cp.choose) if cp.choose is not None else None
            made.append((plan, choose, cp.match, cp.context, cp.steps, cp.atomic, cp.body))
        if made is not None and (made or not goal):
            entry = (goal, tuple(made))
    agent._chosen[key] = entry
    return entry


def run_cycles(agent: Any, system: Any, due: set, heap: list, budget: int | None) -> tuple[int, bool, bool | None]:
    """:func:`_run_cycles`, with ``agent._lone`` set while they run (see AT_ONCE)."""
    if AT_ONCE and ENABLED and agent.runtime.environment is None:
        agent._lone = (due, heap, system)
    try:
        return _run_cycles(agent, system, due, heap, budget)
    finally:
        agent._lone = None


def _run_cycles(agent: Any, system: Any, due: set, heap: list, budget: int | None) -> tuple[int, bool, bool | None]:
    """The cycles :func:`.schedule.run_alone` runs back to back for a lone agent, in one loop: ``(how many,
    whether the last did something, whether the agent may work on)``; the last is None when ``budget`` ran out.

    The loop stops after a cycle that did nothing, stopped the system, left the
    agent nothing to do, or after which anything else may happen (an agent or a
    timer due). Each cycle is :meth:`HotCycle._cycle` (the general one when it is
    not a hot one), written again inside the loop: the agent's queues and methods
    are read once, not once a cycle. An event whose key :func:`hot_entry` takes
    is taken here too (what :meth:`HotCycle._take` does, with the candidate plans
    and their closures found in one look-up): one function runs the whole cycle.
    """
    events, running, waiting, mailbox, meta = agent.events, agent.running, agent.waiting, agent.mailbox, \
        agent._meta_events  # (an agent's queues are never replaced)
    full, take, clear, step, fault = agent._full_cycle, agent._take, agent.clear, agent.step, system._fault
    chosen = agent._chosen  # (emptied, never replaced, when a plan comes or goes)
    n = 0
    did = True
    hint = None
    general = not ENABLED or agent.runtime.environment is not None  # (an environment is the system's from its start)
    # (`while True`: the loop's jump back is one that counts toward CPython 3.11 specialising this function's
    # bytecode, which a conditional jump back does not; called once a run, it would run unspecialised)
    while True:
        if budget is not None:
            if n >= budget:
                return n, did, None
            if n + 1 >= budget:  # (the last cycle of this loop: none follows it at once)
                agent._lone = None
        n += 1
        try:
            if (general or meta or waiting or mailbox or agent._sleep_plans or agent._atomic is not None
                    or agent.tracer is not None):
                did = full()
            else:
                agent.cycles += 1
                did = False
                if events:
                    did = True
                    ev = events.popleft()
                    key = ev.key  # (set only on a plain Event of a Struct, by fast_steps.py)
                    entry = chosen.get(key) if key is not None else False
                    if entry is None:
                        entry = hot_entry(agent, key, ev.literal)
                    if entry is False or not INLINE:
                        take(ev)
                    else:  # HotCycle._take, inline
                        goal, plans = entry
                        lit = ev.literal
                        if not plans:  # a belief event no plan takes: dropped, its intention goes on (goes_on, inline)
                            it = ev.intention
                            if it is not None and it.stack:
                                todo = it.stack[-1].todo
                                if todo:
                                    todo.pop()
                                if todo:
                                    running.append(it)
                                else:
                                    clear(it)
                        elif goal and (annots := lit.annots) and annots is not SELF_ONLY and not (
                                type(annots) is tuple and len(annots) == 1 and annots[0] is SRC_SELF) \
                                and hard_deadline(lit) is not None:  # (a deadline to set: the general method)
                            take(ev)
                        else:
                            relevant = False
                            for plan, choose, match, context, steps, atomic, body in plans:
                                if choose is None:  # (else the match, done by choose with the context)
                                    env = match(lit)
                                    if env is None:
                                        continue
                                try:
                                    if choose is not None:
                                        env = choose(agent, lit)  # (False: no match)
                                    elif context is not None:
                                        env = context(agent, env)
                                except (PlanFailed, RecursionError) as exc:  # (as handle_event says it)
                                    env = agent.context_failed(plan, exc)
                                if env is False:
                                    continue
                                relevant = True
                                if env is not None:
                                    break
                            else:
                                agent._none_applies(ev, relevant)
                                env = None
                            if env is not None:  # plan applies: its intended means on top of the event's intention
                                it = ev.intention
                                if it is None:
                                    it = Intention()
                                stack = it.stack
                                if stack:
                                    top = stack[-1]
                                    todo = top.todo
                                    if goal and len(todo) == 1 and top.op == "+" and top.kind == "achieve" \
                                            and top.fail_base is None:
                                        # tail_call(stack, lit), inline: the means ends with the !g that posted this
                                        s = todo[0]
                                        tl = top.literal
                                        if type(s) is _ACHIEVE and not s.new and type(tl) is Struct \
                                                and tl.functor == lit.functor and len(tl.args) == len(lit.args):
                                            stack.pop()
                                    if len(stack) >= MAX_DEPTH:
                                        agent.drop_too_deep(it)
                                        env = None
                                if env is not None:
                                    im = new_im(IM)  # (IM.__init__, with the plan's steps reversed once)
                                    im.plan = plan
                                    im.env = env
                                    im.todo = list(body)
                                    im.literal = lit
                                    im.op = ev.op
                                    im.kind = ev.kind
                                    im.fail_base = None
                                    im.reply_to = None
                                    im.fast = steps
                                    im.atomic = atomic
                                    stack.append(im)
                                    if atomic:
                                        agent._atomic = it
                                    running.append(it)
                    if agent._atomic is not None:  # (as _cycle: the [atomic] plan's intention runs first)
                        atomic = agent._atomic_intention()
                        if running:
                            it = agent._select_intention(atomic)
                            if it is not None:
                                step(it)
                        running = ()  # (this cycle's step is done)
                if running:
                    did = True
                    it = running.popleft()
                    stack = it.stack
                    im = stack[-1]
                    todo = im.todo
                    fast = im.fast
                    # (no check that f[0] is s: the dict holds each of its steps, so no other live object has its id)
                    if not todo or fast is None or (f := fast.get(id(s := todo[-1]))) is None:
                        step(it)
                    else:
                        todo.pop()
                        agent.current = it
                        agent.current_step = s
                        try:
                            keep = f[1](agent, it, im)
                            hint = f[2]  # (the lone kind of the step run last, if any: see below)
                        except Exception as exc:  # (as Steps.step)
                            agent.step_failed(it, im, s, exc)
                            keep = False
                        if keep is not False:  # (False: the intention waits for an event of its own, or failed)
                            if stack and stack[-1].todo:
                                running.append(it)
                            else:
                                clear(it)
                elif not did:
                    did = bool(meta)
                running = agent.running
        except Exception as exc:  # as run_round: said, and that agent's intention dropped
            fault(agent, exc)
            did = True
            running = agent.running
        if did and (events or running) and not due and not heap and not agent.stopped and not system._stopped \
                and not system._timers:
            if hint is None or events or len(running) != 1 or not lone.ENABLED:
                continue  # (the usual case of the test below, in fewer steps)
            # One intention and no event, after a count's kind of step (=, -+, !g: fast_steps.INCREMENT...), whose
            # cycles can most likely run back to back; a call there for one cycle would cost more than it saves.
            hint = None
            c0 = agent.cycles  # (each cycle run_lone runs counts one, as here)
            try:
                lone.run_lone(agent, system, due, heap, None if budget is None else budget - n, MAX_DEPTH, hot_entry)
            except Exception as exc:  # (as above)
                fault(agent, exc)
            if agent.cycles == c0:
                continue
            n += agent.cycles - c0
        stays = not agent.stopped and (events or running or mailbox or waiting or meta or agent._sleep_plans)
        if not stays or not did or due or heap or system._stopped or system._timers:
            return n, did, bool(stays)
