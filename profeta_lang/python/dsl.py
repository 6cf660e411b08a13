"""The Python DSL: plans written with the paper's operators, and the ``PROFETA`` facade.

``+b("X") / (c("X") & (lambda: X > 1)) >> [act("X"), g()]`` builds an
:class:`~profeta_lang.core.ir.Plan` and hands it to the engine *being defined*:
by default the engine made by ``PROFETA.start()``; any other engine (or a
plain collector) inside ``with defining(target):``. Building a plan never
registers anything else anywhere. ``rule(reachable("A", "B"), edge("A", "B"))``
hands a :class:`~profeta_lang.core.ir.Rule` to that engine the same way (R27).
"""

from __future__ import annotations

import contextlib
import sys
import types
from typing import Any, Iterator

from ..core import ir
from ..core.entities import (
    Action,
    Alternatives,
    Belief,
    BeliefChange,
    Condition,
    Goal,
    GoalFailure,
    Negation,
    PlanHead,
    Rule,
    set_plan_builder,
)
from ..core.ir import TriggerKind
from ..engine.machine import Engine
from ..engine.pyexec import guard_from_lambda, statement_from_source
from ..engine.rules import check_rule

__all__ = ["build_plan", "rule", "stage", "defining", "PlanCollector", "PROFETA"]


class PlanCollector:
    """A definition target that only collects plans and rules (to compare front ends, or to load later)."""

    def __init__(self) -> None:
        self.plans: list[ir.Plan] = []
        self.rules: list[ir.Rule] = []

    def add_plan(self, plan: ir.Plan) -> None:
        """Keep ``plan``."""
        self.plans.append(plan)

    def add_rule(self, rule: ir.Rule) -> None:
        """Keep ``rule`` (refused as :meth:`Engine.add_rule <profeta_lang.engine.machine.Engine.add_rule>` refuses it)."""
        check_rule(rule)
        self.rules.append(rule)

    def program(self) -> ir.Program:
        """The collected plans and rules as a :class:`~profeta_lang.core.ir.Program`."""
        return ir.Program(plans=tuple(self.plans), rules=tuple(self.rules))


class _Target:
    __slots__ = ("sink", "stage")

    def __init__(self, sink: Any):
        self.sink = sink
        self.stage: str | None = None


_targets: list[_Target] = []


def _current() -> _Target:
    if _targets:
        return _targets[-1]
    return PROFETA._target()


@contextlib.contextmanager
def defining(target: Any) -> Iterator[Any]:
    """Send the plans built inside the block to ``target`` (an Engine or a PlanCollector).

    Stages opened with :func:`stage` inside the block apply to it only.
    """
    _targets.append(_Target(target))
    try:
        yield target
    finally:
        _targets.pop()


def stage(name: str | None) -> None:
    """Plans defined after this belong to stage ``name`` (``None``: global again)."""
    if name is not None and not isinstance(name, str):
        raise TypeError(f"stage() takes a stage name (a string), got {name!r}")
    _current().stage = name


# ---------------------------------------------------------------- building plans

_POSITIONS: dict[types.CodeType, list] = {}


def _caller() -> tuple[ir.Span | None, dict]:
    """The user's frame that wrote the plan: its position and its globals."""
    frame = sys._getframe(1)
    while frame is not None and frame.f_globals.get("__name__", "").startswith("profeta_lang"):
        frame = frame.f_back
    if frame is None:
        return None, {}
    code = frame.f_code
    column = 1
    positions = _POSITIONS.get(code)
    if positions is None:
        positions = _POSITIONS[code] = list(code.co_positions())
    index = frame.f_lasti // 2
    line = frame.f_lineno
    if 0 <= index < len(positions):
        pos = positions[index]
        if pos[0] is not None:
            line = pos[0]
        if pos[2] is not None:
            column = pos[2] + 1
    return ir.Span(code.co_filename, line, column), frame.f_globals


def _trigger(head: Any) -> ir.Trigger:
    if isinstance(head, BeliefChange):
        return ir.Trigger(head.kind, head.belief.atom(), head.belief.kind)
    if isinstance(head, Goal):
        return ir.Trigger(TriggerKind.ACHIEVE, head.atom())
    if isinstance(head, GoalFailure):
        return ir.Trigger(TriggerKind.FAIL, head.goal.atom())
    if isinstance(head, Belief):
        raise TypeError(f"a plan on belief {head!r} needs '+' or '-' before it: +{head!r} >> [...]")
    raise TypeError(f"a plan must start with +belief, -belief, a goal or -goal, not {head!r}")


