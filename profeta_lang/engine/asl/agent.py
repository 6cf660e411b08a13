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
import random
from collections import deque
from typing import Any, Callable, Iterator

from . import program as P
from .bb import BeliefBase
from .solver import holds_once, solve
from .terms import (
    PlanTerm, Struct, Var, annot_list, deref, is_ground, print_text, rename, resolve, source_annot, to_text,
    unify, variables, with_annot,
)

__all__ = ["AslAgent", "Intention", "IM", "Event", "PlanFailed", "Suspend", "SELF", "PERCEPT"]

SELF = Struct("self")
PERCEPT = Struct("percept")
_SRC_SELF = Struct("source", (SELF,))
_SRC_PERCEPT = Struct("source", (PERCEPT,))


class PlanFailed(Exception):
    """A step failed: ``error`` is Jason's error id (``ia_failed``, ``action_failed``, ...), ``msg`` its message."""

    def __init__(self, error: str, msg: str = "", span: Any = None):
        super().__init__(msg or error)
        self.error = error
        self.msg = msg
        self.span = span


class Suspend(Exception):
    """Raised by an internal action run as a step: the intention waits (``.wait``, ``.send(..., askOne, ..., A)``).

    ``until``: a time on the agent's clock; ``pattern``: a trigger ``(op, kind, literal)`` to wait for;
    ``reply``: a message id whose answer resumes it. ``on_wake(env, value) -> env`` binds what the wake brings.
    """

    def __init__(self, until: float | None = None, pattern: Any = None, reply: Any = None,
                 on_wake: Callable | None = None, on_timeout: Callable | None = None, what: str = ""):
        super().__init__(what)
        self.until = until
        self.pattern = pattern
        self.reply = reply
        self.on_wake = on_wake
        self.on_timeout = on_timeout
        self.what = what


class Event:
    """An event: ``op`` ``+``/``-``, ``kind`` ``belief``/``achieve``/``test``, its literal, and its intention (None: external)."""

    __slots__ = ("op", "kind", "literal", "intention")

    def __init__(self, op: str, kind: str, literal: Any, intention: "Intention | None" = None):
        self.op = op
        self.kind = kind
        self.literal = literal
        self.intention = intention

    def text(self) -> str:
        return self.op + {"belief": "", "achieve": "!", "test": "?"}[self.kind] + to_text(self.literal)


class IM:
    """An intended means: a plan, its bindings, the steps left (last first), and the literal it was chosen for."""

    __slots__ = ("plan", "env", "todo", "literal", "op", "kind", "fail_base", "atomic")

    def __init__(self, plan: P.Plan, env: dict, literal: Any, op: str, kind: str):
        self.plan = plan
        self.env = env
        self.todo = list(reversed(plan.body))
        self.literal = literal
        self.op = op
        self.kind = kind
        self.fail_base: int | None = None
        self.atomic = plan.label is not None and plan.has_annot("atomic")

    def trigger_text(self) -> str:
        return self.op + {"belief": "", "achieve": "!", "test": "?"}[self.kind] + to_text(resolve(self.literal, self.env))


class Intention:
    """A stack of intended means (the top last) and what it waits for, if anything."""

    __slots__ = ("id", "stack", "waiting", "suspended_by_user")

    _ids = itertools.count(1)

    def __init__(self) -> None:
        self.id = next(Intention._ids)
        self.stack: list[IM] = []
        self.waiting: Suspend | None = None
        self.suspended_by_user = False

    @property
    def atomic(self) -> bool:
        return any(im.atomic for im in self.stack)

    def top_literals(self) -> list:
        return [resolve(im.literal, im.env) for im in self.stack]


# markers for loops pushed on an IM's steps
class _WhileAgain:
    __slots__ = ("node", "backup")

    def __init__(self, node: P.While, backup: dict):
        self.node = node
        self.backup = backup


