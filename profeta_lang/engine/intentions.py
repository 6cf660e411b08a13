"""Running the intentions (R01 step 3, R07-R14, R18, R19): chunks of steps, failures, actions, the watchdog."""

from __future__ import annotations

import copy
import dataclasses
import time
from typing import Any

from ..core import ir
from ..core.errors import PlanFailure, Severity
from ..core.faults import describe, safe_str
from ..core.ir import BeliefKind, TriggerKind
from ..core.trace import TraceKind
from .queues import Intention
from .recovery import step_label
from .steps import Unground
from .workers import IN_ACTION

__all__ = ["Intentions"]

_ADD = TriggerKind.ADD
_REACTOR = BeliefKind.REACTOR


class Intentions:
    """R01 (3), R07-R14, R18 and R19 for :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    def _run_intentions(self) -> None:
        """R01 (3): the rest of a cycle's run of IS, after its first chunk of 256 steps, until IS is empty (R07-R14).

        :meth:`_cycle` runs the first chunk itself (one call fewer a cycle:
        few cycles need more), and calls this when intentions are left.
        Every 256 steps the engine looks up from the intentions (R18, R21):
        it leaves the cycle when asked to stop, when the run's wall-clock
        limit has passed, or when the watchdog's budgets are spent.
        """
        stack = self._is
        chunks = 1
        while not self._look_up(chunks) and stack and self._run_steps(256):
            chunks += 1
            if not stack:
                return

    def _look_up(self, chunks: int) -> bool:
        """Between two chunks of steps: True when the cycle must end here (R18, R21)."""
        if self._stopping or self._halted:
            return True
        now = time.monotonic()
        if chunks == 1:
            self._long_cycle = [now, {}]  # when this cycle's running began (near enough), its plans seen
            return False
        began, seen = self._long_cycle
        head = self._is[-1].plan
        seen[head] = seen.get(head, 0) + 1  # a sample of what loops, for the report
        if self._wall_end is not None and now >= self._wall_end:
            return True
        steps = chunks * 256
        over_steps = self.cycle_step_limit is not None and steps >= self.cycle_step_limit
        over_time = self.cycle_time_limit is not None and now - began >= self.cycle_time_limit
        if over_steps or over_time:
            self._watchdog(steps, now - began, seen)
            return True
        return False

    def _watchdog(self, steps: int, seconds: float, seen: dict) -> None:
        """R18: a cycle ran past its budget: its intentions are dropped and the engine goes on."""
        limit = (f"{self.cycle_step_limit:,} steps" if self.cycle_step_limit is not None and steps >= self.cycle_step_limit
                 else f"{self.cycle_time_limit:g} s")
        loop = sorted(seen.items(), key=lambda kv: -kv[1])[:3]
        shape = "; ".join(f"{_plan_head(p.plan)} at {p.plan.span}" if p.plan.span else _plan_head(p.plan) for p, _ in loop)
        depth = len(self._is)
        if self._observers:
            self._emit(TraceKind.INTENTIONS_DROPPED, count=depth, reason="watchdog")
        head = self._is[-1].plan.plan if self._is else None
        self._is.clear()
        self._report(
            Severity.ERROR,
            f"watchdog: cycle {self.cycle} ran {steps:,} steps in {seconds:.2f} s without ending (limit: {limit}); "
            f"what loops: {shape or 'unknown'}; {depth} intention{'s' if depth != 1 else ''} dropped, the engine goes on",
            head.span if head is not None else None,
            hint="a plan that achieves its own goal (or re-fails the same way) never lets the cycle end: "
                 "no sensor is polled meanwhile; wait for an event (a sensor, a timer: after(S, \"name\")) instead",
        )

    def _run_steps(self, budget: int) -> bool:
        """Run about ``budget`` steps of IS; False when ``halt()`` ended the cycle.

        Each call of a plan's generated ``run`` (:mod:`~profeta_lang.engine.codegen`)
        runs the head intention's steps up to the end of its body, or until a
        step pushed an intention (R10, R11), failed (R12) or halted (R16); it
        returns how many steps it ran. The loop is cut into short calls
        because CPython (3.11) specialises a function's bytecode on entry: one
        call that ran a whole million-step recursion would run it
        unspecialised (measured: one loop instead of this one costs W1 3% more
        instructions).
        """
        stack = self._is
        while stack and budget > 0:
            current = stack[-1]
            run = current.plan.run  # an attribute, then a call: CPython specialises that (a slot is no method)
            budget -= run(self, current)
            if self._halted:  # R16: halt() abandons the rest of IS at once
                stack.clear()
                if self._observers:
                    self._emit(TraceKind.HALT)
                return False
        return True

    def _step_failed(self, current: Intention, step: tuple, exc: BaseException) -> None:
        """R12, R14: a step of ``current`` raised ``exc``; the failure, in plain words, fails its goal."""
        if isinstance(exc, Unground):
            msg = (
                f"argument {exc.position + 1} of {step[1]} is "
                + ("`_`" if exc.var == "_" else f'the unbound variable "{exc.var}"')
                + " (body arguments must be ground, R14)"
            )
            self._fail(current, step, msg)
        elif isinstance(exc, PlanFailure):
            self._fail(current, step, safe_str(exc) or "fail() called")
        else:
            self._fail(current, step, f"{step_label(step)} raised {describe(exc)}{_exit_hint(exc)}", exc)

    def _run_action(self, step: tuple, args: tuple) -> None:
        action = step[4]
        if step[5]:  # R19: an AsyncAction; the plan goes on at once
            if not self.clock.virtual:  # its own copy runs on a worker
                action = copy.copy(action)
                action._args = args
                action._engine = self
                self._submit_async(action, step)
                return
            action._args = args  # on a virtual clock it runs here, taking no time; it fails as on a worker
            action._engine = self
            active = getattr(IN_ACTION, "active", False)
            IN_ACTION.active = True
            try:
                action.execute()
            except KeyboardInterrupt:
                raise
            except BaseException as exc:  # noqa: BLE001
                self._async_failed(action, step, exc)
            finally:
                IN_ACTION.active = active
            return
        action._args = args
        action._engine = self
        if self._observers:  # input it sends is marked (see workers.IN_ACTION)
            IN_ACTION.active = True
            try:
                action.execute()
            finally:
                IN_ACTION.active = False
        else:
            action.execute()

    def _async_failed(self, action: Any, step: tuple, exc: BaseException) -> None:
        """R19: an AsyncAction failed; ``action_failed(Name, Args, Error)`` is raised at the next cycle.

        Called on the worker (real clock) or the engine thread (virtual clock):
        on every clock the plan has gone on, and the failure reaches the
        program as a reactor through the input queue (marked as an action's
        input, so a replay, which runs the action again, raises it again).
        """
        error = describe(exc)
        handled = bool(self._library.candidates(_ADD, "action_failed", 3, self.stage))
        diag = self._diagnostic(Severity.ERROR, f"async action {action.name} raised {error}{_exit_hint(exc)}",
                                step[1].atom.span, exc)
        if handled:
            diag = dataclasses.replace(diag, handled=True)
        if self._observers:
            self._emit(TraceKind.FAILURE, diagnostic=diag, goal=None, plan=None)
        self._deliver(diag)
        active = getattr(IN_ACTION, "active", False)
        IN_ACTION.active = True
        try:
            self.assert_belief(ir.Atom("action_failed", (action.name, tuple(action.args), error)), kind=_REACTOR)
        finally:
            IN_ACTION.active = active


def _plan_head(plan: ir.Plan) -> str:
    """A plan's trigger as the languages write it: ``+b(X)``, ``g(N)``, ``-g(N)``."""
    t = plan.trigger
    sign = {TriggerKind.ADD: "+", TriggerKind.DEL: "-", TriggerKind.ACHIEVE: "", TriggerKind.FAIL: "-"}[t.kind]
    return f"{sign}{t.atom}"


def _exit_hint(exc: BaseException) -> str:
    """What a report adds when user code tried to end the process (R12)."""
    if isinstance(exc, SystemExit):
        return " (an action or statement cannot end the program: it is a failure; halt(N) ends it)"
    if not isinstance(exc, Exception):
        return " (a BaseException, handled as a failure)"
    return ""