def _context(ctx: Any, span: ir.Span | None) -> tuple[ir.ContextItem, ...]:
    """A context as a conjunction of IR items: ``&`` flattened, ``~`` a Not, ``|`` an Or (R03, R26, R27).

    An alternative that is itself an ``|`` (``a | (b | c)``) gives its own
    alternatives, as in ``.pfa``, so both front ends make equal IR.
    """
    if ctx is None:
        return ()
    items = ctx.items if isinstance(ctx, Condition) else (ctx,)
    out: list[ir.ContextItem] = []
    for item in items:
        if isinstance(item, Condition):
            out.extend(_context(item, span))
        elif isinstance(item, Rule):  # before Belief: a class that is both is queried as a rule
            out.append(ir.RuleQuery(item.atom()))
        elif isinstance(item, Belief):
            out.append(ir.BeliefQuery(item.atom()))
        elif isinstance(item, types.FunctionType):
            out.append(guard_from_lambda(item))
        elif isinstance(item, Negation):
            out.append(ir.Not(_context(item.condition, span), span))
        elif isinstance(item, Alternatives):
            alternatives: list[tuple] = []
            for alternative in item.alternatives:
                conj = _context(alternative, span)
                if len(conj) == 1 and type(conj[0]) is ir.Or:
                    alternatives.extend(conj[0].alternatives)
                else:
                    alternatives.append(conj)
            out.append(ir.Or(tuple(alternatives), span))
        else:
            raise TypeError(
                f"a context holds beliefs, rule queries and (lambda: ...) guards, joined by & and |, "
                f"or negated by ~; not {item!r}"
            )
    return tuple(out)


def _step(item: Any, span: ir.Span | None) -> ir.Step:
    if isinstance(item, Action):
        return ir.ActionCall(item.atom(), type(item))
    if isinstance(item, BeliefChange):
        atom = item.belief.atom()
        if item.kind is TriggerKind.ADD:
            return ir.AddBelief(atom, item.belief.kind)
        return ir.DelBelief(atom, item.belief.kind)
    if isinstance(item, Goal):
        return ir.Achieve(item.atom())
    if isinstance(item, GoalFailure):
        return ir.DropGoal(item.goal.atom())
    if isinstance(item, str):
        return statement_from_source(item, span)
    if isinstance(item, (ir.SetStage, ir.ActionCall, ir.AddBelief, ir.DelBelief, ir.Achieve, ir.DropGoal, ir.Statement,
                         ir.Wait)):
        return item
    if isinstance(item, Belief):
        raise TypeError(f"belief {item!r} in a plan body needs '+' (assert) or '-' (retract)")
    if isinstance(item, type) and issubclass(item, (Action, Goal, Belief)):
        raise TypeError(f"{item.__name__} in a plan body must be called: {item.__name__}(...)")
    if isinstance(item, (Rule, Negation, Alternatives, Condition)):
        raise TypeError(f"{item!r} is a condition: it belongs in a plan's context (after /), not in its body")
    raise TypeError(f"not a plan body item: {item!r}")


def build_plan(head: PlanHead, body: Any) -> ir.Plan:
    """Turn ``head >> body`` into an IR plan and give it to the engine being defined."""
    span, namespace = _caller()
    if not isinstance(body, (list, tuple)):
        raise TypeError(f"a plan body is a list: ... >> [ ... ], not {body!r}")
    target = _current()
    plan = ir.Plan(
        trigger=_trigger(head.trigger),
        context=_context(head.context, span),
        body=tuple(_step(item, span) for item in body),
        stage=target.stage,
        span=span,
        namespace=namespace,
    )
    target.sink.add_plan(plan)
    return plan


set_plan_builder(build_plan)  # what ``head >> [body]`` calls (core.entities knows no front end)


