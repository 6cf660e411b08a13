"""The paper's user-facing classes: beliefs, goals, actions and sensors.

A program subclasses these (``class pose(SingletonBelief): pass``), exactly
as in the paper's Fig. 3. Instances are *values*: ``pose("X", "Y", "_")`` is
a pattern, ``+pose(1, 2, 0)`` an assertion. The operators ``+ - / & >>``
build plan pieces without mutating anything; only the finished plan (``>>``)
is handed to the engine being defined (see :mod:`profeta_lang.python.dsl`, which
installs itself here with :func:`set_plan_builder`). In a context, ``~``
is ``not`` and ``|`` is ``or`` (R26), with Python's precedence: ``~``
before ``&`` before ``|``; a :class:`Rule` class names a rule, whose
instances in a context are rule queries (R27).

User hooks:

* :meth:`Action.execute` -- runs when a plan reaches the action; read the
  (already substituted) arguments as ``self[0]``, ``self[1]``...
* :meth:`Sensor.sense` -- polled by the engine; return ``None``, a belief
  (asserted), ``+b``, ``-b``, or a list of those.
"""

from __future__ import annotations

from typing import Any, Callable, Iterator

from .ir import Atom, BeliefKind, Span, TriggerKind
from .terms import to_term

__all__ = [
    "Attitude",
    "Belief",
    "SingletonBelief",
    "Reactor",
    "Goal",
    "BeliefChange",
    "GoalFailure",
    "Condition",
    "Negation",
    "Alternatives",
    "Rule",
    "PlanHead",
    "Action",
    "AsyncAction",
    "Sensor",
    "AsyncSensor",
    "make_belief_class",
    "make_goal_class",
    "make_rule_class",
    "Lifecycle",
    "set_plan_builder",
]


# The one point where the operators hand anything on: a finished plan (``>>``) goes to
# the Python front end, which builds its IR and gives it to the engine being defined.
# This layer knows no front end: profeta_lang.python installs the builder when it is
# imported, which ``import profeta_lang`` (and so any import of the package) always does.
_plan_builder: Callable[[Any, Any], Any] | None = None


def set_plan_builder(builder: Callable[[Any, Any], Any]) -> None:
    """Make ``builder(head, body)`` what ``head >> [body]`` calls (:func:`profeta_lang.python.dsl.build_plan`)."""
    global _plan_builder
    _plan_builder = builder


def _build(head: Any, body: Any) -> Any:
    if _plan_builder is None:  # pragma: no cover - importing the package installs it
        raise RuntimeError("no plan builder: import profeta_lang (its Python front end builds plans)")
    return _plan_builder(head, body)


class Attitude:
    """Common base of beliefs and goals: a name (the class name) and arguments."""

    __slots__ = ("args",)

    #: The name used in plans and the KB; defaults to the class name.
    name: str = "attitude"

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "name" not in cls.__dict__:
            cls.name = cls.__name__

    def __init__(self, *args: Any):
        self.args = args

    def atom(self, span: Span | None = None) -> Atom:
        """This value as an IR pattern: variable-like strings become variables."""
        return Atom(self.name, tuple(to_term(a) for a in self.args), span)

    def ground_atom(self) -> Atom:
        """This value as a ground IR atom: every argument is a constant (external input)."""
        return Atom(self.name, tuple(self.args))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Attitude):
            return NotImplemented  # lets a KB Fact compare itself with a belief
        return other.name == self.name and other.args == self.args

    def __hash__(self) -> int:
        return hash((self.name, self.args))

    def __repr__(self) -> str:
        return f"{self.name}({', '.join(repr(a) for a in self.args)})"


class _Operand:
    """What a context is made of, joined as Python writes it: ``a & b`` (and), ``a | b`` (or), ``~a`` (not)."""

    __slots__ = ()

    def __and__(self, other: Any) -> "Condition":
        return Condition((self,)) & other

    def __rand__(self, other: Any) -> "Condition":
        return Condition((other, self))

    def __or__(self, other: Any) -> "Alternatives":
        return Alternatives((self,)) | other

    def __ror__(self, other: Any) -> "Alternatives":
        return Alternatives((other, self))

    def __invert__(self) -> "Negation":
        return Negation(self)


