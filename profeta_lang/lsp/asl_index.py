"""An ``.asl`` program for the editor: each file's clauses (plans, rules, initial beliefs and goals) with spans, and its names.

Built from the open document and the files it includes (the open text of
an included file counts, as for ``.pfa``). Each file is parsed with the
``.asl`` grammar and built clause by clause (:class:`~profeta_lang.asl.build.Builder`),
so a clause the builder refuses leaves the others; a text that does not
parse is cut into its top-level clauses (:mod:`.asl_scan`) and each is
parsed on its own, so while one clause is being typed the rest of the file
still has its plans. The names come from the token scan, which needs no
parse at all; a clause that neither parses nor builds (being typed, or
beyond what the builder runs yet: namespaces, ``<:``) gets a clause made
from its names, so it is still in the outline and a goal still finds it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from lark.exceptions import LarkError

from ..asl.build import Builder, Include
from ..asl.grammar import parse_tree
from ..asl.load import Loader
from ..core.ir import Span
from ..engine.asl.terms import to_text
from ..engine.asl.text import rule_text, trigger_text
from .asl_scan import Occ, Scan, scan

__all__ = ["Clause", "AslFile", "AslIndex", "build_index"]


@dataclass
class Clause:
    """One top-level component: ``kind`` ``plan``, ``rule``, ``belief``, ``goal`` or ``include``."""

    kind: str
    span: Span
    name: str
    """The functor (a plan's trigger literal's, a rule's head's), or the file an include names."""
    arity: int | None
    text: str
    """How Jason prints it: ``+!g(X)``, ``p(X) :- q(X)``, ``count(0)``, ``!start``."""
    label: str | None = None
    op: str = ""
    """A plan's ``+`` / ``-`` / ``^``."""
    trigger_kind: str = ""
    """A plan's ``belief``, ``achieve`` or ``test``."""
    target: str | None = None
    """An include's file, found (None when it is not)."""


@dataclass
class AslFile:
    """One file of the program: its text, its clauses and its names."""

    path: str
    text: str
    clauses: list[Clause]
    scan: Scan
    parsed: bool
    """True when the whole text parsed (else its clauses were parsed one by one)."""


@dataclass
class AslIndex:
    """The files of one ``.asl`` program, the root first, then its includes as met."""

    root: str
    files: dict[str, AslFile] = field(default_factory=dict)

    def clauses(self) -> list[Clause]:
        return [c for f in self.files.values() for c in f.clauses]

    def occs(self) -> list[Occ]:
        return [o for f in self.files.values() for o in f.scan.occs]

    def plans(self, kind: str, name: str, arity: int | None, op: str | None = None) -> list[Clause]:
        """The plans whose trigger is of ``kind`` for ``name`` (any arity when ``arity`` is None)."""
        return [c for c in self.clauses() if c.kind == "plan" and c.trigger_kind == kind and c.name == name
                and (arity is None or c.arity == arity) and (op is None or c.op == op)]

    def of(self, kind: str, name: str, arity: int | None) -> list[Clause]:
        """The rules, initial beliefs or initial goals (``kind``) of ``name``."""
        return [c for c in self.clauses() if c.kind == kind and c.name == name and (arity is None or c.arity == arity)]


def _label(plan: Any) -> str | None:
    lab = plan.label
    if lab is None or not getattr(lab, "functor", ""):
        return None
    return lab.functor


def _clause(item: Any) -> Clause | None:
    kind = item[0]
    if kind == "plan":
        plan = item[1]
        lit = plan.trigger.literal
        return Clause("plan", plan.span, getattr(lit, "functor", "_"), getattr(lit, "arity", None),
                      trigger_text(plan.trigger), _label(plan), plan.trigger.op, plan.trigger.kind)
    if kind == "rule":
        rule = item[1]
        return Clause("rule", rule.span, rule.head.functor, rule.head.arity, rule_text(rule))
    if kind in ("belief", "goal"):
        lit, span = item[1], item[2]
        return Clause(kind, span, lit.functor, lit.arity, ("!" if kind == "goal" else "") + to_text(lit))
    if kind == "include":
        inc: Include = item[1]
        return Clause("include", inc.span, inc.file, None, f'{{ include("{inc.file}") }}')
    return None


