"""The Plan IR: the contract between the front ends and the engine.

Both the Python DSL (operator overloading, :mod:`profeta_lang.python.dsl`) and the
``.pfa`` compiler produce these values; the engine, the checker, the
formatter and the tracer only read them. Every node is a frozen dataclass.
Source positions (:class:`Span`) and run-time helpers (compiled code, the
namespace a plan's Python runs in) are excluded from equality, so the same
program written in both front ends yields *equal* IR.

Terms inside atoms are plain Python values, with variables as
:class:`~profeta_lang.core.terms.Var`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from types import CodeType
from typing import Any, Callable, Mapping, Union

from .terms import Var, format_term

__all__ = [
    "Span",
    "TriggerKind",
    "BeliefKind",
    "Atom",
    "Trigger",
    "BeliefQuery",
    "RuleQuery",
    "Guard",
    "Not",
    "Or",
    "ActionCall",
    "AddBelief",
    "DelBelief",
    "Achieve",
    "DropGoal",
    "SetStage",
    "Statement",
    "Wait",
    "Step",
    "ContextItem",
    "Plan",
    "Rule",
    "Declaration",
    "DeclKind",
    "InitialBelief",
    "InitialGoal",
    "SensorSpec",
    "Program",
]


@dataclass(frozen=True, slots=True)
class Span:
    """Where a node came from: a file and a 1-based line and column."""

    file: str
    line: int
    column: int = 1
    end_line: int | None = None
    end_column: int | None = None

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


class TriggerKind(Enum):
    """What kind of event a plan reacts to."""

    ADD = "+"
    """A belief was asserted (``+b(...)``)."""
    DEL = "-"
    """A belief was retracted (``-b(...)``)."""
    ACHIEVE = "!"
    """A goal is to be achieved (a goal plan, ``g(...) >> [...]``)."""
    FAIL = "-!"
    """A goal failed or was abandoned (``-g(...)``)."""

    # Members are singletons compared by identity: C-level hashing keeps the
    # engine's (kind, name, arity) index look-ups cheap.
    __hash__ = object.__hash__


class BeliefKind(Enum):
    """The three kinds of belief of PROFETA (paper, section 5.1)."""

    BELIEF = "belief"
    """An ordinary belief: asserting it again changes nothing."""
    SINGLETON = "singleton"
    """At most one instance per name; asserting replaces it in place (R04)."""
    REACTOR = "reactor"
    """A one-shot belief, removed silently once its event is taken (R06)."""

    __hash__ = object.__hash__


def _fmt_args(args: tuple) -> str:
    return ", ".join(format_term(a) for a in args)


@dataclass(frozen=True, slots=True)
class Atom:
    """``name(t1, ..., tn)``: a belief, goal or action pattern."""

    name: str
    args: tuple = ()
    span: Span | None = field(default=None, compare=False)

    @property
    def arity(self) -> int:
        """Number of arguments."""
        return len(self.args)

    @property
    def ground(self) -> bool:
        """True when no argument is a variable."""
        return not any(type(a) is Var for a in self.args)

    def __str__(self) -> str:
        return f"{self.name}({_fmt_args(self.args)})"


@dataclass(frozen=True, slots=True)
class Trigger:
    """The head of a plan: the kind of event and the pattern it must match."""

    kind: TriggerKind
    atom: Atom
    belief_kind: BeliefKind | None = None
    """For ``+``/``-`` triggers, the kind of the belief; None for goals."""

    def __str__(self) -> str:
        prefix = {TriggerKind.ADD: "+", TriggerKind.DEL: "-", TriggerKind.ACHIEVE: "", TriggerKind.FAIL: "-"}
        return prefix[self.kind] + str(self.atom)


# ---------------------------------------------------------------- context


@dataclass(frozen=True, slots=True)
class BeliefQuery:
    """A belief pattern in a context: holds for each matching belief (R03)."""

    atom: Atom

    def __str__(self) -> str:
        return str(self.atom)


@dataclass(frozen=True, slots=True)
class Guard:
    """A Python boolean guard, the paper's ``(lambda: <expr>)``.

    ``source`` is the expression's text in canonical form (the unit of
    equality); ``evaluate`` takes the bindings made so far and returns the
    guard's value, with the bindings laid over ``namespace`` (R03).
    """

    source: str
    evaluate: Callable[[Mapping[str, Any]], Any] = field(compare=False, repr=False)
    span: Span | None = field(default=None, compare=False)

    def __str__(self) -> str:
        return f"(lambda: {self.source})"


@dataclass(frozen=True, slots=True)
class RuleQuery:
    """A pattern over a rule's conclusions in a context (R27).

    It holds for each belief of that name and arity in the KB, oldest first,
    then for each solution of the rules that conclude it, in program order.
    """

    atom: Atom

    def __str__(self) -> str:
        return str(self.atom)


def _conjunction(items: tuple) -> str:
    return " & ".join(str(i) for i in items)


@dataclass(frozen=True, slots=True)
class Not:
    """``not c`` in a context: holds when the conjunction ``items`` has no solution (R26).

    Negation as failure over the KB and the rules, under the bindings made
    so far; it binds nothing.
    """

    items: tuple
    span: Span | None = field(default=None, compare=False)

    def __str__(self) -> str:
        if len(self.items) == 1:  # (an Or writes its own brackets)
            return f"not {self.items[0]}"
        return f"not ({_conjunction(self.items)})"


@dataclass(frozen=True, slots=True)
class Or:
    """``a | b`` in a context: the solutions of each alternative (a conjunction), the first alternative's first (R26)."""

    alternatives: tuple
    span: Span | None = field(default=None, compare=False)

    def __str__(self) -> str:
        return "(" + " | ".join(_conjunction(alt) for alt in self.alternatives) + ")"


