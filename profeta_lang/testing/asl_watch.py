"""What an ``.asl`` run did, kept while it runs: the lines printed, the plans chosen, the goals achieved and failed.

:class:`AslWatch` hooks each agent of an
:class:`~profeta_lang.engine.asl.mas.AslSystem` (and those created later
with ``.create_agent``) at its instance, without changing the engine's
classes: the system's ``print`` (what ``.print`` writes), the agent's
``handle_event`` (the plan chosen for an event, or none), ``fail`` (the
goal whose plan failed, and the failure plan chosen) and ``goal_state``
(a goal achieved; the agent's goal-state bookkeeping is switched on for
it, which queues no event unless a ``^!g`` plan exists, as before).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["AslWatch", "Printed", "GoalOutcome", "AslPlanChoice", "goal_text", "plan_head"]


@dataclass(frozen=True)
class Printed:
    """A line an agent printed (``.print``): ``agent``, ``text`` (without ``[agent]``), the time."""

    agent: str
    text: str
    time: float

    def __str__(self) -> str:
        return f"[{self.agent}] {self.text}"


@dataclass(frozen=True)
class GoalOutcome:
    """A goal of ``agent`` that was ``achieved`` or ``failed`` at ``time``; ``goal`` without annotations: ``g(1)``."""

    agent: str
    goal: str
    state: str
    time: float


@dataclass(frozen=True)
class AslPlanChoice:
    """A plan chosen by ``agent`` for ``event``: its ``label`` (``p__3``), ``head`` (``+!g(X) : c``), ``at`` (``file:line``)."""

    agent: str
    label: str
    head: str
    at: str | None
    event: str
    time: float


def goal_text(lit: Any) -> str:
    """A goal as a test names it: the literal without its annotations (``g(1)``, not ``g(1)[source(self)]``)."""
    from ..engine.asl.terms import Struct, to_text

    if type(lit) is Struct and lit.annots:
        lit = Struct(lit.functor, lit.args, (), lit.neg)
    return to_text(lit)


def plan_head(plan: Any) -> str:
    """``+!g(X) : c(X)``: a plan's trigger and context, as Jason writes them."""
    from ..engine.asl.terms import Struct, to_text

    text = str(plan.trigger)
    if plan.context is not None and plan.context != Struct("true"):
        text += " : " + to_text(plan.context)
    return text


class AslWatch:
    """The records of one system's run; ``coverage`` (a :class:`~.coverage.PlanCoverage`) counts the plans chosen too."""

    def __init__(self, system: Any, coverage: Any = None):
        self.system = system
        self.coverage = coverage
        self.printed: list[Printed] = []
        self.goals: list[GoalOutcome] = []
        self.plans: list[AslPlanChoice] = []
        original_print = system.print

        def printed(agent: Any, text: str) -> None:
            self.printed.append(Printed(agent.name, text, system.clock.now()))
            original_print(agent, text)

        system.print = printed
        original_add = system.add_agent

        def add_agent(name: str, program: Any, **kw: Any) -> Any:
            agent = original_add(name, program, **kw)
            self.hook(agent)
            return agent

        system.add_agent = add_agent

    def register(self, agent: Any) -> None:
        """Count ``agent``'s plans for coverage (0 until chosen)."""
        if self.coverage is None:
            return
        for plan in agent.plans:
            if plan.span is not None and plan.span.file and not plan.span.file.startswith("<"):
                self.coverage.add_plan(plan.span.file, plan.span.line, plan_head(plan))

    def hook(self, agent: Any) -> None:
        """Watch ``agent``: its plans chosen, its goals achieved and failed."""
        self.register(agent)
        clock = self.system.clock
        handle_event, fail, goal_state = agent.handle_event, agent.fail, agent.goal_state

        def on_event(ev: Any) -> None:
            it = ev.intention
            top = it.stack[-1] if it is not None and it.stack else None
            before = len(agent.running)
            handle_event(ev)
            if it is not None:  # the plan is pushed on the event's intention
                new = it.stack[-1] if it.stack else None
                picked = new if new is not None and new is not top else None
            else:  # ... or on a new one, queued last
                fresh = agent.running[-1] if len(agent.running) > before else None
                picked = fresh.stack[-1] if fresh is not None and len(fresh.stack) == 1 else None
            if picked is not None:
                self._chose(agent, picked.plan, ev.text(), clock.now())
            elif ev.op == "+" and ev.kind == "achieve" and it is None:  # no plan: the goal is dropped
                self.goals.append(GoalOutcome(agent.name, goal_text(ev.literal), "failed", clock.now()))

        def on_fail(it: Any, exc: Any, ev: Any = None) -> None:
            from ..engine.asl.terms import resolve

            goal = ev.literal if ev is not None and ev.kind == "achieve" and ev.op == "+" else None
            if goal is None:
                for im in reversed(it.stack):
                    if im.op == "+" and im.kind == "achieve":
                        goal = resolve(im.literal, im.env)
                        break
            if goal is not None:
                self.goals.append(GoalOutcome(agent.name, goal_text(goal), "failed", clock.now()))
            top = it.stack[-1] if it.stack else None
            fail(it, exc, ev)
            new = it.stack[-1] if it.stack else None
            if new is not None and new is not top and new.op == "-":  # a -!g plan took the failure
                self._chose(agent, new.plan, "-!" + (goal_text(goal) if goal is not None else "?"), clock.now())

        def on_state(lit: Any, state: str, reason: Any = "") -> None:
            if state == "achieved":
                self.goals.append(GoalOutcome(agent.name, goal_text(lit), "achieved", clock.now()))
            goal_state(lit, state, reason)

        agent.handle_event, agent.fail, agent.goal_state = on_event, on_fail, on_state
        agent._meta_plans = True  # goal_state is called for every goal (it still queues no event without ^!g plans)

    def _chose(self, agent: Any, plan: Any, event: str, time: float) -> None:
        span = plan.span
        at = f"{span.file}:{span.line}" if span is not None else None
        label = plan.label.functor if plan.label is not None else ""
        head = plan_head(plan)
        self.plans.append(AslPlanChoice(agent.name, label, head, at, event, time))
        if self.coverage is not None and span is not None and span.file and not span.file.startswith("<"):
            self.coverage.count_plan(span.file, span.line, head)