def rule(head: Rule, body: Any) -> ir.Rule:
    """Define a rule and give it to the engine being defined, as ``>>`` gives a plan (R27).

    ``rule(reachable("A", "B"), edge("A", "C") & reachable("C", "B"))``:
    ``reachable(...)`` holds for each solution of the body, a context like
    a plan's (``&``, ``|``, ``~``, guards). The head is an instance of a
    :class:`~profeta_lang.core.entities.Rule` class whose arguments are
    variables, each bound by the body. Rules belong to no stage.
    """
    span, namespace = _caller()
    if not isinstance(head, Rule):
        raise TypeError(
            f"a rule's head is an instance of a Rule class (class {getattr(head, 'name', 'name')}(Rule): pass), "
            f"not {head!r}"
        )
    made = ir.Rule(head.atom(span), _context(body, span), span, namespace)
    target = _current().sink
    add = getattr(target, "add_rule", None)
    if add is None:
        raise TypeError(f"{target!r} takes plans only, not rules")
    add(made)
    return made


# ---------------------------------------------------------------- the PROFETA facade


class _Profeta:
    """The paper's ``PROFETA`` object: drives a default engine.

    ``PROFETA.start()`` makes a fresh default engine; plans built afterwards
    (outside any ``with defining(...)``) go to it.
    """

    def __init__(self) -> None:
        self._engine: Any = None
        self._default_target: _Target | None = None
        self._implicit = False  # made on first use, before any start()

    def _target(self) -> _Target:
        if self._default_target is None:
            self._make_implicit()
        assert self._default_target is not None
        return self._default_target

    def _make_implicit(self) -> None:
        self.start()
        self._implicit = True

    def start(self, clock: Any = None, **engine_options: Any) -> Any:
        """Make a fresh default engine (optionally on ``clock``) and return it.

        Plans, sensors and input given to ``PROFETA`` before the first
        ``start()`` (on the engine made implicitly on first use) are carried
        over, so that their order in a script does not lose them.
        """
        previous, carry = self._engine, self._implicit and self._engine is not None
        self._engine = Engine(clock, **engine_options)
        self._default_target = _Target(self._engine)
        self._implicit = False
        if carry and previous.cycle == 0:
            for plan in previous.plans:
                self._engine.add_plan(plan)
            for sensor in previous.sensors:
                self._engine.add_sensor(sensor)
            self._engine._inbox.extend(previous._inbox)
        return self._engine

    def use(self, engine: Any) -> Any:
        """Make ``engine`` the default engine: what ``PROFETA.assert_belief(...)`` and the rest act on.

        ``profeta run`` and the REPL call it with the engine they run, so that
        the paper's ``PROFETA.assert_belief(...)`` inside an action of a
        ``.pfa`` program's Python module reaches that program. Inside an
        action or sensor, ``self.engine`` says the same without a global.
        Plans built afterwards outside ``with defining(...)`` go to it too.
        """
        self._engine = engine
        self._default_target = _Target(engine)
        self._implicit = False
        return engine

    @property
    def engine(self) -> Any:
        """The default engine (made on first use)."""
        if self._engine is None:
            self._make_implicit()
        return self._engine

    def run(self, **options: Any) -> Any:
        """Run the default engine (see :meth:`Engine.run`); returns when halted or stopped."""
        return self.engine.run(**options)

    def step(self) -> None:
        """Run one cycle of the default engine."""
        self.engine.step()

    def add_sensor(self, sensor: Any) -> None:
        """Add a sensor to the default engine."""
        self.engine.add_sensor(sensor)

    def assert_belief(self, belief: Any) -> None:
        """Assert a belief in the default engine (applied at its next cycle, R15)."""
        self.engine.assert_belief(belief)

    add_belief = assert_belief

    def retract_belief(self, belief: Any) -> None:
        """Retract a belief from the default engine (applied at its next cycle, R15)."""
        self.engine.retract_belief(belief)

    def achieve(self, goal: Any) -> None:
        """Ask the default engine to achieve ``goal`` (it enters EQ at the next cycle)."""
        self.engine.achieve(goal)

    def kb(self) -> Any:
        """The default engine's knowledge base."""
        return self.engine.kb

    def stop(self) -> None:
        """Stop the default engine's ``run()``."""
        self.engine.stop()

    def halt(self, status: int = 0) -> None:
        """Halt the default engine (``status`` becomes its exit status)."""
        self.engine.halt(status)

    def shutdown(self) -> None:
        """Shut the default engine down: threads ended, ``stop()`` hooks called (R20)."""
        self.engine.shutdown()


PROFETA = _Profeta()