ContextItem = Union[BeliefQuery, RuleQuery, Guard, Not, Or]


# ---------------------------------------------------------------- body


@dataclass(frozen=True, slots=True)
class ActionCall:
    """Run a user action: ``impl`` is its :class:`~profeta_lang.core.entities.Action` subclass."""

    atom: Atom
    impl: type = field(repr=False)

    def __str__(self) -> str:
        return str(self.atom)


@dataclass(frozen=True, slots=True)
class AddBelief:
    """``+b(...)`` in a body (R04)."""

    atom: Atom
    kind: BeliefKind = BeliefKind.BELIEF

    def __str__(self) -> str:
        return "+" + str(self.atom)


@dataclass(frozen=True, slots=True)
class DelBelief:
    """``-b(...)`` in a body (R05, R09)."""

    atom: Atom
    kind: BeliefKind = BeliefKind.BELIEF

    def __str__(self) -> str:
        return "-" + str(self.atom)


@dataclass(frozen=True, slots=True)
class Achieve:
    """A goal step: push the first applicable plan for the goal (R10)."""

    atom: Atom

    def __str__(self) -> str:
        return str(self.atom)


@dataclass(frozen=True, slots=True)
class DropGoal:
    """``-g(...)`` in a body: abandon the goal (R11)."""

    atom: Atom

    def __str__(self) -> str:
        return "-" + str(self.atom)


@dataclass(frozen=True, slots=True)
class SetStage:
    """``set_stage(s)``: enter stage ``s`` and assert ``start()`` (R08)."""

    stage: Any
    span: Span | None = field(default=None, compare=False)

    def __str__(self) -> str:
        return f"set_stage({format_term(self.stage)})"


@dataclass(frozen=True, slots=True)
class Statement:
    """A Python statement in a body (R13), compiled once when loaded."""

    source: str
    code: CodeType = field(compare=False, repr=False)
    span: Span | None = field(default=None, compare=False)

    def __str__(self) -> str:
        return '"' + self.source.replace("\\", "\\\\").replace('"', '\\"') + '"'


@dataclass(frozen=True, slots=True)
class Wait:
    """``wait(...)`` in a body: this intention waits while the engine goes on with the others (R24, R25).

    ``event``: wait for an event that matches it (``wait(+arrived("W"), 30)``);
    ``action``: run an AsyncAction and wait for its end (``wait(go_to("W"), 30)``);
    neither: let ``timeout`` seconds pass (``wait(2.5)``). ``timeout`` (a number,
    or a variable bound when the step runs) is the limit of the first two,
    None for none: past it the step fails (R12).
    """

    event: Trigger | None = None
    action: ActionCall | None = None
    timeout: Any = None
    span: Span | None = field(default=None, compare=False)

    def __str__(self) -> str:
        what = [str(self.event) if self.event is not None else str(self.action) if self.action is not None else None]
        if self.timeout is not None:
            what.append(format_term(self.timeout))
        return f"wait({', '.join(w for w in what if w is not None)})"


