"""One Jason agent and its reasoning cycle (docs/semantics.md, "Jason's AgentSpeak").

A cycle, as Jason 3.3 runs one:

1. **sense**: the environment's percepts update the belief base (``source(percept)``),
   and one message is taken from the mailbox;
2. **deliberate**: the first event in the queue (first in, first out) is
   taken, its relevant plans found by unifying their triggers, the first
   applicable one (its context holds) chosen in source order, and its
   intended means pushed on the event's intention (or a new one);
3. **act**: the first intention in the queue runs **one** step of its top
   intended means, then goes to the back of the queue (round robin); an
   intention whose plan is ``[atomic]`` runs alone until that plan ends.

A step that fails fails the plan (Jason's ``error(...)`` annotations); the
nearest goal on the intention with a relevant ``-!g`` plan gets the event
``-!g[error(Id), error_msg(M), code(C), code_src(F), code_line(L)]``; with
none the intention is dropped.
"""

from __future__ import annotations

import itertools
from collections import deque
from typing import Any

from . import program as P
from .bb import BeliefBase
from .compiled import compiled
from .failure import Failures
from .hot import MAX_DEPTH, HotCycle
from .intentions import (
    IM,
    PERCEPT,
    SELF,
    SRC_PERCEPT,
    SRC_SELF,
    Event,
    Intention,
    PlanFailed,
    Suspend,
    fresh,
    hard_deadline,
    tail_call,
    with_annot,
    with_source,
)
from .library import Library
from .solver import holds_once
from .stdlib import JavaRandom
from .steps import Steps
from .terms import FUNCTION_CONTEXT, Struct, annot_list, resolve, to_text, variables
from .unify import unify
from .waits import EventWaits


__all__ = ["AslAgent", "Intention", "IM", "Event", "PlanFailed", "Suspend", "SELF", "PERCEPT"]


