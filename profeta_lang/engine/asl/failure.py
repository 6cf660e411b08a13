"""A Jason plan that fails: the ``-!g`` event for the nearest goal with a failure plan, or the intention dropped.

Part of :class:`~.agent.AslAgent` (a mixin). The event's literal carries
Jason's annotations: ``error(Id)``, ``error_msg(M)``, ``code(Step)``,
``code_src(File)``, ``code_line(Line)``.
"""

from __future__ import annotations

from typing import Any

from .intentions import IM, Event, Intention, PlanFailed, step_term
from .solver import holds_once
from .terms import Struct, annot_list, resolve, to_text

__all__ = ["Failures"]


class Failures:
    """The failure handling of an :class:`~.agent.AslAgent`."""

    __slots__ = ()  # (the state is the agent's slots)

    # ------------------------------------------------------------ failure

    def fail(self, it: Intention, exc: PlanFailed, ev: Event | None = None) -> None:
        """The plan on top of ``it`` failed: post ``-!g`` for the nearest goal with a failure plan, or drop ``it``."""
        if self.tracer is not None:
            self.tracer.failure(self, it, exc, ev)
        stack = it.stack
        annots = self._error_annots(it, exc)
        goal = None  # the goal that failed, when not the top means' (an event that found no plan)
        if ev is not None and ev.kind == "achieve" and ev.op == "+":
            # the goal itself found no plan: its own -!g, if any, takes the failure
            lit = ev.literal
            flit = Struct(lit.functor, lit.args, annot_list(lit.annots) + annots, lit.neg) if type(lit) is Struct else lit
            if self.has_relevant("-", "achieve", flit):
                self._failed_states(it, exc, True, lit)
                self._push_failure(it, len(stack), flit, len(stack))
                return
            goal = lit
        # From the top down, as Jason's Intention.findEventForFailure: a failure in a failure plan goes on
        # below the goal it handles (that goal has failed once); a failure plan met lower down takes its
        # goal's failure again (Jason finds the -!g plan relevant to that means' own trigger).
        top = stack[-1] if stack else None
        k = top.fail_base - 1 if top is not None and top.fail_base is not None else len(stack) - 1
        while k >= 0:
            im = stack[k]
            if im.fail_base is not None and im is not top:
                k = im.fail_base
                continue
            k -= 1
            if im.op != "+" or im.kind != "achieve":
                continue
            lit = resolve(im.literal, im.env)
            if type(lit) is not Struct:
                continue
            flit = Struct(lit.functor, lit.args, annot_list(lit.annots) + annots, lit.neg)
            if self.has_relevant("-", "achieve", flit):
                self._failed_states(it, exc, True, goal)
                self._push_failure(it, k + 1, flit, k + 1)
                return
        self._failed_states(it, exc, False, goal)
        self._drop_failed(it, exc, ev)

    def fail_event(self, ev: Event, error: str, msg: str) -> bool:
        """An external ``+!g`` no plan takes: ``-!g[error(E), error_msg(M), code(g)]`` queued when a plan is
        relevant to it (Jason's generateGoalDeletionFromEvent); False when none is."""
        lit = ev.literal
        if type(lit) is not Struct:
            return False
        annots = (Struct("error", (Struct(error),)), Struct("error_msg", (msg,)), Struct("code", (lit,)))
        flit = Struct(lit.functor, lit.args, annot_list(lit.annots) + annots, lit.neg)
        if not self.has_relevant("-", "achieve", flit):
            return False
        self._failed_states(Intention(), PlanFailed(error, msg), True, lit)
        self.events.append(Event("-", "achieve", flit))
        return True

    def _failed_states(self, it: Intention, exc: PlanFailed, handled: bool, goal: Any = None) -> None:
        """Jason's goal states of a failure (generateGoalDeletion): the failed goal ``failed[reason(R)]``, then
        ``executing[reason(has_failure_plan)]`` when a -!g plan takes it, else ``finished``, and the goals below
        ``failed`` and ``finished``. The failed goal is the top means' (``goal``: the event's that found no plan)."""
        if not self._meta_plans:
            return
        below = [im for im in reversed(it.stack) if im.op == "+" and im.kind == "achieve"]
        if goal is None:
            top = it.stack[-1] if it.stack else None
            if top is None or top.kind != "achieve":
                return
            goal = resolve(top.literal, top.env)
            below = [im for im in below if im is not top]
        self.goal_state(goal, "failed", _REASONS.get(exc.error, Struct("ia_failed")))
        if handled:
            self.goal_state(goal, "executing", Struct("has_failure_plan"))
            return
        self.goal_state(goal, "finished")
        for im in below:
            lit = resolve(im.literal, im.env)
            self.goal_state(lit, "failed")
            self.goal_state(lit, "finished")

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
            if self.tracer is not None:
                self.tracer.plan(self, "-!" + to_text(flit), plan, env, it)
            self.running.append(it)
            return
        self._drop_failed(it, PlanFailed("no_applicable", "no applicable failure plan for -!" + to_text(flit)), None)

    def _drop_failed(self, it: Intention, exc: PlanFailed, ev: Event | None) -> None:
        if self.tracer is not None:
            self.tracer.dropped(self, it, "no failure plan")
        root = it.stack[0] if it.stack else None
        if root is not None and root.reply_to is not None:  # an askOne its +? plan could not answer: false
            msg, system = root.reply_to
            system.reply_false(self, msg)
            it.stack.clear()
            return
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
        annots.append(Struct("error_msg", (exc.msg,)))
        top = it.stack[-1] if it.stack else None
        if top is not None and top.todo:
            s = top.todo[-1]
            code = step_term(s, top.env)
            if code is not None:
                annots.append(Struct("code", (code,)))
        span = exc.span
        if span is not None:
            # Jason names the agent's own file, also for a step of a file it includes.
            annots.append(Struct("code_src", (_url(self.program.path or span.file),)))
            annots.append(Struct("code_line", (span.line,)))
        return tuple(annots)


#: The ``reason`` of a goal's ``failed`` state: Jason's for each failure (an internal action's: ``ia_failed``).
_REASONS = {e: Struct(e) for e in ("action_failed", "constraint_failed", "test_goal_failed", "ask_failed",
                                   "wait_timeout", "deadline_reached")}
_REASONS.update(no_relevant=Struct("no_relevant_plan"), no_applicable=Struct("no_applicable_plan"))


def _url(path: str) -> str:
    """A source as Jason names it in ``code_src``: ``file:`` and the path as given."""
    return path if ":" in path.split("/")[0] else "file:" + str(path)