class Belief(Attitude, _Operand):
    """An ordinary belief. Subclass it to declare one: ``class pallet(Belief): pass``."""

    __slots__ = ()
    kind = BeliefKind.BELIEF

    def __pos__(self) -> "BeliefChange":
        return BeliefChange(TriggerKind.ADD, self)

    def __neg__(self) -> "BeliefChange":
        return BeliefChange(TriggerKind.DEL, self)

    def __rshift__(self, body: Any) -> Any:
        raise TypeError(f"a plan on belief {self!r} needs '+' or '-' before it: +{self!r} >> [...]")

    __truediv__ = __rshift__


class SingletonBelief(Belief):
    """A belief with at most one instance per name; asserting replaces it (R04)."""

    __slots__ = ()
    kind = BeliefKind.SINGLETON


class Reactor(Belief):
    """A one-shot belief, removed once its ``+`` event has been taken (R06)."""

    __slots__ = ()
    kind = BeliefKind.REACTOR


class Rule(Attitude, _Operand):
    """A rule's name. Subclass it to name one: ``class reachable(Rule): pass`` (R27).

    ``reachable("A", "B")`` in a context is a rule query: it holds for each
    belief of that name and arity, then for each solution of the rules
    defined with ``rule(reachable("A", "B"), edge("A", "B"))``, in order.
    Rules are not asserted, and no plan reacts to them: a class that is
    also a :class:`Belief` (``class edge(Belief, Rule)``) is a belief whose
    queries are rule queries.
    """

    __slots__ = ()

    def __pos__(self) -> Any:
        raise TypeError(f"+{self.name}(...): {self.name} is a rule; rules are not asserted, they are queried in contexts")

    def __neg__(self) -> Any:
        raise TypeError(f"-{self.name}(...): {self.name} is a rule; rules are not retracted, they are queried in contexts")

    def __rshift__(self, body: Any) -> Any:
        raise TypeError(f"{self.name} is a rule: no plan reacts to it; query it in a context, / {self!r}")

    __truediv__ = __rshift__


class Goal(Attitude):
    """A goal. ``g(...) >> [...]`` is a goal plan; ``g(...)`` in a body achieves it."""

    __slots__ = ()

    def __neg__(self) -> "GoalFailure":
        return GoalFailure(self)

    def __pos__(self) -> Any:
        raise TypeError(f"+{self.name}(...): goals are achieved by naming them, not with '+'")

    def __truediv__(self, context: Any) -> "PlanHead":
        return PlanHead(self, context)

    def __rshift__(self, body: Any) -> Any:
        return _build(PlanHead(self, None), body)


class BeliefChange:
    """``+b`` or ``-b``: a trigger in a plan head, a step in a body, a sensor's result."""

    __slots__ = ("kind", "belief")

    def __init__(self, kind: TriggerKind, belief: Belief):
        self.kind = kind
        self.belief = belief

    def __truediv__(self, context: Any) -> "PlanHead":
        return PlanHead(self, context)

    def __rshift__(self, body: Any) -> Any:
        return _build(PlanHead(self, None), body)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, BeliefChange) and (other.kind, other.belief) == (self.kind, self.belief)

    def __hash__(self) -> int:
        return hash((self.kind, self.belief))

    def __repr__(self) -> str:
        return f"{self.kind.value}{self.belief!r}"


class GoalFailure:
    """``-g``: the trigger of a failure-handling plan, or a body step abandoning ``g`` (R11)."""

    __slots__ = ("goal",)

    def __init__(self, goal: Goal):
        self.goal = goal

    def __truediv__(self, context: Any) -> "PlanHead":
        return PlanHead(self, context)

    def __rshift__(self, body: Any) -> Any:
        return _build(PlanHead(self, None), body)

    def __repr__(self) -> str:
        return f"-{self.goal!r}"


