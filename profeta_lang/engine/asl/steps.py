"""Running a Jason intention: one step of its top intended means, clearing what ended, and waiting.

Part of :class:`~.agent.AslAgent` (a mixin). A step is one of
:mod:`.program`'s; ``if``, ``while`` and ``for`` push their bodies on the
intended means' steps, as Jason's do, so each of their rounds is a step too.
"""

from __future__ import annotations

from typing import Any, Iterator

from . import program as P
from .compiled import first_solution
from .intentions import (
    IM,
    SRC_SELF,
    Intention,
    IntentionDropped,
    PlanFailed,
    Suspend,
    _ForNext,
    _WhileAgain,
    fresh,
    plain,
    with_source,
)
from .solver import holds_once, solve
from .terms import (
    ArithmeticError_,
    PlanTerm,
    Struct,
    Var,
    deref,
    resolve,
    to_text,
)
from .unify import unify

__all__ = ["Steps"]


class Steps:
    """Steps, clearing and waiting of an :class:`~.agent.AslAgent`."""

    __slots__ = ()  # (the state is the agent's slots)

    # ------------------------------------------------------------ running a step

    def step(self, it: Intention) -> None:
        """Run one step of the intention's top intended means, then clear what ended; requeue it if it runs on."""
        im = it.stack[-1]
        self.current = it
        if im.todo:
            s = im.todo.pop()
            self.current_step = s
            if self.tracer is not None:
                self.tracer.step(self, it, im, s)
            try:
                fast = im.fast
                f = fast.get(id(s)) if fast is not None else None
                if f is not None and f[0] is s:  # the step's closure (fast_steps.py)
                    keep = f[1](self, it, im)
                else:
                    run = _RUN.get(type(s))
                    keep = run(self, it, im, s) if run is not None else self.run_step(it, im, s)
            except Exception as exc:  # (the hot cycle, hot.py, hands its step's exceptions to the same method)
                self.step_failed(it, im, s, exc)
                return
            if keep is False:
                return  # the intention waits for an event of its own (!g, ?g)
        stack = it.stack
        if stack and stack[-1].todo:  # (clear's first test, without the call)
            self.running.append(it)
            return
        self.clear(it)

    def step_failed(self, it: Intention, im: IM, s: Any, exc: Exception) -> None:
        """Step ``s`` of ``im`` raised ``exc``: the plan fails, the intention ends or waits, as the exception says."""
        if isinstance(exc, PlanFailed):
            if exc.span is None:
                exc.span = getattr(s, "span", None)
            im.todo.append(s)  # (for code/code_line of the failure event)
            self.fail(it, exc)
        elif isinstance(exc, IntentionDropped):
            it.stack.clear()
        elif isinstance(exc, Suspend):
            self._suspend(it, exc)
        else:
            im.todo.append(s)
            if isinstance(exc, ArithmeticError_):
                self.fail(it, PlanFailed("arithmetic_error", str(exc), getattr(s, "span", None)))
            elif isinstance(exc, RecursionError):
                self.fail(it, PlanFailed("recursion", "a rule or term recursed too deep", getattr(s, "span", None)))
            else:  # a fault of ours or of Python code called: the plan fails, the agent goes on
                self.fail(it, PlanFailed("internal_error", f"{type(exc).__name__}: {exc}", getattr(s, "span", None)))

    def clear(self, it: Intention) -> None:
        """Pop finished intended means, passing each goal's bindings back to the step that posted it (Jason's ClrInt)."""
        stack = it.stack
        while stack:
            top = stack[-1]
            if top.todo:
                self.running.append(it)
                return
            stack.pop()
            if self.tracer is not None and top.kind == "achieve" and top.op != "^":
                self.tracer.achieved(self, resolve(top.literal, top.env))
            if top.kind == "achieve" and top.op != "^" and self._meta_plans:  # a -!g plan's goal too, as Jason
                lit = resolve(top.literal, top.env)
                self.goal_state(lit, "achieved")
                self.goal_state(lit, "finished")
            if top.fail_base is not None:  # a -!g plan ended: drop the failed goal's means too
                del stack[top.fail_base:]
            if not stack:
                return
            caller = stack[-1]
            if caller.todo:
                s = caller.todo[-1]
                if top.kind == "belief" and type(s) in (P.AddBelief, P.DelBelief, P.Replace):
                    caller.todo.pop()  # the +b whose event this plan handled
                elif top.kind != "belief" and type(s) in (P.Achieve, P.Test):
                    caller.todo.pop()
                    lit = resolve(top.literal, top.env)
                    want = resolve(s.literal, caller.env)
                    e = unify(plain(want), plain(lit), caller.env)
                    if e is not None:
                        caller.env = e
        # the intention ended

    def run_step(self, it: Intention, im: IM, s: Any) -> bool | None:
        """Run step ``s``; False when the intention now waits for the event it posted."""
        run = _RUN.get(type(s))
        if run is None:
            raise PlanFailed("unknown_step", f"cannot run {s!r}")
        return run(self, it, im, s)

    def _run_internal(self, it: Intention, im: IM, s: Any) -> bool | None:
        env = im.env
        name = s.term.functor
        fn = self.runtime.agent_actions.get(name)
        if fn is not None:
            try:
                out = fn(self, it, im, s.term.args, env)
            except IndexError:  # it looked for an argument the call does not have
                raise _too_few(name) from None
            if out is not None:
                im.env = out
            return None
        for e in self.internal_solutions(s.term, env):
            im.env = e
            return None
        raise PlanFailed("ia_failed", f"internal action {name} failed")

    def _run_achieve(self, it: Intention, im: IM, s: Any) -> bool | None:
        env = im.env
        lit = s.literal
        if type(lit) is Struct and not lit.args and not lit.annots:  # !g: nothing to resolve or rename
            lit = Struct(lit.functor, (), (SRC_SELF,), lit.neg)
        else:
            lit = with_source(fresh(resolve(lit, env)), SRC_SELF)
        if type(lit) is Var:
            raise PlanFailed("ia_failed", "!X with X unbound")
        if s.new:
            self.post_goal(lit)
            return None
        im.todo.append(s)
        self.post_goal(lit, it)
        return False

    def _run_addbelief(self, it: Intention, im: IM, s: Any) -> bool | None:
        env = im.env
        lit = resolve(s.literal, env)
        if type(lit) is PlanTerm and type(lit.value) is P.Rule:  # +{ head :- body }: a rule
            self.add_rule(lit.value, at_start=s.where == "start")
            return None
        if type(lit) is not Struct:
            raise PlanFailed("wrong_arguments", f"+{to_text(lit)}: not a literal")
        if s.new_focus:  # ++b: its event is external, this intention goes on
            self.add_belief(with_source(lit, SRC_SELF), None, at_start=True)
            return None
        if self.add_belief(with_source(lit, SRC_SELF), it, at_start=s.where == "start"):
            im.todo.append(s)  # Jason's same focus: the intention waits for the +b event's plan
            return False
        return None

    def _run_delbelief(self, it: Intention, im: IM, s: Any) -> bool | None:
        env = im.env
        rule = resolve(s.literal, env)
        if type(rule) is PlanTerm and type(rule.value) is P.Rule:  # -{ head :- body }
            self.remove_rule(rule.value)
            return None
        lit = with_source(rule, SRC_SELF)
        e = self.del_belief(lit, env, None if s.new_focus else it)
        if e is not None:
            im.env = e
            if s.new_focus:
                return None
            im.todo.append(s)
            return False
        return None

    def _run_replace(self, it: Intention, im: IM, s: Any) -> bool | None:
        env = im.env
        lit = resolve(s.literal, env)
        self._remove_own(lit)  # Jason: one belief removed, its event external
        if self.add_belief(with_source(lit, SRC_SELF), it):
            im.todo.append(s)
            return False
        return None

    def _run_check(self, it: Intention, im: IM, s: Any) -> bool | None:
        env = im.env
        e = first_solution(self, im.plan, s.formula, env)
        if e is None:
            raise PlanFailed("constraint_failed", f"{to_text(resolve(s.formula, env))} does not hold")
        im.env = e
        return None

    def _run_test(self, it: Intention, im: IM, s: Any) -> bool | None:
        env = im.env
        lit = resolve(s.literal, env)
        e = holds_once(self, lit, env)
        if e is not None:
            im.env = e
            return None
        goal = fresh(with_source(lit, SRC_SELF))
        if self.has_relevant("+", "test", goal):
            im.todo.append(s)
            self.post_goal(goal, it, "test")
            return False
        raise PlanFailed("test_goal_failed", f"test goal ?{to_text(lit)} failed")

    def _run_if(self, it: Intention, im: IM, s: Any) -> bool | None:
        env = im.env
        for cond, body in s.branches:
            e = first_solution(self, im.plan, cond, env)
            if e is not None:
                im.env = e
                im.todo.extend(reversed(body))
                return None
        im.todo.extend(reversed(s.otherwise))
        return None

    def _run_while(self, it: Intention, im: IM, s: Any) -> bool | None:
        env = im.env
        return self._while(im, _WhileAgain(s, env))

    def _run_whileagain(self, it: Intention, im: IM, s: Any) -> bool | None:
        return self._while(im, s)

    def _run_for(self, it: Intention, im: IM, s: Any) -> bool | None:
        env = im.env
        return self._for(im, _ForNext(s, solve(self, s.condition, env), env))

    def _run_fornext(self, it: Intention, im: IM, s: Any) -> bool | None:
        return self._for(im, s)

    def _run_action(self, it: Intention, im: IM, s: Any) -> bool | None:
        env = im.env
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

    def _run_plangoal(self, it: Intention, im: IM, s: Any) -> bool | None:
        env = im.env
        term = deref(s.term, env)
        if type(term) is PlanTerm:
            im.todo.extend(reversed(tuple(getattr(term.value, "body", term.value))))
            return None
        return self.run_step(it, im, P.Action(term, s.span))

    def _remove_own(self, lit: Any) -> None:
        """``-+b``'s removal: the first belief of ``b``'s key that has ``source(self)`` loses it.

        What ``del_belief(b(_, ..., _)[source(self)], {})`` does, without its
        unifications: free arguments take any belief, and the belief base
        removes ``source(self)`` only from a belief that has it as it is.
        """
        if type(lit) is not Struct:
            free = Struct(lit.functor, tuple(Var("_") for _ in lit.args), (SRC_SELF,), lit.neg)
            self.del_belief(free, {})
            return
        removed = self.bb.remove_source_first(lit.key, SRC_SELF)
        if removed is not None:
            self._post("-", "belief", removed, None)

    def _while(self, im: IM, marker: _WhileAgain) -> None:
        e = first_solution(self, im.plan, marker.node.condition, marker.backup)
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
            try:
                yield from fn(self, lit.args, env)
            except IndexError:  # it looked for an argument the call does not have
                raise _too_few(name) from None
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
        if self.tracer is not None:
            self.tracer.wait(self, it, sus)
        it.waiting = sus
        self.waiting.append(it)
        if sus.condition is not None or sus.until is not None:
            self._timed.append((it, sus))
        if sus.pattern is not None:
            self._event_waits.add(it, sus, it.stack[-1].env, len(self.waiting))
        if self._meta_plans:  # Jason's intention listeners: the goal on top, why it waits
            if it.suspended_by_user:
                self._top_goal_state(it, "suspended", Struct("suspend_ia"))
            else:
                ms = sus.ms
                self._top_goal_state(it, "waiting", "" if ms is None else Struct("wait", (it.id,), (Struct("time", (ms,)),)))

    def _top_goal_state(self, it: Intention, state: str, reason: Any = "") -> None:
        top = it.stack[-1] if it.stack else None
        if top is not None and top.op == "+" and top.kind == "achieve":
            self.goal_state(resolve(top.literal, top.env), state, reason)

    def _wake_timed(self) -> None:
        timed = self._timed
        if not timed:
            return
        now = self.clock.now()
        self._timed = []
        for it, sus in timed:  # (in the order they began to wait, as in self.waiting)
            if it.waiting is not sus:
                continue  # woken, dropped or waiting for something else now
            self._timed.append((it, sus))  # (taken out again below when this wait ends)
            if sus.condition is not None and not it.suspended_by_user:
                im = it.stack[-1]
                e = holds_once(self, sus.condition, im.env)  # .wait(Condition): checked each cycle
                if e is not None:
                    self._wake(it, im, sus, e)
                    continue
            if sus is not None and sus.until is not None and now >= sus.until and it.suspended_by_user:
                if _plain_wait(sus):
                    # Jason's .wait(Ms) over while .suspend(G) holds it: it waits for .resume(G) alone now
                    it.waiting = Suspend(what="suspended")
                    self._top_goal_state(it, "suspended", Struct(f"suspended-{it.id}"))
                continue
            if sus is not None and sus.until is not None and now >= sus.until:
                self.waiting.remove(it)
                it.waiting = None
                im = it.stack[-1]
                if sus.on_timeout is not None:
                    try:
                        sus.on_timeout(im)
                    except PlanFailed as exc:
                        self.fail(it, exc)
                        continue
                if self._meta_plans:
                    self._top_goal_state(it, "executing")
                self.clear(it)

    def wake_on_event(self, op: str, kind: str, lit: Any) -> None:
        """An event happened: intentions waiting for one like it go on (``.wait("+b")``)."""
        if not self._event_waits:
            return
        for it, sus in self._event_waits.candidates(op, kind, lit):
            if it.waiting is not sus:  # (woken by an earlier one of these)
                continue
            im = it.stack[-1]
            e = unify(sus.pattern[2], lit, im.env)
            if e is not None:
                self._wake(it, im, sus, e)

    def _wake(self, it: Intention, im: IM, sus: Suspend, env: dict) -> None:
        """The wait of ``it`` is over, with bindings ``env``: it goes on."""
        im.env = env
        self.waiting.remove(it)
        it.waiting = None
        if sus.on_wake is not None:
            sus.on_wake(im)
        if self._meta_plans:
            self._top_goal_state(it, "executing")
        self.clear(it)

    def next_wake(self) -> float | None:
        """The earliest time a waiting intention wakes, or None."""
        times = [it.waiting.until for it in self.waiting if it.waiting is not None and it.waiting.until is not None
                 and (not it.suspended_by_user or _plain_wait(it.waiting))]  # (a suspended one's .wait(Ms) ends too)
        return min(times) if times else None


#: The method that runs each kind of step (one look-up, not a test per kind).
_RUN: dict = {
    P.Internal: Steps._run_internal,
    P.Achieve: Steps._run_achieve,
    P.AddBelief: Steps._run_addbelief,
    P.DelBelief: Steps._run_delbelief,
    P.Replace: Steps._run_replace,
    P.Check: Steps._run_check,
    P.Test: Steps._run_test,
    P.If: Steps._run_if,
    P.While: Steps._run_while,
    _WhileAgain: Steps._run_whileagain,
    P.For: Steps._run_for,
    _ForNext: Steps._run_fornext,
    P.Action: Steps._run_action,
    P.PlanGoal: Steps._run_plangoal,
}


def _plain_wait(sus: Suspend) -> bool:
    """A ``.wait(Ms)``: a time alone, nothing that ends it sooner or fails it."""
    return sus.on_timeout is None and sus.pattern is None and sus.condition is None and sus.reply is None


def _too_few(name: str) -> PlanFailed:
    """Jason's ``wrong_arguments`` failure for an internal action called with too few arguments."""
    return PlanFailed("wrong_arguments", f"The internal action '{name.lstrip('.')}' has not received the required "
                                         f"number of argument(s).")
