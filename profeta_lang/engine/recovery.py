"""What the PEM does to the intention stack when a plan fails, a goal is dropped
or a belief is retracted under its intentions (R09-R12).

:class:`Recovery` is mixed into :class:`~profeta_lang.engine.Engine`; it works
on the engine's IS (``_is``) and reports through ``_report`` / ``_emit``.
The helpers below say, in failure reports, what went wrong and where.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from ..core import ir
from ..core.errors import Severity
from ..core.faults import describe
from ..core.ir import TriggerKind
from ..core.trace import TraceKind
from .plans import CompiledPlan
from .queues import Q_ADD, Intention
from .rules import RuleDepthError
from .steps import Op

__all__ = ["Recovery", "describe", "step_label", "step_span", "code_span"]  # describe: from faults

_FAIL = TriggerKind.FAIL


class Recovery:
    """R09-R12 for :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    _is: list[Intention]
    _observers: tuple

    def _no_plan_for_goal(self, step: tuple, current: Intention, args: tuple) -> None:
        """R10: a goal step with no applicable plan is reported and the body goes on."""
        self._report(
            Severity.WARNING,
            f"no applicable plan for goal {ir.Atom(step[4], args)}; the plan goes on",
            step_span(current.plan, step),
        )

    def _guard_raised(self, plan: CompiledPlan, exc: BaseException) -> None:
        """R12: a raising guard makes its plan inapplicable; reported, selection goes on.

        So does a rule that recursed without end (R27), reported at the rule.
        """
        if isinstance(exc, RuleDepthError):
            where = f"in the context of the plan at {plan.plan.span}" if plan.plan.span else None
            self._report(Severity.ERROR, f"{exc.message}; plan skipped", exc.span,
                         hint=f"{exc.hint} ({where})" if where else exc.hint)
            return
        self._report(Severity.ERROR, f"guard raised {describe(exc)}; plan skipped", plan.plan.span, exc=exc)

    def _cancel_intentions(self, name: str, args: tuple, current: Intention) -> None:
        """R09: drop the intentions chosen by ``+b`` for this belief, except the running one (IS only: not waiting ones, R24)."""
        stack = self._is
        if not stack:
            return
        kept = [
            e
            for e in stack
            if e is current
            or e.trigger is None
            or e.trigger[0] is not Q_ADD
            or e.trigger[1] != name
            or e.trigger[2] != args
        ]
        if len(kept) != len(stack):
            if self._observers:
                self._emit(TraceKind.INTENTIONS_DROPPED, count=len(stack) - len(kept), reason=f"-{ir.Atom(name, args)}")
            stack[:] = kept

    def _drop_goal(self, name: str, args: tuple) -> None:
        """R11: pop IS down to the entry achieving the goal, then push a ``-goal`` plan.

        When IS does not achieve it, a waiting intention that does is dropped
        down to it instead, with the ``-goal`` plan pushed on what is left (R24).
        """
        stack = self._is
        goal = (name, args)
        for i in range(len(stack) - 1, -1, -1):
            if stack[i].goal == goal:
                if self._observers:
                    self._emit(TraceKind.INTENTIONS_DROPPED, count=len(stack) - i, reason=f"-{ir.Atom(name, args)}")
                del stack[i:]
                break
        else:
            if self._waiting is not None and self._drop_waiting_goal(name, args):
                return
        chosen = self._select(_FAIL, name, args)
        if chosen is not None:
            stack.append(chosen)

    def _fail(self, entry: Intention, step: tuple, message: str, exc: BaseException | None = None) -> None:
        """R12: the goal whose plan was running fails; ``-g`` is handled at once or propagates.

        The failure is reported once its fate is known: a failure some ``-g``
        plan takes over is reported as handled (the command line shows it
        only with ``-v``), one that clears IS as an error.
        """
        stack = self._is
        # Drop the failing entry and whatever is above it (if R07 has not popped it already).
        for i in range(len(stack) - 1, -1, -1):
            if stack[i] is entry:
                del stack[i:]
                break
        goal = entry.goal
        if goal is None:
            goal = self._pop_nearest_goal()
        where = step_span(entry.plan, step)
        suffix = f"; goal {ir.Atom(*goal)} fails" if goal else ""
        diag = self._diagnostic(Severity.ERROR, f"{message}{suffix}", where, exc)
        if self._observers:  # the trace shows the failure before the -g plan chosen for it
            self._emit(TraceKind.FAILURE, diagnostic=diag, goal=goal, plan=entry.plan.plan)
        handler = None
        while goal is not None:
            handler = self._select(_FAIL, goal[0], goal[1])
            if handler is not None:
                break
            goal = self._pop_nearest_goal()
        if handler is None:
            stack.clear()
        else:
            diag = dataclasses.replace(diag, handled=True)
        self._deliver(diag)
        if handler is not None:
            stack.append(handler)

    def _pop_nearest_goal(self) -> tuple | None:
        """Remove the nearest goal entry below the head (and all above it); its goal, or None."""
        stack = self._is
        for i in range(len(stack) - 1, -1, -1):
            if stack[i].goal is not None:
                goal = stack[i].goal
                del stack[i:]
                return goal
        return None


def step_label(step: tuple) -> str:
    """How a report names a compiled step: ``action move``, ``statement "..."``, ``step +b(X)``."""
    if step[0] == Op.ACTION:
        return f"action {step[1].atom.name}"
    if step[0] == Op.STATEMENT:
        return f"statement {step[1]}"
    return f"step {step[1]}"


def step_span(plan: CompiledPlan, step: tuple) -> ir.Span | None:
    """Where a compiled step is written (its plan's span when the step has none)."""
    node = step[1]
    span = getattr(node, "span", None)
    if span is None:
        atom = getattr(node, "atom", None)
        span = getattr(atom, "span", None)
    return span or plan.plan.span


def code_span(fn: Any) -> ir.Span | None:
    """Where a Python function (a sensor's ``sense``, say) is defined."""
    code = getattr(getattr(fn, "__func__", fn), "__code__", None)
    if code is None:
        return None
    return ir.Span(code.co_filename, code.co_firstlineno, 1)