class Condition(_Operand):
    """A context: beliefs, rule queries, lambda guards, negations and alternatives joined by ``&``, kept in order."""

    __slots__ = ("items",)

    def __init__(self, items: tuple):
        self.items = items

    def __and__(self, other: Any) -> "Condition":
        if isinstance(other, Condition):
            return Condition(self.items + other.items)
        return Condition(self.items + (other,))

    def __rand__(self, other: Any) -> "Condition":
        return Condition((other,) + self.items)

    def __repr__(self) -> str:
        return " & ".join(repr(i) for i in self.items)


class Negation(_Operand):
    """``~c`` in a context: holds when ``c`` (a condition or a conjunction) has no solution (R26)."""

    __slots__ = ("condition",)

    def __init__(self, condition: Any):
        self.condition = condition

    def __repr__(self) -> str:
        inner = repr(self.condition)
        return f"~{inner}" if isinstance(self.condition, Attitude) else f"~({inner})"


class Alternatives(_Operand):
    """``a | b`` in a context: the solutions of each alternative in turn (R26)."""

    __slots__ = ("alternatives",)

    def __init__(self, alternatives: tuple):
        self.alternatives = alternatives

    def __or__(self, other: Any) -> "Alternatives":
        more = other.alternatives if isinstance(other, Alternatives) else (other,)
        return Alternatives(self.alternatives + more)

    def __ror__(self, other: Any) -> "Alternatives":
        return Alternatives((other,) + self.alternatives)

    def __repr__(self) -> str:
        return "(" + " | ".join(repr(a) for a in self.alternatives) + ")"


class PlanHead:
    """A trigger with an optional context, waiting for ``>> [body]``."""

    __slots__ = ("trigger", "context")

    def __init__(self, trigger: Any, context: Any):
        self.trigger = trigger
        self.context = context

    def __rshift__(self, body: Any) -> Any:
        return _build(self, body)

    def __truediv__(self, context: Any) -> "PlanHead":
        raise TypeError("a plan has one context: join conditions with '&', as in  / (a(\"X\") & b(\"X\"))")


def make_belief_class(name: str, kind: BeliefKind = BeliefKind.BELIEF, **attrs: Any) -> type[Belief]:
    """A new belief class named ``name`` (how a ``.pfa`` declaration becomes Python), with class attributes ``attrs``.

    (Given here rather than set afterwards: setting an attribute of a class costs a third of making it.)
    """
    base = {BeliefKind.BELIEF: Belief, BeliefKind.SINGLETON: SingletonBelief, BeliefKind.REACTOR: Reactor}[kind]
    return type(name, (base,), {"__slots__": (), **attrs})


def make_goal_class(name: str, **attrs: Any) -> type[Goal]:
    """A new goal class named ``name``, with class attributes ``attrs`` (as :func:`make_belief_class`)."""
    return type(name, (Goal,), {"__slots__": (), **attrs})


def make_rule_class(name: str, **attrs: Any) -> type[Rule]:
    """A new rule class named ``name`` (what a ``.pfa`` rule line names), with class attributes ``attrs``."""
    return type(name, (Rule,), {"__slots__": (), **attrs})


class Lifecycle:
    """The lifecycle hooks of actions and sensors (R20): override them to hold a resource.

    A motor driver stops its motors in :meth:`stop`; a sensor opens its
    serial port or middleware session in :meth:`start` and closes it in
    :meth:`stop`. Each does nothing unless overridden.
    """

    def start(self) -> None:
        """Acquire what the action or sensor needs.

        Called once when the engine starts (its first ``step()`` or
        ``run()``), before the first cycle: sensors first, in the order
        added (a sensor added to a started engine: when it is added), then
        actions, once per engine for an action class, on one of its
        instances (actions keep their state in module-level objects). One
        at a time, while the engine waits at most ``hook_timeout`` seconds
        (2 by default) for each; a hook that takes longer is reported and
        left running, one that raises is reported. The engine goes on.
        """

    def stop(self) -> None:
        """Release what :meth:`start` acquired.

        Called once when the engine shuts down (``profeta run`` and the REPL
        ending, ``halt()``, Ctrl-C, SIGTERM, ``Engine.shutdown()``), in the
        reverse order of starting, with the same time limit.
        """


