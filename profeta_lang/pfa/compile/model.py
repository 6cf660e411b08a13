"""What the ``.pfa`` compiler's passes share: entities, loaded files, the result, and small helpers.

Nothing here compiles anything; :mod:`.compiler` puts the passes together.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ...core import ir
from ...core.entities import (
    Action,
    AsyncAction,
    AsyncSensor,
    Belief,
    Goal,
    Reactor,
    Rule,
    Sensor,
    SingletonBelief,
)
from ...core.errors import Diagnostic, Severity
from ...core.ir import BeliefKind, DeclKind, Span
from ..syntax import tree as S

#: Program options a runner honours, with what they mean.
KNOWN_OPTIONS = {
    "virtual_time": "run on a virtual clock by default (simulated worlds)",
    "poll_period": "seconds between sensor polls while idle",
    "max_cycles": "default cycle limit for `profeta run`",
    "wall_timeout": "default wall-time limit in seconds for `profeta run`",
    "cycle_time_limit": "the watchdog's time budget for one cycle, in seconds (0: none)",
    "cycle_step_limit": "the watchdog's step budget for one cycle (0: none)",
    "name": "the agent's name, how its peers send to it",
    "ask_timeout": "seconds an ask to one agent waits for its answer before ask_failed (R35; 0 or None: no limit)",
    "stop_time_limit": "real seconds the stop plans (+stopping(Why), R37) may run in all (default 2; 0 or None: none)",
    "use_sim_time": "ROS 2: drive the engine's clock from /clock (a simulator's time)",
}

_BASES = {Action, AsyncAction, Sensor, AsyncSensor, Belief, SingletonBelief, Reactor, Goal, Rule}
KIND_OF_DECL = {
    "belief": DeclKind.BELIEF,
    "singleton": DeclKind.SINGLETON,
    "reactor": DeclKind.REACTOR,
    "goal": DeclKind.GOAL,
    "action": DeclKind.ACTION,
}
BELIEF_KINDS = {
    DeclKind.BELIEF: BeliefKind.BELIEF,
    DeclKind.SINGLETON: BeliefKind.SINGLETON,
    DeclKind.REACTOR: BeliefKind.REACTOR,
}
KIND_WORDS = {
    DeclKind.BELIEF: "a belief",
    DeclKind.SINGLETON: "a singleton belief",
    DeclKind.REACTOR: "a reactor",
    DeclKind.GOAL: "a goal",
    DeclKind.ACTION: "an action",
    DeclKind.SENSOR: "a sensor",
    DeclKind.RULE: "a rule",
}
LITERAL_NAMES = {"True": True, "False": False, "None": None}
MAX_EXPANSION_DEPTH = 50


def stdlib_dir() -> Path:
    """Where the standard ``.pfa`` library is: inside the installed package, else in the checkout."""
    here = Path(__file__).resolve().parents[2]  # profeta_lang/
    installed = here / "_data" / "stdlib"
    if installed.is_dir():
        return installed
    return here.parent / "stdlib"


def kind_of_class(cls: Any) -> DeclKind | None:
    """What a Python class stands for in plans, or None when it is not an entity class."""
    if not isinstance(cls, type) or cls in _BASES:
        return None
    if issubclass(cls, Action):
        return DeclKind.ACTION
    if issubclass(cls, Sensor):
        return DeclKind.SENSOR
    if issubclass(cls, Reactor):
        return DeclKind.REACTOR
    if issubclass(cls, SingletonBelief):
        return DeclKind.SINGLETON
    if issubclass(cls, Belief):
        return DeclKind.BELIEF
    if issubclass(cls, Goal):
        return DeclKind.GOAL
    if issubclass(cls, Rule):
        return DeclKind.RULE
    return None


def atom_name_of(cls: type) -> str:
    """The name a class's instances carry in atoms (``name`` for beliefs, goals and rules)."""
    if issubclass(cls, (Belief, Goal, Rule)):
        return cls.name
    return cls.__name__


@dataclass(slots=True)
class Entity:
    """A name plans can use: its kind, arity (None: any), class and where it was declared."""

    name: str
    kind: DeclKind
    arity: int | None
    cls: Any
    span: Span | None
    origin: str
    """``builtin``, ``python`` (imported) or ``pfa`` (declared in a file)."""

    @property
    def belief_kind(self) -> BeliefKind | None:
        return BELIEF_KINDS.get(self.kind)

    @property
    def is_belief(self) -> bool:
        return self.kind in BELIEF_KINDS


@dataclass(slots=True)
class BodyList:
    """A list given to a plan group: its items stay syntax until the group uses them."""

    items: tuple
    env: dict
    unit: "Unit"
    span: Span | None

    def __repr__(self) -> str:  # pragma: no cover - debugging aid
        return f"BodyList({len(self.items)} items)"


@dataclass(slots=True)
class Thunk:
    """A call (or ``+b``/``-b``) given to a group, compiled where it is used."""

    node: Any
    env: dict
    unit: "Unit"


@dataclass(slots=True)
class Unit:
    """One loaded file: its syntax, its Python namespace and its constants."""

    path: str
    tree: S.File | None
    namespace: dict
    consts: dict = field(default_factory=dict)


@dataclass(slots=True)
class Compiled:
    """What compiling a program gives: the IR (None when it has errors) and every finding."""

    program: ir.Program | None
    diagnostics: list[Diagnostic]
    stages: dict[str, Span | None] = field(default_factory=dict)
    """Every ``stage(...)`` line, by name."""
    arg_spans: dict[int, tuple] = field(default_factory=dict)
    """id(atom) -> the span of each argument, for the checker."""
    entities: dict[str, Entity] = field(default_factory=dict)
    plans: tuple[ir.Plan, ...] = ()
    """The plans compiled, even when other lines have errors."""
    plan_sites: dict[int, str] = field(default_factory=dict)
    """id(plan) -> where its plan group was instantiated."""
    constants: dict[str, Any] = field(default_factory=dict)
    """The root file's ``const`` values, by name (for a REPL typing terms)."""
    index: Any = None
    """The :class:`~..analysis.index.Index` of every name's definitions and uses."""
    files: tuple[str, ...] = ()
    """The paths of the program's files, the root first, then what it includes."""
    units: tuple = ()
    """The loaded files (:class:`Unit`), in the same order: their syntax and constants."""
    groups: dict = field(default_factory=dict)
    """Plan group name -> (its ``def`` syntax, the :class:`Unit` defining it)."""
    rules: tuple[ir.Rule, ...] = ()
    """The rules compiled, in program order, even when other lines have errors (R27)."""

    @property
    def ok(self) -> bool:
        return not any(d.severity is Severity.ERROR for d in self.diagnostics)


class PlanError(Exception):
    """Internal: abandon the current line (the diagnostic is already recorded)."""


def with_site(hint: str | None, site: str) -> str:
    note = f"in the plan group instantiated by {site}"
    return f"{hint} ({note})" if hint else note


def describe_value(value: Any) -> str:
    if isinstance(value, BodyList):
        return "a list"
    if isinstance(value, Thunk):
        return "a plan step"
    if isinstance(value, str):
        return f'the string "{value}"'
    return repr(value)


def py_value(value: Any) -> Any:
    """The value a group parameter has for the Python inside the group (guards, `if`)."""
    if isinstance(value, BodyList):
        return [py_value(v) for v in value.items if not isinstance(v, (S.Call, S.Signed))]
    if isinstance(value, Thunk):
        return value
    if isinstance(value, (S.Str, S.Num)):
        return value.value
    return value

