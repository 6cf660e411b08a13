"""The reference index: every definition and use of a name in a program's ``.pfa`` files.

Built from the syntax trees once pass 1 (load) knows every name, so it
covers lines the emit pass never compiles (a plan group nobody
instantiates, the branch of an ``if`` not taken). Kinds of names:

``entity``   beliefs, goals, actions, sensors (declared or from Python), rules (a ``rule`` line defines its name)
``stage``    ``stage("s")`` defines, ``set_stage("s")`` uses
``group``    ``def g(...):`` defines, ``g(...)`` on a line of its own uses
``const``    ``const C = ...`` defines (per file), ``C`` uses
``include``  ``include "x"``: a use of the file it names

The checker reads it for names defined and never used, the language server
for go-to-definition, references, rename and hover.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ...core.errors import Diagnostic, Severity
from ...core.ir import Span
from ..syntax import tree as S
from ..syntax.frozen import maker
from .snippets import snippet_names

__all__ = ["Ref", "Index", "build_index", "unused_names"]


@dataclass(frozen=True, slots=True)
class Ref:
    """One occurrence of a name: what it names, where, and whether it defines it.

    ``scope`` tells names apart that share a spelling: the file of a constant
    (constants are per file), the resolved path of an included file.
    """

    kind: str
    name: str
    span: Span
    definition: bool = False
    scope: str | None = None

    @property
    def key(self) -> tuple:
        """What two occurrences of the same name share."""
        return (self.kind, self.name, self.scope)


@dataclass(slots=True)
class Index:
    """Every :class:`Ref` of a program, with look-ups by name and by position."""

    refs: list[Ref] = field(default_factory=list)
    own_uses: set = field(default_factory=set)
    """(file, line, column) of each use of a rule's name in the body of a rule of that name: no use by anything else."""
    _by_key: dict[tuple, list[Ref]] = field(default_factory=dict)
    _by_file: dict[str, list[Ref]] = field(default_factory=dict)
    _seen: set = field(default_factory=set)

    def add(self, ref: Ref) -> None:
        """Record ``ref`` (once: the same name at the same place is one occurrence)."""
        s = ref.span
        key = (ref.kind, ref.name, ref.scope)  # ref.key, without the property's call
        mark = (key, s.file, s.line, s.column)
        seen = self._seen
        before = len(seen)
        seen.add(mark)  # (one hash of the mark, where `in` then `add` took two)
        if len(seen) == before:
            return
        same = self._by_key.get(key)
        if same is None:
            self._by_key[key] = [ref]
        else:
            same.append(ref)
        self.refs.append(ref)
        same = self._by_file.get(s.file)
        if same is None:
            self._by_file[s.file] = [ref]
        else:
            same.append(ref)

    def occurrences(self, key: tuple) -> list[Ref]:
        """Every occurrence of the name ``key`` (see :attr:`Ref.key`), definitions first."""
        return sorted(self._by_key.get(key, ()), key=lambda r: (not r.definition, r.span.file, r.span.line, r.span.column))

    def definitions(self, key: tuple) -> list[Ref]:
        """Where the name ``key`` is defined in ``.pfa`` text (none for built-ins and Python names)."""
        return [r for r in self._by_key.get(key, ()) if r.definition]

    def uses(self, key: tuple) -> list[Ref]:
        """Where the name ``key`` is used."""
        return [r for r in self._by_key.get(key, ()) if not r.definition]

    def in_file(self, file: str) -> list[Ref]:
        """The occurrences in ``file``, in no particular order."""
        return list(self._by_file.get(file, ()))

    def at(self, file: str, line: int, column: int) -> Ref | None:
        """The occurrence covering 1-based ``line``:``column`` of ``file`` (its end column included)."""
        for ref in self._by_file.get(file, ()):
            s = ref.span
            if s.line == line and s.column <= column <= (s.end_column or s.column):
                return ref
        return None


# Made by the ten thousand: without the frozen dataclass's __init__ (:mod:`..syntax.frozen`).
_new_ref = maker(Ref)
_new_span = maker(Span)


def build_index(units: list, entities: dict, groups: dict, resolve_include: Any) -> Index:
    """Index every loaded file (``units``: the compiler's :class:`~..compile.model.Unit` list, in load order).

    ``resolve_include(target, from_path)`` gives the file an ``include`` names.
    """
    index = Index()
    for unit in units:
        if unit.tree is not None:
            _Walker(index, unit, entities, groups, resolve_include).lines(unit.tree.statements, frozenset())
    return index