Step = Union[ActionCall, AddBelief, DelBelief, Achieve, DropGoal, SetStage, Statement, Wait]


def step_span(step: Step) -> Span | None:
    """The source position of a body step, when known."""
    atom = getattr(step, "atom", None)
    if atom is not None:
        return atom.span
    return getattr(step, "span", None)


# ---------------------------------------------------------------- plans


@dataclass(frozen=True, slots=True)
class Plan:
    """One plan: ``trigger / context >> body``, in a stage or global (stage None)."""

    trigger: Trigger
    context: tuple[ContextItem, ...] = ()
    body: tuple[Step, ...] = ()
    stage: str | None = None
    span: Span | None = field(default=None, compare=False)
    namespace: dict = field(default_factory=dict, compare=False, repr=False)
    """The globals that guards and statements see (the defining module or .pfa file)."""

    def __str__(self) -> str:
        text = str(self.trigger)
        if self.context:
            text += " / " + " & ".join(str(c) for c in self.context)
        return text + " >> [" + ", ".join(str(s) for s in self.body) + "]"


@dataclass(frozen=True, slots=True)
class Rule:
    """``rule head :- body``: ``head`` holds for every solution of the context ``body`` (R27).

    The head's arguments are variables; a rule may use other rules and
    itself. ``namespace`` is what the guards of its body see, as a plan's.
    """

    head: Atom
    body: tuple = ()
    span: Span | None = field(default=None, compare=False)
    namespace: dict = field(default_factory=dict, compare=False, repr=False)

    def __str__(self) -> str:
        return f"rule {self.head} :- {_conjunction(self.body)}"


class DeclKind(Enum):
    """What a declared name stands for."""

    BELIEF = "belief"
    """An ordinary belief."""
    SINGLETON = "singleton"
    """A singleton belief."""
    REACTOR = "reactor"
    """A reactor."""
    GOAL = "goal"
    """A goal."""
    ACTION = "action"
    """An action (Python)."""
    SENSOR = "sensor"
    """A sensor (Python)."""
    RULE = "rule"
    """A rule's name (R27): queried in contexts, never asserted."""

    # Singletons compared by identity, as TriggerKind's: the front end looks kinds up by the ten thousand.
    __hash__ = object.__hash__


@dataclass(frozen=True, slots=True)
class Declaration:
    """A declared name: its kind, its arity (None when any) and, for Python ones, its class."""

    name: str
    kind: DeclKind
    arity: int | None = None
    impl: Any = field(default=None, compare=False, repr=False)
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True, slots=True)
class InitialBelief:
    """A belief asserted before the first cycle (the paper's ``PROFETA.assert_belief``)."""

    atom: Atom
    kind: BeliefKind = BeliefKind.BELIEF


@dataclass(frozen=True, slots=True)
class InitialGoal:
    """A goal to achieve at start (the paper's ``PROFETA.achieve``)."""

    atom: Atom


@dataclass(frozen=True, slots=True)
class SensorSpec:
    """A sensor to add: ``factory(*args)`` builds it when the program is loaded."""

    name: str
    factory: Any = field(compare=False, repr=False)
    args: tuple = ()
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True, slots=True)
class Accept:
    """What the agent takes from its peers (R23): ``performative name/arity`` from ``senders`` (None: any)."""

    performative: str
    name: str
    arity: int
    senders: tuple[str, ...] | None = None
    span: Span | None = field(default=None, compare=False)


SetupItem = Union[InitialBelief, InitialGoal, SensorSpec, Accept]


@dataclass(frozen=True, slots=True)
class Program:
    """A whole program: plans in program order, declared names, start-up items, and rules (R27)."""

    plans: tuple[Plan, ...] = ()
    declarations: tuple[Declaration, ...] = ()
    setup: tuple[SetupItem, ...] = ()
    rules: tuple[Rule, ...] = ()
    options: Mapping[str, Any] = field(default_factory=dict, compare=False)
    """Program-level settings (for example ``virtual_time``) that a runner may honour."""

    @property
    def stages(self) -> tuple[str, ...]:
        """Stage names in order of first appearance."""
        seen: dict[str, None] = {}
        for p in self.plans:
            if p.stage is not None:
                seen.setdefault(p.stage, None)
        return tuple(seen)
