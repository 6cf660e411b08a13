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
"""

from __future__ import annotations

from typing import Any

from .compiled import compiled
from .intentions import IM, SRC_SELF, Event, Intention, PlanFailed, hard_deadline, tail_call
from .terms import Struct, to_text

__all__ = ["HotCycle", "MAX_DEPTH"]

#: The most intended means an intention may hold: a deeper one is dropped, not left to take all memory.
MAX_DEPTH = 100_000

#: False: every cycle goes the general way (the tests compare both).
ENABLED = True


class HotCycle:
    """The hot path of an :class:`~.agent.AslAgent`'s cycle (``_cycle``); ``_full_cycle`` is the general one."""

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
        if not todo or fast is None or self.tracer is not None:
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
        applicable plan of a goal, without the general method's calls; anything else, that method."""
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
                top = it.stack[-1]
                todo = top.todo
                if todo:
                    todo.pop()
                if todo:
                    self.running.append(it)
                else:
                    self.clear(it)
            return
        if ev.op != "+" or ev.kind != "achieve" or self._meta_plans:
            self.handle_event(ev)
            return
        annots = lit.annots
        if annots and not (type(annots) is tuple and len(annots) == 1 and annots[0] is SRC_SELF) \
                and hard_deadline(lit) is not None:
            self.handle_event(ev)
            return
        made = self._compiled
        relevant = False
        for plan in plans:
            cp = made.get(plan) or compiled(self, plan)
            if cp is None:  # (compiled plans switched off: the general method)
                self.handle_event(ev)
                return
            env = cp.match(lit)
            if env is None:
                continue
            relevant = True
            if cp.context is not None:
                try:
                    env = cp.context(self, env)
                except PlanFailed as exc:  # (as handle_event says it)
                    self.runtime.log(self, f"error in the context of plan {to_text(plan.label)}: {exc.msg or exc.error}")
                    env = None
                except RecursionError:
                    self.runtime.log(self, f"the context of plan {to_text(plan.label)} recurses too deep")
                    env = None
                if env is None:
                    continue
            it = ev.intention
            if it is None:
                it = Intention()
            stack = it.stack
            if stack:
                top = stack[-1]
                if len(top.todo) == 1 and top.op == "+" and top.kind == "achieve":  # (tail_call's first test)
                    tail_call(stack, lit)
                if len(stack) >= MAX_DEPTH:
                    self.drop_too_deep(it)
                    return
            im = IM(plan, env, lit, "+", "achieve", cp.atomic)
            if cp.steps:
                im.fast = cp.steps
            stack.append(im)
            if cp.atomic:
                self._atomic = it
            self.running.append(it)
            return
        if not relevant:
            self._no_plan(ev, "no_relevant", "Found a goal for which there is no relevant plan:")
        else:
            self._no_plan(ev, "no_applicable", "Found a goal for which there is no applicable plan:")