class _ForNext:
    __slots__ = ("node", "solutions", "backup")

    def __init__(self, node: P.For, solutions: Iterator[dict], backup: dict):
        self.node = node
        self.solutions = solutions
        self.backup = backup


class AslAgent:
    """A Jason agent: its belief base, rules, plans, events, intentions and mailbox; :meth:`cycle` runs one reasoning cycle.

    ``runtime`` is the system it lives in (:class:`~.mas.AslSystem`): it
    delivers messages, holds the clock and the environment, prints.
    """

    def __init__(self, name: str, program: P.AslProgram, runtime: Any, *, seed: int | None = None):
        self.name = name
        self.program = program
        self.runtime = runtime
        self.clock = runtime.clock
        self.bb = BeliefBase()
        self.rules: dict[tuple, list] = {}
        self.plans: list[P.Plan] = []
        self._index: dict[tuple, list[P.Plan]] = {}
        self._var_plans: list[P.Plan] = []
        self.events: deque[Event] = deque()
        self.running: deque[Intention] = deque()
        self.waiting: list[Intention] = []
        self.mailbox: deque = deque()
        self.random = random.Random(seed)
        self.stopped = False
        self.cycles = 0
        self._label_ids = itertools.count(1)
        for rule in program.rules:
            self.add_rule(rule)
        for plan in program.plans:
            self.add_plan(plan)
        self.percepts: set = set()

    # ------------------------------------------------------------ set-up

    def start(self, extra_beliefs: tuple = (), extra_goals: tuple = ()) -> None:
        """Add the initial beliefs (each with its event) and post the initial goals, as Jason does at start."""
        for lit in list(self.program.beliefs) + list(extra_beliefs):
            self.add_belief(_with_source(lit, _SRC_SELF), None)
        for lit, _span in list(self.program.goals) + [(g, None) for g in extra_goals]:
            self.events.append(Event("+", "achieve", _with_source(_fresh(lit), _SRC_SELF)))

    def add_rule(self, rule: P.Rule) -> None:
        head = rule.head
        self.rules.setdefault(head.key, []).append(rule)

    def add_plan(self, plan: P.Plan, *, at_start: bool = False) -> None:
        """Add a plan to the library (at the end, or first), labelled as Jason does when it has no label."""
        if plan.label is None:
            plan.label = Struct(f"l__{next(self._label_ids)}")
        lit = plan.trigger.literal
        if type(lit) is Var:
            (self._var_plans.insert(0, plan) if at_start else self._var_plans.append(plan))
        else:
            key = (plan.trigger.op, plan.trigger.kind, lit.functor, len(lit.args), lit.neg)
            bucket = self._index.setdefault(key, [])
            (bucket.insert(0, plan) if at_start else bucket.append(plan))
        (self.plans.insert(0, plan) if at_start else self.plans.append(plan))

    def remove_plan(self, label: str) -> bool:
        for plan in self.plans:
            if plan.label is not None and plan.label.functor == label:
                self.plans.remove(plan)
                for bucket in list(self._index.values()) + [self._var_plans]:
                    if plan in bucket:
                        bucket.remove(plan)
                return True
        return False

    def candidates(self, op: str, kind: str, lit: Any) -> list[P.Plan]:
        """The plans whose trigger may unify with the event, in library order."""
        if type(lit) is not Struct:
            return list(self._var_plans)
        found = self._index.get((op, kind, lit.functor, len(lit.args), lit.neg), ())
        if not self._var_plans:
            return list(found)
        var_plans = [p for p in self._var_plans if p.trigger.op == op and p.trigger.kind == kind]
        if not var_plans:
            return list(found)
        return [p for p in self.plans if p in found or p in var_plans]

    def relevant(self, op: str, kind: str, lit: Any) -> list[tuple[P.Plan, dict]]:
        """Each plan whose trigger unifies with the event's, with those bindings."""
        out = []
        for plan in self.candidates(op, kind, lit):
            env = unify(plan.trigger.literal, lit, {})
            if env is not None:
                out.append((plan, env))
        return out

    def has_relevant(self, op: str, kind: str, lit: Any) -> bool:
        return any(unify(p.trigger.literal, lit, {}) is not None for p in self.candidates(op, kind, lit))

    # ------------------------------------------------------------ beliefs

    def add_belief(self, lit: Struct, intention: Intention | None, *, at_start: bool = False) -> bool:
        added = self.bb.add(lit, at_start=at_start)
        if added is None:
            return False
        self._post("+", "belief", lit)
        return True

    def del_belief(self, pattern: Struct, env: dict) -> dict | None:
        """Remove the first belief ``pattern`` unifies with (its annotations from it); the bindings, or None."""
        for bel in self.bb.candidates(pattern.key):
            e = env
            for p, v in zip(pattern.args, bel.args):
                e = unify(p, v, e)
                if e is None:
                    break
            else:
                annots = resolve(pattern.annots, e) if pattern.annots else ()
                e2 = e
                if annots:
                    from .terms import unify_annots

                    e2 = unify_annots(pattern.annots, bel.annots, e)
                    if e2 is None:
                        continue
                    annots = resolve(pattern.annots, e2)
                target = Struct(bel.functor, bel.args, tuple(annot_list(annots)), bel.neg)
                removed = self.bb.remove(target)
                if removed is not None:
                    self._post("-", "belief", removed)
                    return e2
        return None

    def _post(self, op: str, kind: str, lit: Any, intention: Intention | None = None) -> None:
        """Queue an event, if some plan may react to it (Jason skips the others)."""
        if intention is not None or self.has_relevant(op, kind, lit):
            self.events.append(Event(op, kind, lit, intention))

    # ------------------------------------------------------------ the cycle

    def has_work(self) -> bool:
        """Something to do in the next cycle: an event, a message or a running intention."""
        return bool(self.events or self.running or self.mailbox)

    def cycle(self) -> bool:
        """One reasoning cycle; True when it did something."""
        if self.stopped:
            return False
        self.cycles += 1
        did = False
        self._wake_timed()
        if self.runtime.environment is not None:
            did = self.perceive() or did
        if self.mailbox:
            self.handle_message(self.mailbox.popleft())
            did = True
        atomic = self._atomic_intention()
        if self.events:
            ev = self._select_event(atomic)
            if ev is not None:
                self.handle_event(ev)
                did = True
                atomic = self._atomic_intention()
        if self.running:
            it = self._select_intention(atomic)
            if it is not None:
                self.step(it)
                did = True
        return did

    def _atomic_intention(self) -> Intention | None:
        for it in self.running:
            if it.atomic:
                return it
        for ev in self.events:
            if ev.intention is not None and ev.intention.atomic:
                return ev.intention
        for it in self.waiting:
            if it.atomic:
                return it
        return None

    def _select_event(self, atomic: Intention | None) -> Event | None:
        if atomic is None:
            return self.events.popleft()
        for i, ev in enumerate(self.events):
            if ev.intention is atomic:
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
            self.bb.remove(_with_source(lit, _SRC_PERCEPT, replace=True))
            self._post("-", "belief", _with_source(lit, _SRC_PERCEPT, replace=True))
        for lit in [p for p in self.runtime.environment.percepts_list(self.name) if p not in self.percepts]:
            self.add_belief(_with_source(lit, _SRC_PERCEPT, replace=True), None)
        self.percepts = now
        return True

    # ------------------------------------------------------------ events and plans

    def handle_event(self, ev: Event) -> None:
        """Choose a plan for ``ev`` and push it (R-J3: the first applicable in source order)."""
        relevant = self.relevant(ev.op, ev.kind, ev.literal)
        if not relevant:
            self._no_plan(ev, "no_relevant", "Found a goal for which there is no relevant plan:" + ev.text())
            return
        for plan, env in relevant:
            if plan.context is not None:
                try:
                    env = holds_once(self, plan.context, env)
                except PlanFailed as exc:
                    self.runtime.log(self, f"error in the context of plan {to_text(plan.label)}: {exc.msg or exc.error}")
                    env = None
                except RecursionError:
                    self.runtime.log(self, f"the context of plan {to_text(plan.label)} recurses too deep")
                    env = None
                if env is None:
                    continue
            im = IM(plan, env, ev.literal, ev.op, ev.kind)
            it = ev.intention
            if it is None:
                it = Intention()
            elif ev.op == "+" and ev.kind == "achieve" and it.stack:
                _tail_call(it.stack, ev.literal)
            it.stack.append(im)
            self.running.append(it)
            return
        self._no_plan(ev, "no_applicable", "Found a goal for which there is no applicable plan:" + ev.text())

    def _no_plan(self, ev: Event, error: str, msg: str) -> None:
        if ev.kind == "belief":
            return  # an external belief event no plan can take: dropped, as in Jason
        if ev.intention is not None:
            self.fail(ev.intention, PlanFailed(error, msg), ev)
            return
        if ev.op == "+" and ev.kind == "achieve":
            self.runtime.log(self, msg)

    # ------------------------------------------------------------ running a step

    def step(self, it: Intention) -> None:
        """Run one step of the intention's top intended means, then clear what ended; requeue it if it runs on."""
        im = it.stack[-1]
        if im.todo:
            s = im.todo.pop()
            try:
                keep = self.run_step(it, im, s)
            except PlanFailed as exc:
                if exc.span is None:
                    exc.span = getattr(s, "span", None)
                im.todo.append(s)  # (for code/code_line of the failure event)
                self.fail(it, exc)
                return
            except Suspend as sus:
                self._suspend(it, sus)
                return
            except RecursionError:
                im.todo.append(s)
                self.fail(it, PlanFailed("recursion", "a rule or term recursed too deep", getattr(s, "span", None)))
                return
            if keep is False:
                return  # the intention waits for an event of its own (!g, ?g)
        self.clear(it)

    def clear(self, it: Intention) -> None:
        """Pop finished intended means, passing each goal's bindings back to the step that posted it (Jason's ClrInt)."""
        stack = it.stack
        while stack:
            top = stack[-1]
            if top.todo:
                self.running.append(it)
                return
            stack.pop()
            if top.fail_base is not None:  # a -!g plan ended: drop the failed goal's means too
                del stack[top.fail_base:]
            if not stack:
                return
            caller = stack[-1]
            if caller.todo:
                s = caller.todo[-1]
                if type(s) in (P.Achieve, P.Test):
                    caller.todo.pop()
                    lit = resolve(top.literal, top.env)
                    want = resolve(s.literal, caller.env)
                    e = unify(_plain(want), _plain(lit), caller.env)
                    if e is not None:
                        caller.env = e
        # the intention ended

    def run_step(self, it: Intention, im: IM, s: Any) -> bool | None:
        """Run step ``s``; False when the intention now waits for the event it posted."""
        t = type(s)
        env = im.env
        if t is P.Internal:
            name = s.term.functor
            fn = self.runtime.agent_actions.get(name)
            if fn is not None:
                out = fn(self, it, im, s.term.args, env)
                if out is not None:
                    im.env = out
                return None
            for e in self.internal_solutions(s.term, env):
                im.env = e
                return None
            raise PlanFailed("ia_failed", f"internal action {name} failed")
        if t is P.Achieve:
            lit = _with_source(_fresh(resolve(s.literal, env)), _SRC_SELF)
            if type(lit) is Var:
                raise PlanFailed("ia_failed", "!X with X unbound")
            if s.new:
                self.events.append(Event("+", "achieve", lit))
                return None
            im.todo.append(s)
            self.events.append(Event("+", "achieve", lit, it))
            return False
        if t is P.AddBelief:
            lit = resolve(s.literal, env)
            if type(lit) is not Struct:
                raise PlanFailed("wrong_arguments", f"+{to_text(lit)}: not a literal")
            if not is_ground(Struct(lit.functor, lit.args)):
                raise PlanFailed("wrong_arguments", f"+{to_text(lit)}: a belief must be ground")
            self.add_belief(_with_source(lit, _SRC_SELF), it, at_start=s.where == "start")
            return None
        if t is P.DelBelief:
            lit = _with_source(resolve(s.literal, env), _SRC_SELF)
            e = self.del_belief(lit, env)
            if e is not None:
                im.env = e
            return None
        if t is P.Replace:
            lit = resolve(s.literal, env)
            free = Struct(lit.functor, tuple(Var("_") for _ in lit.args), (_SRC_SELF,), lit.neg)
            while self.del_belief(free, {}) is not None:
                pass
            self.add_belief(_with_source(lit, _SRC_SELF), it)
            return None
        if t is P.Check:
            e = holds_once(self, s.formula, env)
            if e is None:
                raise PlanFailed("constraint_failed", f"{to_text(resolve(s.formula, env))} does not hold")
            im.env = e
            return None
        if t is P.Test:
            lit = resolve(s.literal, env)
            e = holds_once(self, lit, env)
            if e is not None:
                im.env = e
                return None
            fresh = _fresh(_with_source(lit, _SRC_SELF))
            if self.has_relevant("+", "test", fresh):
                im.todo.append(s)
                self.events.append(Event("+", "test", fresh, it))
                return False
            raise PlanFailed("test_goal_failed", f"test goal ?{to_text(lit)} failed")
        if t is P.If:
            for cond, body in s.branches:
                e = holds_once(self, cond, env)
                if e is not None:
                    im.env = e
                    im.todo.extend(reversed(body))
                    return None
            im.todo.extend(reversed(s.otherwise))
            return None
        if t is P.While:
            return self._while(im, _WhileAgain(s, env))
        if t is _WhileAgain:
            return self._while(im, s)
        if t is P.For:
            return self._for(im, _ForNext(s, iter(list(solve(self, s.condition, env))), env))
        if t is _ForNext:
            return self._for(im, s)
        if t is P.Action:
            term = deref(s.term, env)
            if type(term) is PlanTerm:
                body = getattr(term.value, "body", term.value)
                im.todo.extend(reversed(tuple(body)))
                return None
            act = resolve(term, env)
            if type(act) is Struct and act.functor.startswith("."):
                return self.run_step(it, im, P.Internal(act, s.span))
            ok = self.runtime.act(self, act)
            if not ok:
                raise PlanFailed("action_failed", f"action {to_text(act)} failed")
            return None
        if t is P.PlanGoal:
            term = deref(s.term, env)
            if type(term) is PlanTerm:
                im.todo.extend(reversed(tuple(getattr(term.value, "body", term.value))))
                return None
            return self.run_step(it, im, P.Action(term, s.span))
        raise PlanFailed("unknown_step", f"cannot run {s!r}")

    def _while(self, im: IM, marker: _WhileAgain) -> None:
        e = holds_once(self, marker.node.condition, marker.backup)
        if e is None:
            im.env = marker.backup
            return None
        im.env = e
        im.todo.append(marker)
        im.todo.extend(reversed(marker.node.body))
        return None

    def _for(self, im: IM, marker: _ForNext) -> None:
        for e in marker.solutions:
            im.env = e
            im.todo.append(marker)
            im.todo.extend(reversed(marker.node.body))
            return None
        im.env = marker.backup
        return None

    def internal_solutions(self, lit: Struct, env: dict) -> Iterator[dict]:
        """The solutions of an internal action's literal (in a context, or as a step)."""
        name = lit.functor
        fn = self.runtime.context_actions.get(name)
        if fn is not None:
            yield from fn(self, lit.args, env)
            return
        fn = self.runtime.stdlib.get(name)
        if fn is None:
            raise PlanFailed("unknown_internal_action", f"unknown internal action {name}")
        try:
            yield from fn(lit.args, env, self)
        except PlanFailed:
            raise
        except Exception as exc:  # the library's own errors (wrong arguments) fail the plan
            error = getattr(exc, "error", None) or "ia_failed"
            raise PlanFailed(str(error), f"{name}: {exc}") from None

    # ------------------------------------------------------------ waiting

    def _suspend(self, it: Intention, sus: Suspend) -> None:
        it.waiting = sus
        self.waiting.append(it)

    def _wake_timed(self) -> None:
        if not self.waiting:
            return
        now = self.clock.now()
        for it in list(self.waiting):
            sus = it.waiting
            if sus is not None and sus.until is not None and now >= sus.until and not it.suspended_by_user:
                self.waiting.remove(it)
                it.waiting = None
                im = it.stack[-1]
                if sus.on_timeout is not None:
                    try:
                        sus.on_timeout(im)
                    except PlanFailed as exc:
                        self.fail(it, exc)
                        continue
                self.clear(it)

    def wake_on_event(self, op: str, kind: str, lit: Any) -> None:
        """An event happened: intentions waiting for one like it go on (``.wait("+b")``)."""
        for it in list(self.waiting):
            sus = it.waiting
            if sus is None or sus.pattern is None:
                continue
            pop, pkind, plit = sus.pattern
            if pop != op or pkind != kind:
                continue
            im = it.stack[-1]
            e = unify(plit, lit, im.env)
            if e is None:
                continue
            im.env = e
            self.waiting.remove(it)
            it.waiting = None
            if sus.on_wake is not None:
                sus.on_wake(im)
            self.clear(it)

    def next_wake(self) -> float | None:
        """The earliest time a waiting intention wakes, or None."""
        times = [it.waiting.until for it in self.waiting if it.waiting is not None and it.waiting.until is not None
                 and not it.suspended_by_user]
        return min(times) if times else None

    # ------------------------------------------------------------ failure

    def fail(self, it: Intention, exc: PlanFailed, ev: Event | None = None) -> None:
        """The plan on top of ``it`` failed: post ``-!g`` for the nearest goal with a failure plan, or drop ``it``."""
        stack = it.stack
        annots = self._error_annots(it, exc)
        if ev is not None and ev.kind == "achieve" and ev.op == "+":
            # the goal itself found no plan: its own -!g, if any, takes the failure
            lit = ev.literal
            flit = Struct(lit.functor, lit.args, annot_list(lit.annots) + annots, lit.neg) if type(lit) is Struct else lit
            if self.has_relevant("-", "achieve", flit):
                self._push_failure(it, len(stack), flit, len(stack))
                return
        # Below a failure plan already running, only: its own goal has failed once.
        limit = min((im.fail_base for im in stack if im.fail_base is not None), default=len(stack))
        for k in range(min(limit, len(stack)) - 1, -1, -1):
            im = stack[k]
            if im.op != "+" or im.kind != "achieve":
                continue
            lit = resolve(im.literal, im.env)
            if type(lit) is not Struct:
                continue
            flit = Struct(lit.functor, lit.args, annot_list(lit.annots) + annots, lit.neg)
            if self.has_relevant("-", "achieve", flit):
                self._push_failure(it, k, flit, k)
                return
        self._drop_failed(it, exc, ev)

    def _push_failure(self, it: Intention, base: int, flit: Struct, k: int) -> None:
        relevant = self.relevant("-", "achieve", flit)
        for plan, env in relevant:
            if plan.context is not None:
                env = holds_once(self, plan.context, env)
                if env is None:
                    continue
            im = IM(plan, env, flit, "-", "achieve")
            im.fail_base = base
            it.stack.append(im)
            self.running.append(it)
            return
        self._drop_failed(it, PlanFailed("no_applicable", "no applicable failure plan for -!" + to_text(flit)), None)

    def _drop_failed(self, it: Intention, exc: PlanFailed, ev: Event | None) -> None:
        goal = it.stack[0].trigger_text() if it.stack else (ev.text() if ev is not None else "?")
        where = ""
        if exc.span is not None:
            where = f" ({exc.span.file}:{exc.span.line})"
        self.runtime.log(self, f"{exc.msg or exc.error}{where}")
        self.runtime.log(self, f"No failure event was generated for {goal}")
        it.stack.clear()
        if it in self.running:
            self.running.remove(it)

    def _error_annots(self, it: Intention, exc: PlanFailed) -> tuple:
        annots = [Struct("error", (Struct(exc.error),))]
        if exc.msg:
            annots.append(Struct("error_msg", (exc.msg,)))
        top = it.stack[-1] if it.stack else None
        if top is not None and top.todo:
            s = top.todo[-1]
            code = _step_term(s, top.env)
            if code is not None:
                annots.append(Struct("code", (code,)))
        span = exc.span
        if span is not None:
            annots.append(Struct("code_src", (str(span.file),)))
            annots.append(Struct("code_line", (span.line,)))
        return tuple(annots)

    # ------------------------------------------------------------ messages

    def handle_message(self, msg: Any) -> None:
        """Take one message (one a cycle), as Jason's default communication plans do."""
        self.runtime.handle_message(self, msg)

    # ------------------------------------------------------------ goals and intentions (for .desire, .drop_desire, ...)

    def intentions(self) -> list[Intention]:
        seen: list[Intention] = []
        for it in list(self.running) + self.waiting + [e.intention for e in self.events if e.intention is not None]:
            if it not in seen and it.stack:
                seen.append(it)
        return seen

    def drop_intention(self, it: Intention) -> None:
        if it in self.running:
            self.running.remove(it)
        if it in self.waiting:
            self.waiting.remove(it)
        for ev in list(self.events):
            if ev.intention is it:
                self.events.remove(ev)
        it.stack.clear()

    def say(self, text: str) -> None:
        self.runtime.print(self, text)