# ---------------------------------------------------------------- actions


class Action(Lifecycle):
    """A user action. Subclass it and override :meth:`execute`.

    In a plan, ``move_to("X")`` is a pattern; when the plan reaches it the
    engine substitutes the bindings and calls ``execute()``, where
    ``self[0]`` is the ground value. ``self.engine`` is the running engine.
    Keep state in module-level objects (the paper's ``dijkstra`` planner):
    the engine builds its own instance of the class for each plan step, so
    do not override ``__init__``.
    """

    _args: tuple = ()
    _engine: Any = None

    def __init__(self, *args: Any):
        self._args = args

    @property
    def name(self) -> str:
        """The action's name in plans (the class name)."""
        return type(self).__name__

    @property
    def args(self) -> tuple:
        """The arguments (ground while ``execute`` runs)."""
        return self._args

    @property
    def engine(self) -> Any:
        """The engine running this action (None while a plan is being built)."""
        return self._engine

    def __getitem__(self, index: int) -> Any:
        return self._args[index]

    def __len__(self) -> int:
        return len(self._args)

    def __iter__(self) -> Iterator[Any]:
        return iter(self._args)

    def atom(self, span: Span | None = None) -> Atom:
        """This action call as an IR pattern."""
        return Atom(self.name, tuple(to_term(a) for a in self._args), span)

    def execute(self) -> None:
        """Do the action. Runs on the engine thread when a plan reaches it.

        Raise an exception (or call the built-in ``fail()``) to make the
        running goal fail (R12).
        """
        raise NotImplementedError(f"action {self.name} does not define execute()")

    def __repr__(self) -> str:
        return f"{self.name}({', '.join(repr(a) for a in self._args)})"


class AsyncAction(Action):
    """An action whose ``execute()`` runs off the engine thread; the plan goes on at once.

    On a virtual clock it runs at once on the engine thread, taking no
    virtual time, so that simulated runs stay deterministic. On every clock
    its failure (an exception) does not fail the plan, which has gone on:
    it raises the reactor ``action_failed(Name, Args, Error)`` at the next
    cycle, which a plan can handle (R19). A plan that must go on only when
    it ends awaits it: ``wait(go_to("W"), 30)`` (R25).
    """

    _profeta_async = True

    def cancel(self) -> None:
        """Stop what :meth:`execute` is doing: the plan that awaits it does not wait any more (R25).

        Called on the engine's thread, once, when a ``wait(action(...), S)``
        times out, when the goal the awaiting intention achieves is dropped
        (``-g``), or when the engine shuts down while it waits; ``execute()``
        may still be running on its worker then, so tell it to stop (set a
        flag it reads, stop the motors) rather than wait for it. Does nothing
        unless overridden; what it raises is reported and the engine goes on.
        """


# ---------------------------------------------------------------- sensors


class Sensor(Lifecycle):
    """A user sensor. Subclass it and override :meth:`sense`."""

    _engine: Any = None

    @property
    def engine(self) -> Any:
        """The engine this sensor was added to."""
        return self._engine

    def sense(self) -> Any:
        """Read the world. Polled once per cycle, before an event is taken (R01).

        Return ``None`` (nothing new), a belief (asserted), ``+b`` (asserted),
        ``-b`` (retracted), or a list of those. An exception is reported and
        the engine goes on (R15); while it keeps failing, the belief
        ``sensor_failing("ClassName")`` holds and repeats are only counted (R22).
        """
        return None

    def __repr__(self) -> str:
        return type(self).__name__ + "()"


class AsyncSensor(Sensor):
    """A sensor polled on its own thread every ``period`` seconds (R15).

    Its results enter the engine like external input. On a virtual clock
    the engine polls it itself at its period in virtual time.
    """

    #: Seconds between two polls.
    period: float = 0.1
