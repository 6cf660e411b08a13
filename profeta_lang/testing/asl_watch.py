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

from ..engine.asl.trace import AslObserver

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


class AslWatch(AslObserver):
    """The records of one system's run; ``coverage`` (a :class:`~.coverage.PlanCoverage`) counts the plans chosen too.

    Made, it observes ``system`` (:func:`~profeta_lang.engine.asl.trace.observe`) and counts the plans of
    the agents already there; :meth:`close` takes it off.
    """

    def __init__(self, system: Any, coverage: Any = None):
        from ..engine.asl.trace import observe

        self.system = system
        self.coverage = coverage
        self.printed_lines: list[Printed] = []
        self.goals: list[GoalOutcome] = []
        self.plans: list[AslPlanChoice] = []
        for agent in list(system.agents.values()):
            self.register(agent)
        observe(system, self)

    def close(self) -> None:
        """Watch no more."""
        from ..engine.asl.trace import unobserve

        unobserve(self.system, self)

    def _now(self) -> float:
        clock = self.system.clock
        return getattr(clock, "peek", clock.now)()  # a recording clock's reading, not counted as one

    def register(self, agent: Any) -> None:
        """Count ``agent``'s plans for coverage (0 until chosen)."""
        if self.coverage is None:
            return
        for plan in agent.plans:
            if plan.span is not None and plan.span.file and not plan.span.file.startswith("<"):
                self.coverage.add_plan(plan.span.file, plan.span.line, plan_head(plan))

    def hook(self, agent: Any) -> None:
        """Kept for callers of the first version: an agent of the system is watched already (its plans counted here)."""
        self.register(agent)

    # ------------------------------------------------------------ the hooks

    def created(self, agent: Any) -> None:
        self.register(agent)

    def printed(self, agent: Any, text: str) -> None:
        self.printed_lines.append(Printed(agent.name, text, self._now()))

    def plan(self, agent: Any, ev_text: str, plan: Any, env: dict, it: Any = None) -> None:
        top = it.stack[-1] if it is not None and it.stack else None
        if top is not None and top.op == "-" and top.kind == "achieve":  # a -!g plan: the goal without its error annotations
            ev_text = "-!" + goal_text(top.literal)
        self._chose(agent, plan, ev_text, self._now())

    def no_plan(self, agent: Any, ev: Any, error: str) -> None:
        if ev.op == "+" and ev.kind == "achieve" and ev.intention is None:  # a goal of its own, with no plan: dropped
            self.goals.append(GoalOutcome(agent.name, goal_text(ev.literal), "failed", self._now()))

    def failure(self, agent: Any, it: Any, exc: Any, ev: Any = None) -> None:
        from ..engine.asl.terms import resolve

        goal = ev.literal if ev is not None and ev.kind == "achieve" and ev.op == "+" else None
        if goal is None:  # the goal whose plan failed: the nearest one below the top
            for im in reversed(it.stack):
                if im.op == "+" and im.kind == "achieve":
                    goal = resolve(im.literal, im.env)
                    break
        if goal is not None:
            self.goals.append(GoalOutcome(agent.name, goal_text(goal), "failed", self._now()))

    def achieved(self, agent: Any, lit: Any) -> None:
        self.goals.append(GoalOutcome(agent.name, goal_text(lit), "achieved", self._now()))

    def _chose(self, agent: Any, plan: Any, event: str, time: float) -> None:
        span = plan.span
        at = f"{span.file}:{span.line}" if span is not None else None
        label = plan.label.functor if plan.label is not None else ""
        head = plan_head(plan)
        self.plans.append(AslPlanChoice(agent.name, label, head, at, event, time))
        if self.coverage is not None and span is not None and span.file and not span.file.startswith("<"):
            self.coverage.count_plan(span.file, span.line, head)