def unused_names(index: Index, root: str, entities: dict) -> list[Diagnostic]:
    """Warnings for names the root file defines and nothing uses: declarations, rules, plan groups, constants.

    A rule's name used only in the bodies of its own rules is not used (one
    warning for a name, at its first definition).

    Included files are libraries (the standard library's groups are not all
    used by every program), so only the root file's own definitions count.
    """
    out = []
    reported: set = set()
    own = index.own_uses
    for ref in index.refs:
        if not ref.definition or ref.span.file != root:
            continue
        key = ref.key
        uses = index.uses(key)
        if own:  # a recursive rule's use of itself is no use
            uses = [u for u in uses if (u.span.file, u.span.line, u.span.column) not in own]
        if uses or key in reported:
            continue
        reported.add(key)
        if ref.kind == "entity":
            ent = entities.get(ref.name)
            if ent is None or ent.origin != "pfa":
                continue
            what = f"rule `{ref.name}` is defined" if ent.kind.value == "rule" else f"{ent.kind.value} `{ref.name}` is declared"
        elif ref.kind == "group":
            what = f"plan group `{ref.name}` is defined"
        elif ref.kind == "const":
            what = f"constant `{ref.name}` is defined"
        else:
            continue
        out.append(Diagnostic(Severity.WARNING, f"{what} but never used", ref.span, "remove it, or use it", "unused-name"))
    return out


#: The actions that send a message, and where the message's name is among their arguments.
_SENDS = {"send": 2, "broadcast": 1}


def _inner(span: Span) -> Span:
    """The span of a string literal's text, without its quotes."""
    if span.end_column is not None and span.end_column - span.column >= 2:
        return Span(span.file, span.line, span.column + 1, span.line, span.end_column - 1)
    return span


