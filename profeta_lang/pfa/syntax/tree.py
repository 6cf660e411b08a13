"""The syntax tree of a ``.pfa`` file: what the parser builds, before names mean anything.

Every node is a frozen dataclass with the :class:`~profeta_lang.core.ir.Span` it
came from. The compiler (:mod:`..compile.compiler`) turns these into the Plan IR;
the formatter and the checker read them too.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Union

from ...core.ir import Span

__all__ = [
    "Accept",
    "Str",
    "Num",
    "Name",
    "ListV",
    "TupleV",
    "Call",
    "Signed",
    "GuardText",
    "NotCond",
    "OrCond",
    "context_leaves",
    "Value",
    "Plan",
    "RuleLine",
    "Instance",
    "Stage",
    "Decl",
    "DeclItem",
    "ImportModule",
    "ImportFrom",
    "Include",
    "SensorLine",
    "Const",
    "Option",
    "Believe",
    "AchieveLine",
    "ProfetaCall",
    "Pass",
    "Def",
    "If",
    "RosTarget",
    "Ros2",
    "Statement",
    "File",
]


def _span() -> Any:
    return field(default=None, compare=False)


# ---------------------------------------------------------------- values


@dataclass(frozen=True, slots=True)
class Str:
    """A Python string literal; ``value`` is what it means, ``raw`` how it was written."""

    value: str
    raw: str
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Num:
    """A number literal (with its sign, if written)."""

    value: Any
    raw: str
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Name:
    """A bare name: a constant, a group parameter, ``True``/``False``/``None`` or an entity."""

    id: str
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class ListV:
    """``[ ... ]`` as a value (a list argument, or body items given to a group)."""

    items: tuple
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class TupleV:
    """``(a, b)`` as a value: a Python tuple."""

    items: tuple
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Call:
    """``name(args)``: a belief, goal, action, sensor, group instance or ``set_stage``."""

    name: str
    args: tuple
    span: Span | None = _span()
    name_span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Signed:
    """``+call`` or ``-call``."""

    sign: str
    call: Call
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class GuardText:
    """``(lambda: <expr>)``: ``expr`` is the Python text; ``expr_span`` where it starts."""

    expr: str
    raw: str
    span: Span | None = _span()
    expr_span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class NotCond:
    """``not c`` in a context: ``items`` is the conjunction negated (a call, a guard, or a bracketed context's items)."""

    items: tuple
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class OrCond:
    """``a | b`` in a context: ``alternatives`` are conjunctions (tuples of conditions)."""

    alternatives: tuple
    span: Span | None = _span()


def context_leaves(items: tuple):
    """Every call and guard of a context (its items, or a conjunction inside it), ``not`` and ``|`` looked through, in order."""
    for item in items:
        kind = type(item)
        if kind is NotCond:
            yield from context_leaves(item.items)
        elif kind is OrCond:
            for alternative in item.alternatives:
                yield from context_leaves(alternative)
        else:
            yield item


Value = Union[Str, Num, Name, ListV, TupleV, Call, Signed]


# ---------------------------------------------------------------- lines


@dataclass(frozen=True, slots=True)
class Plan:
    """``[sign]head [/ context] >> body``; ``body`` is a tuple of items or a :class:`Name`."""

    sign: str
    head: Call
    context: tuple
    body: Any
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class RuleLine:
    """``rule head :- body``: the head a call, the body a context's items (R27)."""

    head: Call
    body: tuple
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Instance:
    """A plan-group instance (or a stray call): ``drive_and_avoid(move_to, "c8", [])``."""

    call: Call
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Stage:
    """``stage("name")``: the plans after it belong to that stage."""

    name: Str
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class DeclItem:
    """``name/arity`` in a declaration; ``arity`` None when it was left out (an error)."""

    name: str
    arity: int | None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Decl:
    """``belief a/1, b/2`` (or singleton, reactor, goal, action)."""

    kind: str
    items: tuple[DeclItem, ...]
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Accept:
    """``accept tell pallet/2, signal bump/0 [from "a", "b"]``: what peers may send (R23)."""

    items: tuple[tuple[str, DeclItem], ...]
    senders: tuple[str, ...] | None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class ImportModule:
    """``import pkg.mod [as alias]``."""

    module: str
    alias: str | None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class ImportFrom:
    """``from mod import a, b as c`` or ``from mod import *`` (``names`` empty, ``star`` True)."""

    module: str
    names: tuple[tuple[str, str | None], ...]
    star: bool
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Include:
    """``include "nav"`` (stdlib) or ``include "path/file.pfa"`` (relative to this file)."""

    target: Str
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class SensorLine:
    """``sensor PoseSensor(args)``."""

    call: Call
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Const:
    """``const NAME = value``."""

    name: str
    value: Any
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Option:
    """``option name = value``: a program setting such as ``virtual_time``."""

    name: str
    value: Any
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Believe:
    """``believe b(...)``: an initial belief."""

    call: Call
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class AchieveLine:
    """``achieve g(...)``: an initial goal."""

    call: Call
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class ProfetaCall:
    """``PROFETA.method(args)``: the paper's spelling of setup lines."""

    method: str
    args: tuple
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Pass:
    """``pass``: an empty group body."""

    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Def:
    """``def name(params):`` and its indented lines: a parameterised plan group."""

    name: str
    params: tuple[str, ...]
    body: tuple
    span: Span | None = _span()
    param_spans: tuple = field(default=(), compare=False)


@dataclass(frozen=True, slots=True)
class If:
    """``if cond: ... elif cond: ... else: ...``; branches are (cond, cond_span, lines); cond None for else."""

    branches: tuple
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class RosTarget:
    """The program's side of a ``ros2`` line: ``pose(x, y)``, ``pose`` (every leaf field) or ``pallet/2``.

    ``fields`` holds ``(path, span)`` pairs, None when every leaf field is
    meant; ``arity`` is the N of ``name/N`` (with ``convert``).
    """

    name: str
    fields: tuple | None
    arity: int | None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Ros2:
    """``ros2 topic|publish|service|action|node ...``: a ROS 2 binding (docs/ros2.md).

    ``answers`` are ``(word, RosTarget, span)`` (``reply``, ``feedback``...);
    ``options`` are ``(word, value, span)`` (``qos``, ``depth``, ``timeout``...).
    """

    kind: str
    endpoint: Str
    type_name: str | None
    type_span: Span | None
    belief: str | None
    target: RosTarget | None
    answers: tuple
    options: tuple
    span: Span | None = _span()


Statement = Union[
    Plan,
    RuleLine,
    Instance,
    Stage,
    Decl,
    ImportModule,
    ImportFrom,
    Include,
    SensorLine,
    Const,
    Option,
    Believe,
    AchieveLine,
    ProfetaCall,
    Pass,
    Def,
    If,
    Ros2,
]


@dataclass(frozen=True, slots=True)
class File:
    """A parsed file: its lines in order."""

    path: str
    statements: tuple
