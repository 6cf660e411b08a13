"""An AgentSpeak program as the Jason agent runs it: beliefs, rules, plans, initial goals.

The ``.asl`` front end (:mod:`profeta_lang.asl`) builds one from a file; the
agent (:mod:`.agent`) runs it. Terms are those of :mod:`.terms`. Every node
that a message may point at carries a :class:`~profeta_lang.core.ir.Span`.

A plan body is a tuple of steps. A step is one of the classes below; a
condition (context, ``if``, ``while``, ``for``, a rule's body) is a term:
a literal (:class:`~.terms.Struct`), a :class:`~.terms.Formula` (``&``,
``|``, ``not``, relations) or an internal action's literal (functor
starting with ``.``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ...core.ir import Span

__all__ = [
    "Trigger", "Plan", "Rule", "AslProgram",
    "Action", "Internal", "Achieve", "Test", "AddBelief", "DelBelief", "Replace", "Check",
    "If", "While", "For", "PlanGoal", "Step", "trigger_of",
]

# ---------------------------------------------------------------- triggers and plans


@dataclass(frozen=True, slots=True)
class Trigger:
    """``+b``, ``-b``, ``+!g``, ``-!g``, ``+?g``, ``-?g``: ``op`` ``+``/``-``, ``kind`` ``belief``/``achieve``/``test``."""

    op: str
    kind: str
    literal: Any  # a Struct (or a Var: `+!X`)

    def __str__(self) -> str:
        from .terms import to_text

        mark = {"belief": "", "achieve": "!", "test": "?"}[self.kind]
        return f"{self.op}{mark}{to_text(self.literal)}"


@dataclass(slots=True, eq=False)
class Plan:
    """``@label[annots] trigger : context <- body.``"""

    trigger: Trigger
    context: Any = None  # a condition term, or None for `true`
    body: tuple = ()
    label: Any = None  # a Struct: its functor is the label, its annotations the plan's (atomic, ...)
    span: Span | None = None
    source: str = ""  # the plan as written (for .relevant_plans, plan terms, the REPL)

    @property
    def annotations(self) -> tuple:
        from .terms import annot_list

        return annot_list(self.label.annots) if self.label is not None else ()

    def has_annot(self, name: str) -> bool:
        """True when the label has the atom ``name`` among its annotations (``@l[atomic]``)."""
        return any(getattr(a, "functor", None) == name and not a.args for a in self.annotations)


@dataclass(frozen=True, slots=True, eq=False)
class Rule:
    """``head :- body.``: ``head`` a literal, ``body`` a condition term."""

    head: Any
    body: Any
    span: Span | None = None


@dataclass(slots=True)
class AslProgram:
    """One agent's source: initial beliefs (literals), rules, initial goals (literals), plans, in source order."""

    beliefs: list = field(default_factory=list)
    rules: list = field(default_factory=list)
    goals: list = field(default_factory=list)  # (literal, span)
    plans: list = field(default_factory=list)
    path: str = ""
    # `{ register_function("name", N, "pred") }`: the function `name/N` (an Arith whose op is
    # `name`) is the last argument of `pred`'s first solution, `pred(A1, ..., AN, Result)`.
    functions: dict = field(default_factory=dict)  # name -> (arity, predicate functor)


# ---------------------------------------------------------------- body steps


@dataclass(frozen=True, slots=True)
class Action:
    """An environment action ``a(...)`` (or a variable that holds a body or an action)."""

    term: Any
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class Internal:
    """An internal action ``.name(...)`` (``term`` a Struct whose functor has the dot)."""

    term: Any
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class Achieve:
    """``!g`` (``new=False``: a subgoal of this intention) or ``!!g`` (a new intention)."""

    literal: Any
    new: bool = False
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class Test:
    """``?g``: a query of the belief base (and rules); with no answer, a test-goal event ``+?g``."""

    literal: Any
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class AddBelief:
    """``+b`` and ``+<b`` (``where`` ``start``: Jason's belief base adds at the start) or ``+>b`` (``where`` ``end``).

    The ``.asl`` front end always sets ``where``. ``literal`` may be a
    :class:`~.terms.PlanTerm` holding a :class:`Rule`: ``+{ p(X) :- q(X) }`` adds a rule.
    """

    literal: Any
    where: str = "end"
    span: Span | None = None
    new_focus: bool = False  # ``++b``: its event starts a new intention, this one goes on at once


@dataclass(frozen=True, slots=True)
class DelBelief:
    """``-b`` (``literal`` a :class:`~.terms.PlanTerm` holding a :class:`Rule` for ``-{ p(X) :- q(X) }``); ``--b``: new focus."""

    literal: Any
    span: Span | None = None
    new_focus: bool = False


@dataclass(frozen=True, slots=True)
class Replace:
    """``-+b``: remove the beliefs ``b`` unifies with (its arguments free), then add ``b``."""

    literal: Any
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class Check:
    """A condition as a step (``X = Y + 1``, ``X > 3``): it must hold, binding what it binds, or the plan fails."""

    formula: Any
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class If:
    """``if (c) { ... } elif (c2) { ... } else { ... }``: ``branches`` is ``((c, body), ...)``, ``otherwise`` a body."""

    branches: tuple
    otherwise: tuple = ()
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class While:
    """``while (c) { ... }``: the body runs while ``c`` holds (its bindings made anew each round)."""

    condition: Any
    body: tuple
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class For:
    """``for (c) { ... }``: the body runs once for each solution of ``c``."""

    condition: Any
    body: tuple
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class PlanGoal:
    """A body step that is a variable bound to a plan body term (``{ a; b }``) run in place."""

    term: Any
    span: Span | None = None


Step = Action | Internal | Achieve | Test | AddBelief | DelBelief | Replace | Check | If | While | For | PlanGoal


def trigger_of(value: Any) -> Trigger | None:
    """The trigger a plan term's value stands for: a trigger, a plan's, or a body of one ``+b``/``-b``/``!g``/``?g`` step.

    Jason reads ``{+!g}`` either way (a trigger in ``.relevant_plans({+!g}, L)``,
    a body elsewhere); where a trigger is wanted, a one-step body is one.
    """
    if type(value) is Trigger:
        return value
    if type(value) is Plan:
        return value.trigger
    if type(value) is tuple and len(value) == 1:
        s = value[0]
        kind = {AddBelief: ("+", "belief"), DelBelief: ("-", "belief"), Achieve: ("+", "achieve"),
                Test: ("+", "test")}.get(type(s))
        if kind is not None and not getattr(s, "new", False):
            return Trigger(kind[0], kind[1], s.literal)
    return None