def _tail_call(stack: list, lit: Any) -> None:
    """Jason's tail recursion optimisation: ``+!g <- ...; !g.`` replaces its own intended means instead of growing the stack.

    The means on top ends with the ``!g`` that posted this event, of the same
    name and arity: it is popped, so a loop written as recursion runs in
    constant space. (Its bindings are not passed on: a goal's caller gets
    them from the last means of the chain.)
    """
    top = stack[-1]
    if top.op != "+" or top.kind != "achieve" or len(top.todo) != 1 or top.fail_base is not None:
        return
    step = top.todo[0]
    if type(step) is not P.Achieve or step.new:
        return
    tl = top.literal
    if type(tl) is not Struct or type(lit) is not Struct or tl.functor != lit.functor or len(tl.args) != len(lit.args):
        return
    stack.pop()


def _plain(t: Any) -> Any:
    """A goal's literal without annotations: a goal's bindings pass back through its arguments."""
    if type(t) is Struct and t.annots:
        return Struct(t.functor, t.args, (), t.neg)
    return t


def _with_source(lit: Any, src: Struct, *, replace: bool = False) -> Any:
    """``lit`` with ``src`` among its annotations, unless it names a source already."""
    if type(lit) is not Struct:
        return lit
    if not replace and source_annot(lit) is not None:
        return lit
    return with_annot(lit, src)


def _fresh(t: Any) -> Any:
    """``t`` with its free variables renamed apart, so that a plan chosen for it does not share them."""
    if not variables(t):
        return t
    return rename(t, {})


def _step_term(s: Any, env: dict) -> Any:
    """The step as a term, for ``code(...)``."""
    lit = getattr(s, "literal", None) or getattr(s, "term", None) or getattr(s, "formula", None)
    if lit is None:
        return None
    return resolve(lit, env)


def print_args(args: tuple, env: dict) -> str:
    """What ``.print`` writes for its arguments: their texts concatenated (strings without quotes)."""
    return "".join(print_text(resolve(a, env)) for a in args)