class AslAgent(HotCycle, Library, Steps, Failures):
    """A Jason agent: its belief base, rules, plans, events, intentions and mailbox; :meth:`cycle` runs one reasoning cycle.

    ``runtime`` is the system it lives in (:class:`~.mas.AslSystem`): it
    delivers messages, holds the clock and the environment, prints.
    """

    # Slots, not a __dict__: an agent has more attributes than CPython 3.11 shares the keys of (30), so
    # each agent's dict was a table of its own (1.6 KB), read at every attribute by a hint; slots are
    # 8 bytes each and read at a fixed offset (W2: 2,000 agents' state is walked every round).
    __slots__ = ("name", "tracer", "program", "runtime", "clock", "bb", "rules", "plans", "_index", "_compiled",
                 "_candidates", "_chosen", "_var_plans", "_meta_plans", "_sleep_plans", "sleeping", "events",
                 "running", "waiting", "_timed", "_event_waits", "suspended_events", "mailbox", "_seed", "_random",
                 "stopped", "cycles", "_label_ids", "_label_annots", "percepts", "_meta_events", "_atomic",
                 "current", "current_step", "user_kqml", "_lone", "_ahead", "namespace_props", "__weakref__")

    def __init__(self, name: str, program: P.AslProgram, runtime: Any, *, seed: int | None = None):
        self.name = name
        # tracer: an engine/asl/trace.AslTracer when the run is traced (each hook is one test of it)
        self.tracer = getattr(runtime, "tracer", None)
        self.user_kqml = False  # (Library: set by add_plan below)
        self._lone = None  # (HotCycle: while run_cycles runs this agent alone)
        self._ahead: list | None = None  # (ahead.py: cycles run ahead of its turns, and a failure to tell)
        self.namespace_props: dict | None = None  # .namespace_set_prop's table, made at its first use (meta.py)
        self.program = program
        self.runtime = runtime
        self.clock = runtime.clock
        self.bb = BeliefBase()
        self.rules: dict[tuple, list] = {}
        self.plans: list[P.Plan] = []
        self._index: dict[tuple, list[P.Plan]] = {}
        self._compiled: dict[P.Plan, Any] = {}  # plan -> its closures (compiled.py), made at its first use
        self._candidates: dict[tuple, tuple] = {}  # (op, kind, key) -> candidates(); emptied when a plan comes or goes
        self._chosen: dict[tuple, Any] = {}  # event key -> hot.hot_entry's plans and closures; emptied with _candidates
        self._var_plans: list[P.Plan] = []
        self._meta_plans = False  # some plan takes a goal's change of state (^!g[state(S)])
        self._sleep_plans = False  # some plan takes +jag_sleeping or +jag_awaking
        self.sleeping = False
        self.events: deque[Event] = deque()
        self.running: deque[Intention] = deque()
        self.waiting: list[Intention] = []
        # the waits a cycle must look at (a condition, a time), as (intention, its Suspend): the others end by an event
        self._timed: list[tuple[Intention, Suspend]] = []
        self._event_waits = EventWaits()  # the waits an event ends (.wait({+b})), by the event's key
        self.suspended_events: list[Event] = []  # events .suspend(G) took out of the queue, until .resume(G)
        self.mailbox: deque = deque()
        self._seed = seed
        self._random: JavaRandom | None = None  # made at its first draw (see random): 2.5 KB an agent, most never draw
        self.stopped = False
        self.cycles = 0
        # p__N for a plan with no label: numbered over the whole system, as Jason numbers them over its process
        self._label_ids = getattr(runtime, "label_ids", None) or itertools.count(1)
        self._label_annots = getattr(runtime, "label_annots", None)
        for rule in program.rules:
            self.add_rule(rule)
        for plan in program.plans:
            self.add_plan(plan)
        self.percepts: set = set()
        self._meta_events: list[Event] = []  # goal states of this cycle, first in the queue at the next
        self._atomic: Intention | None = None  # the intention an [atomic] plan runs in
        self.current: Intention | None = None  # the intention whose step runs now (.intention(..., current))
        self.current_step: Any = None

    @property
    def random(self) -> Any:
        """The agent's ``java.util.Random`` (``.random``, ``math.random``), made for the system's seed at its first draw."""
        if self._random is None:
            self._random = JavaRandom(self._seed)
        return self._random

    # ------------------------------------------------------------ set-up

    def start(self, extra_beliefs: tuple = (), extra_goals: tuple = ()) -> None:
        """Add the initial beliefs (each with its event) and post the initial goals, as Jason does at start."""
        for lit in list(self.program.beliefs) + list(extra_beliefs):  # in their order, as Jason keeps them
            self.add_belief(with_source(lit, SRC_SELF), None, at_start=False)
        for lit, _span in list(self.program.goals) + [(g, None) for g in extra_goals]:
            goal = with_source(fresh(lit), SRC_SELF)
            self.events.append(Event("+", "achieve", goal))
            self.goal_state(goal, "pending")

    # ------------------------------------------------------------ beliefs

    def add_belief(self, lit: Struct, intention: Intention | None, *, at_start: bool = True) -> bool:
        """Add ``lit``; True when the base changed. Its event goes to ``intention`` (Jason's same focus) or is external."""
        added = self.bb.add(lit, at_start=at_start)
        if added is None:
            return False
        self._post("+", "belief", added, intention)
        return True

    def del_belief(self, pattern: Struct, env: dict, intention: Intention | None = None) -> dict | None:
        """Remove the first belief ``pattern`` unifies with (its annotations from it); the bindings, or None."""
        args = resolve(pattern.args, env) if pattern.args else ()
        if not variables(args):  # its arguments known: one lookup, not a scan
            bel = self.bb.find(Struct(pattern.functor, args, (), pattern.neg))
            if bel is None:
                return None
            annots = pattern.annots
            if type(annots) is tuple and len(annots) == 1 and annots[0] is SRC_SELF and SRC_SELF in annot_list(bel.annots):
                # -b(known)[source(self)]: what the loop below does, without its unifications (which bind nothing here)
                removed = self.bb.remove(Struct(bel.functor, bel.args, (SRC_SELF,), bel.neg))
                if removed is not None:
                    self._post("-", "belief", removed, intention)
                    return env
                return None
            candidates = [bel]
        else:
            candidates = self.bb.candidates(pattern.key)
        for bel in candidates:
            e = env
            for p, v in zip(pattern.args, bel.args):
                e = unify(p, v, e)
                if e is None:
                    break
            else:
                annots = resolve(pattern.annots, e) if pattern.annots else ()
                e2 = e
                if annots:
                    from .unify import unify_annots

                    e2 = unify_annots(pattern.annots, bel.annots, e)
                    if e2 is None:
                        continue
                    annots = resolve(pattern.annots, e2)
                target = Struct(bel.functor, bel.args, tuple(annot_list(annots)), bel.neg)
                removed = self.bb.remove(target)
                if removed is not None:
                    self._post("-", "belief", removed, intention)
                    return e2
        return None

    def _post(self, op: str, kind: str, lit: Any, intention: Intention | None = None) -> None:
        """Queue an event, if some plan may react to it (Jason skips the others); wake who waits for it."""
        if self.tracer is not None:
            self.tracer.posted(self, op, kind, lit)
        if self.waiting:
            self.wake_on_event(op, kind, lit)
        if intention is not None or self.has_relevant(op, kind, lit):
            self.events.append(Event(op, kind, lit, intention))

    def post_goal(self, lit: Any, intention: Intention | None = None, kind: str = "achieve") -> None:
        """Queue ``+!lit`` (or ``+?lit``) for ``intention`` (None: a new one)."""
        if self.waiting:
            self.wake_on_event("+", kind, lit)
        self.events.append(Event("+", kind, lit, intention))
        if kind == "achieve" and self._meta_plans:
            self.goal_state(lit, "pending")

    def goal_state(self, lit: Any, state: str, reason: Any = "") -> None:
        """Jason's goal-state meta-event ``^!g[state(S)[reason(R)]]``, queued first at the next cycle, if a plan takes it."""
        if not self._meta_plans or type(lit) is not Struct:
            return
        annot = Struct("state", (Struct(state),), (Struct("reason", (reason,)),))
        meta = with_annot(lit, annot)
        if self.has_relevant("^", "achieve", meta):
            self._meta_events.append(Event("^", "achieve", meta))

    # ------------------------------------------------------------ the cycle

    def has_work(self) -> bool:
        """Something to do in the next cycle: an event, a message or a running intention."""
        return bool(self.events or self.running or self.mailbox or self._meta_events)

    def cycle(self) -> bool:
        """One reasoning cycle; True when it did something."""
        if self.stopped:
            return False
        token = FUNCTION_CONTEXT.set(self)  # math.random draws from this agent's generator
        try:
            return self._cycle()
        finally:
            FUNCTION_CONTEXT.reset(token)

    def solve(self, cond: Any, env: dict):
        """The solutions of a condition (for the library's ``.min``/``.max`` over a query)."""
        from .solver import solve

        return solve(self, cond, env)

    @property
    def parse_term(self):
        return self.runtime.parse_term

    def _full_cycle(self) -> bool:
        """A cycle the general way (:meth:`.hot.HotCycle._cycle` runs the usual ones)."""
        self.cycles += 1
        did = False
        if self._meta_events:  # Jason: goal states are taken before any other event, after the older goal states
            self._queue_meta_events()
        if self.waiting:
            self._wake_timed()
        if self.runtime.environment is not None:
            did = self.perceive() or did
        if self._sleep_plans:
            did = self._sleep_events() or did
        if self.mailbox:
            self.handle_message(self.mailbox.popleft())
            did = True
        atomic = self._atomic_intention() if self._atomic is not None else None
        if self.events:
            ev = self.events.popleft() if atomic is None else self._select_event(atomic)
            if ev is not None:
                self.handle_event(ev)
                did = True
                atomic = self._atomic_intention() if self._atomic is not None else None
        if self.running:
            it = self.running.popleft() if atomic is None else self._select_intention(atomic)
            if it is not None:
                self.step(it)
                did = True
        return did or bool(self._meta_events)  # (goal states of a wake: a cycle more to take them)

    def _queue_meta_events(self) -> None:
        """This cycle's goal states into the queue: first, but behind those still there (Jason's insertMetaEvent)."""
        events, pos = self.events, 0
        for ev in events:
            if ev.op != "^":
                break
            pos += 1
        if pos == 0:
            events.extendleft(reversed(self._meta_events))
        else:
            for k, ev in enumerate(self._meta_events):
                events.insert(pos + k, ev)
        self._meta_events.clear()

    def _sleep_events(self) -> bool:
        """Jason's ``+jag_sleeping`` when the agent has nothing to do, ``+jag_awaking`` when it has again."""
        idle = not (self.events or self.running or self.mailbox)
        if idle == self.sleeping:
            return False
        self.sleeping = idle
        self.events.append(Event("+", "belief", Struct("jag_sleeping" if idle else "jag_awaking")))
        return True

    def _atomic_intention(self) -> Intention | None:
        """The intention running an ``[atomic]`` plan, if any (remembered: the queues may be long)."""
        it = self._atomic
        if it is not None and it.stack and it.atomic:
            return it
        self._atomic = None
        return None

    def _select_event(self, atomic: Intention | None) -> Event | None:
        if atomic is None:
            return self.events.popleft()
        if atomic in self.running:  # it runs, so no event of its own waits (and no other may be taken)
            return None
        # An intention waits for one event of its own at a time, usually the newest: look from the back.
        for i in range(len(self.events) - 1, -1, -1):
            if self.events[i].intention is atomic:
                ev = self.events[i]
                del self.events[i]
                return ev
        return None

    def _select_intention(self, atomic: Intention | None) -> Intention | None:
        if atomic is None:
            return self.running.popleft()
        try:
            self.running.remove(atomic)
        except ValueError:
            return None
        return atomic

    def perceive(self) -> bool:
        """Bring the belief base in line with the environment's percepts for this agent (``source(percept)``)."""
        now = set(self.runtime.environment.percepts_for(self.name))
        if now == self.percepts:
            return False
        for lit in self.percepts - now:
            self.bb.remove(with_source(lit, SRC_PERCEPT, replace=True))
            self._post("-", "belief", with_source(lit, SRC_PERCEPT, replace=True))
        for lit in [p for p in self.runtime.environment.percepts_list(self.name) if p not in self.percepts]:
            self.add_belief(with_source(lit, SRC_PERCEPT, replace=True), None)
        self.percepts = now
        return True

    # ------------------------------------------------------------ events and plans

    def handle_event(self, ev: Event) -> None:
        """Choose a plan for ``ev`` and push it (R-J3: the first applicable in source order)."""
        if self.tracer is not None:
            self.tracer.event(self, ev)
        lit = ev.literal
        plans = self.candidates(ev.op, ev.kind, lit)
        if not plans:  # (a belief event raised by a step of an intention, that no plan takes: the usual case)
            self._no_plan(ev, "no_relevant", "Found a goal for which there is no relevant plan:")
            return
        relevant = False  # (each candidate's trigger unified as it comes: a unification changes nothing)
        made = self._compiled
        for plan in plans:
            cp = made.get(plan) or compiled(self, plan)
            env = cp.match(lit) if cp is not None else unify(plan.trigger.literal, lit, {})
            if env is None:
                continue
            relevant = True
            if plan.context is not None:
                try:
                    env = cp.context(self, env) if cp is not None else holds_once(self, plan.context, env)
                except (PlanFailed, RecursionError) as exc:
                    env = self.context_failed(plan, exc)
                if env is None:
                    continue
            im = IM(plan, env, lit, ev.op, ev.kind, cp.atomic if cp is not None else None)
            if cp is not None and cp.steps:
                im.fast = cp.steps
            goal = ev.op == "+" and ev.kind == "achieve"
            if goal:
                if self._meta_plans:
                    self.goal_state(lit, "executing")
                annots = getattr(lit, "annots", ())
                only_source = type(annots) is tuple and len(annots) == 1 and annots[0] is SRC_SELF
                deadline = None if only_source or not annots else hard_deadline(lit)
                if deadline is not None:
                    self.runtime.call_at(self.clock.plus(self.clock.now(), deadline / 1000.0),
                                         lambda: self._deadline_reached(im))
            it = ev.intention
            if it is None:
                it = Intention()
            elif goal and it.stack:
                tail_call(it.stack, lit)
            if len(it.stack) >= MAX_DEPTH:  # (Jason would grow it until its heap is gone)
                self.drop_too_deep(it)
                return
            it.stack.append(im)
            if self.tracer is not None:
                self.tracer.plan(self, ev.text(), plan, env, it)
            if im.atomic:
                self._atomic = it
            self.running.append(it)
            return
        self._none_applies(ev, relevant)

    def context_failed(self, plan: Any, exc: BaseException) -> None:
        """Say that ``plan``'s context raised ``exc`` (a PlanFailed, or a RecursionError); None: the plan does not
        apply (the general cycle and both hot paths of hot.py say it so)."""
        if isinstance(exc, PlanFailed):
            self.runtime.log(self, f"error in the context of plan {to_text(plan.label)}: {exc.msg or exc.error}")
        else:
            self.runtime.log(self, f"the context of plan {to_text(plan.label)} recurses too deep")
        return None

    def _none_applies(self, ev: Event, relevant: bool) -> None:
        """No plan for ``ev`` applied: Jason's message says whether some was relevant (R-J3)."""
        if not relevant:
            self._no_plan(ev, "no_relevant", "Found a goal for which there is no relevant plan:")
        else:
            self._no_plan(ev, "no_applicable", "Found a goal for which there is no applicable plan:")

    def drop_too_deep(self, it: Intention) -> None:
        """``it`` holds :data:`.hot.MAX_DEPTH` intended means: it is dropped, said in the log."""
        self.runtime.log(self, f"the intention of {it.stack[0].trigger_text()} has {MAX_DEPTH:,} plans "
                               f"on its stack: it is dropped (a recursion or a failure that never ends?)")
        self.drop_intention(it)

    def _deadline_reached(self, im: IM) -> None:
        """``!g[hard_deadline(Ms)]`` not achieved in time: g fails there (``error(deadline_reached)``)."""
        for it in self.intentions():
            if im in it.stack:
                k = it.stack.index(im)
                del it.stack[k + 1:]
                im.todo.clear()
                self.detach(it)
                self.fail(it, PlanFailed("deadline_reached", "hard deadline reached for " + im.trigger_text()))
                return

    def _no_plan(self, ev: Event, error: str, says: str) -> None:
        """No plan for ``ev``: the goal fails (``says`` and the event, Jason's message); a belief event is dropped."""
        if type(ev) is not Event and getattr(ev, "msg", None) is not None:  # a message no plan of the agent's own
            # takes: Jason's default plan (a plain Event has no msg: no getattr that fails inside)
            self.runtime.default_plan(self, ev)
            return
        if self.tracer is not None:
            self.tracer.no_plan(self, ev, error)
        if ev.kind == "belief":
            it = ev.intention
            if it is not None and it.stack:  # the +b that raised it is done: its intention goes on
                top = it.stack[-1]
                if top.todo:
                    top.todo.pop()
                self.clear(it)
            return  # an external belief event no plan can take: dropped, as in Jason
        msg = says + " " + ev.text()
        if ev.intention is not None:
            self.fail(ev.intention, PlanFailed(error, msg), ev)
            return
        if ev.op == "+" and ev.kind == "achieve" and not self.fail_event(ev, error, msg):
            self.runtime.log(self, f"No fail event was generated for {ev.text()}")
            self.runtime.log(self, msg)

    # ------------------------------------------------------------ messages

    def handle_message(self, msg: Any) -> None:
        """Take one message (one a cycle), as Jason's default communication plans do."""
        if self.tracer is not None:
            self.tracer.receive(self, msg)
        self.runtime.handle_message(self, msg)

    # ------------------------------------------------------------ goals and intentions (for .desire, .drop_desire, ...)

    def intentions(self) -> list[Intention]:
        """Every intention, in Jason's order (Circumstance.getAllIntentions): the one stepping, those whose
        event is queued, then suspended with it, the waiting ones, the running ones."""
        seen: list[Intention] = []
        current = [self.current] if self.current is not None else []
        for it in current + [e.intention for e in self.events if e.intention is not None] + [
                e.intention for e in self.suspended_events if e.intention is not None] + self.waiting + list(self.running):
            if it not in seen and it.stack:
                seen.append(it)
        return seen

    def detach(self, it: Intention) -> None:
        """Take ``it`` out of the running and waiting queues, with the events it waits for."""
        if it in self.running:
            self.running.remove(it)
        if it in self.waiting:
            self.waiting.remove(it)
        for ev in list(self.events):
            if ev.intention is it:
                self.events.remove(ev)
        it.waiting = None

    def drop_intention(self, it: Intention) -> None:
        """``it`` ends here, whatever it was doing."""
        if self.tracer is not None and it.stack:
            self.tracer.dropped(self, it, "dropped")
        self.detach(it)
        it.stack.clear()

    def say(self, text: str) -> None:
        self.runtime.print(self, text)

