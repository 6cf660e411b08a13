"""Writing a plan's module: its lines and constants (:class:`PlanSource`), what its body knows of the bindings (:class:`Bound`), and small helpers."""

from __future__ import annotations

from typing import Any

from ...core import ir
from ...core.terms import Var, format_term

__all__ = ["PlanSource", "Bound", "one_line", "indented", "show_value", "where", "step_span", "var_names", "local_name",
           "dict_of", "write_block"]


class PlanSource:
    """A plan's generated module: its text and the constants ``make(C)`` is given."""

    __slots__ = ("lines", "consts", "names", "labels", "comments")

    def __init__(self, comments: bool = True) -> None:
        self.comments = comments  # False: only the code (what build() compiles; faster to write)
        self.lines: list[str] = []
        self.consts: list[Any] = []
        self.names: dict[int, str] = {}  # id(value) -> the name it got, for values used twice
        self.labels: list[str | None] = []  # what each constant is, in words, for --show

    def comment(self, text: Any) -> None:
        """Write a comment line; ``text()`` makes it (only when comments are written)."""
        if self.comments:
            self.lines.append(one_line(text()))

    def const(self, value: Any, label: Any = None) -> str:
        """The name ``value`` is passed under (``c0``, ``c1``...); ``label()`` says what it is, for --show."""
        key = id(value)
        name = self.names.get(key)
        if name is None:
            name = self.names[key] = f"c{len(self.consts)}"
            self.consts.append(value)
            self.labels.append(label if self.comments else None)
        return name

    def code(self) -> str:
        """The source without comments: what is compiled, and the cache key."""
        if not self.comments:
            return "\n".join(self.lines) + "\n"
        return "\n".join(line for line in self.lines if not line.lstrip().startswith("#")) + "\n"

    def text(self) -> str:
        """The source with its comments and the constants written out (``profeta compile --show``)."""
        out = []
        for line in self.lines:
            out.append(line)
            if line.startswith("    (c0") or line == "    () = C":
                for i, value in enumerate(self.consts):
                    label = self.labels[i]
                    out.append(one_line(f"    #   c{i} = {label() if label is not None else show_value(value)}"))
        return "\n".join(out) + "\n"


class Bound:
    """What the generated body knows of the bindings at a step."""

    def __init__(self, surely: list[str]):
        self.surely = set(surely)  # bound for certain
        self.maybe = set(surely)  # possibly bound (a statement may bind or unbind)
        self.assigned: list[str] = []  # what the statements written as `b[...] = ...` assign, in order
        self.opaque = False  # True once a statement runs over the module: the bindings' names are not known


def one_line(comment: str) -> str:
    """A comment kept on its line (a statement's text may hold newlines)."""
    return comment.replace("\r", "\\r").replace("\n", "\\n")


def indented(text: str, ind: str) -> str:
    """``text`` (lines) with each line indented by ``ind``."""
    return "".join(ind + line + "\n" for line in text.splitlines())


def show_value(value: Any) -> str:
    if isinstance(value, (ir.Guard,)):
        return f"guard {value.source}"
    if isinstance(value, (str, int, float, bool, type(None))):
        return repr(value)
    if isinstance(value, tuple) and all(isinstance(v, (str, int, float, bool, type(None))) for v in value):
        return repr(value)
    if isinstance(value, ir.Plan):
        return "the plan"
    if isinstance(value, (ir.ActionCall, ir.AddBelief, ir.DelBelief, ir.Achieve, ir.DropGoal, ir.SetStage, ir.Statement)):
        return f"step {value}"
    if isinstance(value, ir.BeliefKind):
        return f"BeliefKind.{value.name}"
    if isinstance(value, tuple):
        return "(" + ", ".join(format_term(v) for v in value) + ("," if len(value) == 1 else "") + ")"
    name = getattr(value, "__qualname__", None) or type(value).__name__
    return f"<{name}>"


def where(span: ir.Span | None) -> str:
    return str(span) if span is not None else "<no position>"


def step_span(step: ir.Step) -> ir.Span | None:
    span = getattr(step, "span", None)
    if span is None:
        span = getattr(getattr(step, "atom", None), "span", None)
    return span


def var_names(args: tuple) -> list[str]:
    """The variables of ``args`` in order of first occurrence, ``_`` left out."""
    names: list[str] = []
    for a in args:
        if type(a) is Var and a.name != "_" and a.name not in names:
            names.append(a.name)
    return names


def local_name(name: str) -> str:
    """The Python local a plan variable is held in (prefixed: a variable may be named like a builtin).

    Variables of the DSL and of ``.pfa`` files are identifiers; IR made by
    hand may name one otherwise, which is spelled out character by character.
    """
    local = "v_" + name
    if local.isidentifier():
        return local
    return "v__" + "".join(c if c.isalnum() else f"_{ord(c):x}_" for c in name)


def dict_of(names: list[str]) -> str:
    return "{" + ", ".join(f"{name!r}: {local_name(name)}" for name in names) + "}"


def write_block(w: Any, ind: str, template: str, **fields: Any) -> None:
    """Write ``template`` filled with ``fields``, each line indented by ``ind``."""
    for line in template.format(**fields).splitlines():
        if line.strip():  # (a field left empty)
            w(ind + line)