def _build(builder: Builder, tree: Any, out: list[Clause]) -> None:
    for child in tree.children:
        try:
            item = builder.component(child)
        except Exception:  # noqa: BLE001  a clause the builder refuses is in the diagnostics; the editor keeps the rest
            continue
        c = _clause(item)
        if c is not None:
            out.append(c)


def read_clauses(text: str, path: str, sc: Scan) -> tuple[list[Clause], bool]:
    """The clauses of ``text``: of the whole text when it parses, else of each top-level clause that does."""
    out: list[Clause] = []
    try:
        tree = parse_tree(text)
    except LarkError:
        tree = None
    if tree is not None:
        _build(Builder(path, text), tree, out)
        return out, True
    for start, end in sc.clauses:
        # The clause alone, where it stands: the text before it blanked (its line breaks kept), so spans are the file's.
        before = text[:start]
        padded = "".join(c if c == "\n" else " " for c in before) + text[start:end]
        try:
            tree = parse_tree(padded)
        except LarkError:
            continue
        _build(Builder(path, padded), tree, out)
    return out, False


_MARK = {"belief": "", "achieve": "!", "test": "?"}


def _offset_span(text: str, path: str, start: int, end: int) -> Span:
    line = text.count("\n", 0, start) + 1
    end_line = line + text.count("\n", start, end)
    return Span(path, line, start - (text.rfind("\n", 0, start) + 1) + 1, end_line, end - (text.rfind("\n", 0, end) + 1) + 1)


def _from_names(text: str, path: str, sc: Scan, index: int, start: int, end: int) -> Clause | None:
    """A clause the parser or the builder refused, as far as its names say what it is."""
    occs = [o for o in sc.occs if o.clause == index]
    span = _offset_span(text, path, start, end)
    label = next((o.name for o in occs if o.role == "label"), None)
    for o in occs:
        arity = "" if o.arity in (0, None) else f"/{o.arity}"
        if o.role == "trigger":
            return Clause("plan", span, o.name, o.arity, f"{o.op}{_MARK[o.kind]}{o.name}{arity}", label, o.op, o.kind)
        if o.role in ("fact", "head"):
            return Clause("rule" if o.role == "head" else "belief", span, o.name, o.arity, f"{o.name}{arity}")
        if o.role == "initial":
            return Clause("goal", span, o.name, o.arity, f"!{o.name}{arity}")
        if o.role not in ("label", "literal"):
            return None
    return None


def _fill(text: str, path: str, sc: Scan, clauses: list[Clause]) -> list[Clause]:
    """``clauses`` and, for each top-level clause of the scan that none starts in, one made from its names."""
    starts = {(c.span.line, c.span.column) for c in clauses}
    out = list(clauses)
    for i, (start, end) in enumerate(sc.clauses):
        span = _offset_span(text, path, start, start)
        if (span.line, span.column) not in starts:
            made = _from_names(text, path, sc, i, start, end)
            if made is not None:
                out.append(made)
    return sorted(out, key=lambda c: (c.span.line, c.span.column))


def build_index(root: str, text_of: Callable[[str], str | None]) -> AslIndex:
    """The program of the file ``root``; ``text_of(path)`` gives a file's text (an open document's, else the file's)."""
    index = AslIndex(root)
    loader = Loader()
    todo = [root]
    while todo:
        path = todo.pop(0)
        if path in index.files:
            continue
        text = text_of(path)
        if text is None:
            continue
        sc = scan(text, path)
        clauses, parsed = read_clauses(text, path, sc)
        clauses = _fill(text, path, sc, clauses)
        index.files[path] = AslFile(path, text, clauses, sc, parsed)
        for c in clauses:
            if c.kind == "include":
                found, _tried = loader.find(c.name, path)
                if found is not None:
                    c.target = str(Path(found).resolve())
                    todo.append(c.target)
    return index