class _Walker:
    """Walks one file's syntax, recording what each name it meets stands for."""

    def __init__(self, index: Index, unit: Any, entities: dict, groups: dict, resolve_include: Any) -> None:
        self.index = index
        self.unit = unit
        self.entities = entities
        self.groups = groups
        self.resolve_include = resolve_include

    def ref(self, kind: str, name: str, span: Span | None, definition: bool = False, scope: str | None = None) -> None:
        if span is not None:
            self.index.add(_new_ref(kind, name, span, definition, scope))

    def lines(self, lines: tuple, params: frozenset) -> None:
        for st in lines:
            self.line(st, params)

    def line(self, st: Any, params: frozenset) -> None:
        if isinstance(st, S.Plan):
            self.call(st.head, params)
            for item in st.context:  # (conditions(), inline for the commonest conditions)
                kind = type(item)
                if kind is S.Call:
                    self.call(item, params)
                elif kind is S.GuardText:
                    self.python(item.expr, item.expr_span, params, "eval")
                else:
                    self.conditions((item,), params)
            if isinstance(st.body, S.Name):
                self.name(st.body, params)
            else:
                for item in st.body:
                    self.step(item, params)
        elif isinstance(st, S.RuleLine):
            head = st.head
            self.ref("entity", head.name, head.name_span, True)
            before = len(self.index.refs)
            self.conditions(st.body, params)
            for ref in self.index.refs[before:]:
                if ref.kind == "entity" and ref.name == head.name:
                    self.index.own_uses.add((ref.span.file, ref.span.line, ref.span.column))
        elif isinstance(st, S.Instance):
            if st.call.name in self.groups and st.call.name not in params:
                self.ref("group", st.call.name, st.call.name_span)
            else:
                self.call(st.call, params)
                return
            for a in st.call.args:
                self.value(a, params)
        elif isinstance(st, S.Stage):
            if st.name.value is not None:
                self.ref("stage", st.name.value, _inner(st.name.span) if st.name.span else None, True)
        elif isinstance(st, S.Decl):
            for item in st.items:
                self.ref("entity", item.name, item.span, True)
        elif isinstance(st, S.Ros2) and st.target is not None:  # a ROS 2 binding defines what it names
            for target in (st.target, *(answer for _, answer, _ in st.answers)):
                self.ref("entity", target.name, target.span, True)
        elif isinstance(st, S.Const):
            self.ref("const", st.name, st.span, True, self.unit.path)
            self.value(st.value, params)
        elif isinstance(st, S.Option):
            self.value(st.value, params)
        elif isinstance(st, S.Def):
            self.ref("group", st.name, st.span, True)
            self.lines(st.body, params | frozenset(st.params))
        elif isinstance(st, S.If):
            for cond, span, body in st.branches:
                if cond is not None:
                    self.python(cond, span, params, "eval")
                self.lines(body, params)
        elif isinstance(st, S.Include):
            target = self.resolve_include(st.target.value, self.unit.path)
            if target is not None:
                self.ref("include", st.target.value, st.target.span, False, str(target))
        elif isinstance(st, (S.SensorLine, S.Believe, S.AchieveLine)):
            self.call(st.call, params)
        elif isinstance(st, S.Accept):
            for _, item in st.items:
                if item.name in self.entities:
                    self.ref("entity", item.name, item.span)
        elif isinstance(st, S.ProfetaCall):
            for a in st.args:
                self.value(a, params)

    def conditions(self, items: tuple, params: frozenset) -> None:
        """A context's calls and guards, inside ``not`` and ``|`` too."""
        for item in items:
            kind = type(item)
            if kind is S.Call:
                self.call(item, params)
            elif kind is S.GuardText:
                self.python(item.expr, item.expr_span, params, "eval")
            elif kind is S.NotCond:
                self.conditions(item.items, params)
            elif kind is S.OrCond:
                for alternative in item.alternatives:
                    self.conditions(alternative, params)

    def step(self, item: Any, params: frozenset) -> None:
        kind = type(item)
        if kind is S.Call:  # the commonest step, straight to what value() would do
            self.call(item, params)
        elif kind is S.Signed:
            self.call(item.call, params)
        elif isinstance(item, S.Str):
            self.python(item.value, item.span, params, "exec", quoted=True, raw=item.raw)
        elif isinstance(item, (S.Name, S.Call, S.Signed)):
            self.value(item, params)

    def call(self, call: S.Call, params: frozenset) -> None:
        if call.name == "set_stage" and call.name not in params:
            if len(call.args) == 1 and isinstance(call.args[0], S.Str) and call.args[0].span is not None:
                self.ref("stage", call.args[0].value, _inner(call.args[0].span))
                return
        elif call.name not in params:
            if call.name in self.entities:
                self.ref("entity", call.name, call.name_span)
            elif call.name in self.groups:
                self.ref("group", call.name, call.name_span)
            if call.name in _SENDS:  # send("P", "signal", "pong", X) uses `pong`: the check asks it declared (R23)
                at = _SENDS[call.name]
                if len(call.args) > at and isinstance(call.args[at], S.Str) and call.args[at].value in self.entities:
                    self.ref("entity", call.args[at].value, _inner(call.args[at].span) if call.args[at].span else None)
        for a in call.args:
            kind = type(a)
            if kind is not S.Str and kind is not S.Num:  # literals name nothing
                self.value(a, params)

    def value(self, node: Any, params: frozenset) -> None:
        if isinstance(node, S.Name):
            self.name(node, params)
        elif isinstance(node, (S.ListV, S.TupleV)):
            for i in node.items:
                self.value(i, params)
        elif isinstance(node, S.Call):
            self.call(node, params)
        elif isinstance(node, S.Signed):
            self.call(node.call, params)

    def name(self, node: S.Name, params: frozenset) -> None:
        name = node.id
        if name in params:
            return
        if name in self.unit.consts:
            self.ref("const", name, node.span, False, self.unit.path)
        elif name in self.entities:
            self.ref("entity", name, node.span)
        elif name in self.groups:
            self.ref("group", name, node.span)

    def python(self, source: str, span: Span | None, params: frozenset, mode: str, *, quoted: bool = False,
               raw: str | None = None) -> None:
        """Constants and entity names read by a guard, condition or statement (on its first line)."""
        if span is None:
            return
        offset = 0
        if quoted:
            if raw is None or raw[:1] not in "\"'" or "\n" in source:
                return
            offset = 3 if raw[:3] in ('"""', "'''") else 1
        text = source.strip() if mode == "eval" else source.strip(" \t")
        lead = len(source) - len(source.lstrip(" \t"))
        try:
            found, _ = snippet_names(text, mode)
        except (SyntaxError, RecursionError, MemoryError):  # too deep for Python: the compiler says so
            return
        names = _first_line_names(found, text)
        consts = self.unit.consts
        for node, col in names:
            if node in params:
                continue
            if node in consts:
                kind, scope = "const", self.unit.path
            elif node in self.entities and mode == "eval":
                kind, scope = "entity", None
            else:
                continue  # a variable, a Python name: nothing the index knows (and no span to make)
            start = span.column + offset + lead + col
            self.ref(kind, node, _new_span(span.file, span.line, start, span.line, start + len(node)), False, scope)


def _first_line_names(found: tuple, text: str) -> list[tuple[str, int]]:
    """(name, character column) of each name read on the first line (``ast`` counts UTF-8 bytes)."""
    first = text.split("\n", 1)[0]
    if first.isascii():
        return [(name, col) for name, stored, lineno, col in found if lineno == 1 and not stored]
    raw = first.encode("utf-8")
    return [
        (name, len(raw[:col].decode("utf-8", "replace")))
        for name, stored, lineno, col in found
        if lineno == 1 and not stored
    ]
