"""Hover, go to definition, find references and rename in ``.asl`` files: readings of an :class:`~.asl_index.AslIndex`.

The name at the cursor comes from the token scan (:mod:`.asl_scan`), what
it refers to from the program's clauses: ``!g(X)`` goes to the plans for
``+!g/1`` (``-!g/1`` after them), a belief in a context to the initial
beliefs and the rules of its name and arity, ``{ include("f.asl") }`` to
the file, ``.print`` to the Python that runs it.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Callable

from lsprotocol import types as T

from ..core.ir import Span
from .asl_docs import ActionDoc, functions, internal_actions
from .asl_index import AslIndex, Clause
from .asl_scan import Occ
from .convert import Lines, uri_of
from .navigate import RenameRefused

__all__ = ["occ_at", "hover", "definition", "references", "rename", "AslRenameRefused"]

LinesOf = Callable[[str], Lines]
_GOAL_ROLES = {"goal", "initial"}
_BELIEF_ROLES = {"belief", "fact", "head", "literal"}
_ATOM = re.compile(r"[a-z][A-Za-z0-9_]*\Z")
_VAR = re.compile(r"[A-Z_][A-Za-z0-9_]*\Z")
_MAX = 30


def occ_at(index: AslIndex, path: str, line: int, column: int) -> Occ | None:
    """The name at 1-based ``line``:``column`` of ``path``."""
    f = index.files.get(path)
    return f.scan.at(line, column) if f is not None else None


def _is_goal(o: Occ) -> bool:
    return o.role in _GOAL_ROLES or (o.role == "trigger" and o.kind == "achieve")


def _is_test(o: Occ) -> bool:
    return o.role == "test" or (o.role == "trigger" and o.kind == "test")


def _key(name: str, arity: int | None) -> str:
    return f"{name}/{'?' if arity is None else arity}"


def _where(c: Clause | Occ, root: str) -> str:
    span = c.span
    file = "" if span.file == root else f"{Path(span.file).name}:"
    return f"line {file}{span.line}" if not file else f"{file}{span.line}"


def _listing(title: str, items: list[str]) -> list[str]:
    if not items:
        return []
    out = [f"{title}:"] + [f"* {i}" for i in items[:_MAX]]
    if len(items) > _MAX:
        out.append(f"* ... and {len(items) - _MAX} more")
    return out


def _plan_line(c: Clause, root: str) -> str:
    label = f"`@{c.label}` " if c.label else ""
    return f"{label}`{c.text}` ({_where(c, root)})"


# ---------------------------------------------------------------- hover


def _doc_block(signature: str, what: str, parts: list[str]) -> str:
    text = f"```\n{signature}\n```\n*{what}*"
    body = "\n".join(p for p in parts if p is not None)
    return f"{text}\n\n{body}" if body else text


def action_doc(name: str) -> ActionDoc | None:
    """The doc of an internal action or an arithmetic function by name (``.print``, ``math.abs``)."""
    return internal_actions().get(name) or functions().get(name)


def hover(index: AslIndex, path: str, line: int, column: int) -> str | None:
    """Markdown about the name at the cursor, or None."""
    o = occ_at(index, path, line, column)
    if o is None:
        return None
    root = index.root
    if o.role == "internal" or (o.role == "literal" and "." in o.name):
        doc = action_doc(o.name)
        if doc is None:
            return None
        what = doc.kind + (f", {doc.arity} argument{'s' if doc.arity != '1' else ''}" if doc.arity else "")
        return _doc_block(doc.signature, what, [doc.doc.removeprefix(f"``{doc.signature}``: ")])
    if o.role == "include":
        target = next((c.target for c in index.clauses() if c.kind == "include" and c.span.line == o.span.line
                       and c.span.file == path), None)
        return f"include: `{target}`" if target else f"include: `{o.name}` (not found)"
    if o.role == "label":
        plan = next((c for c in index.clauses() if c.kind == "plan" and c.label == o.name), None)
        return _doc_block(f"@{o.name}", "plan label", [f"`{plan.text}` ({_where(plan, root)})" if plan else None])
    if o.role == "var":
        return _hover_var(index, path, o)
    if _is_goal(o):
        return _hover_goal(index, o)
    if _is_test(o):
        parts = _belief_parts(index, o) + _listing("plans for `+?`", [_plan_line(c, root) for c in
                                                                      index.plans("test", o.name, o.arity)])
        return _doc_block(f"?{_key(o.name, o.arity)}", "test goal", parts)
    parts = _belief_parts(index, o)
    if not parts and o.role == "literal":
        return None
    return _doc_block(_key(o.name, o.arity), "belief" if o.role != "head" else "rule", parts)


def _hover_var(index: AslIndex, path: str, o: Occ) -> str:
    f = index.files[path]
    start, _end = f.scan.clauses[o.clause]
    line, column = _line_of(f.text, start), start - (f.text.rfind("\n", 0, start) + 1) + 1
    clause = next((c for c in f.clauses if c.kind in ("plan", "rule") and (c.span.line, c.span.column) == (line, column)),
                  None)
    n = sum(1 for x in f.scan.occs if x.role == "var" and x.clause == o.clause and x.name == o.name)
    where = f"in the {clause.kind} `{clause.text}` ({_where(clause, index.root)})" if clause else \
        f"in the clause at line {line}"
    anonymous = o.name.startswith("_")
    return _doc_block(o.name, "variable" + (" (anonymous: each one is new)" if anonymous else ""),
                      [where + f", {n} occurrence{'s' if n != 1 else ''}"])


def _line_of(text: str, offset: int) -> int:
    return text.count("\n", 0, offset) + 1


def _hover_goal(index: AslIndex, o: Occ) -> str:
    root = index.root
    parts = _listing(f"plans for `+!{_key(o.name, o.arity)}`",
                     [_plan_line(c, root) for c in index.plans("achieve", o.name, o.arity, "+")])
    if not parts:
        parts = [f"no plan for `+!{_key(o.name, o.arity)}`"]
    parts += _listing("on failure (`-!`)", [_plan_line(c, root) for c in index.plans("achieve", o.name, o.arity, "-")])
    posted = [f"`!{c.text.lstrip('!')}` initial goal ({_where(c, root)})" for c in index.of("goal", o.name, o.arity)]
    posted += [f"{_where(x, root)}" for x in index.occs() if x.role == "goal" and x.name == o.name
               and (o.arity is None or x.arity == o.arity)]
    parts += _listing("posted at", posted)
    return _doc_block(f"!{_key(o.name, o.arity)}", "goal", parts)


def _belief_parts(index: AslIndex, o: Occ) -> list[str]:
    root = index.root
    parts = _listing("initial beliefs", [f"`{c.text}` ({_where(c, root)})" for c in index.of("belief", o.name, o.arity)])
    parts += _listing("rules", [f"`{c.text}` ({_where(c, root)})" for c in index.of("rule", o.name, o.arity)])
    parts += _listing("plans reacting to it", [_plan_line(c, root) for c in index.plans("belief", o.name, o.arity)])
    parts += _listing("added or removed at", [_where(x, root) for x in index.occs() if x.role == "belief"
                                             and x.name == o.name and (o.arity is None or x.arity == o.arity)])
    return parts


# ---------------------------------------------------------------- locations


def _location(span: Span, lines_of: LinesOf) -> T.Location:
    return T.Location(uri_of(span.file), lines_of(span.file).range(span))


def _file_location(file: str, line: int = 1) -> T.Location:
    pos = T.Position(max(0, line - 1), 0)
    return T.Location(uri_of(file), T.Range(pos, pos))


def definition(index: AslIndex, path: str, line: int, column: int, lines_of: LinesOf) -> list[T.Location]:
    """Where the name at the cursor is defined: plans for a goal, beliefs and rules for a belief, the included file."""
    o = occ_at(index, path, line, column)
    if o is None:
        return []
    if o.role == "include":
        return [_file_location(c.target) for c in index.clauses() if c.kind == "include" and c.target
                and c.span.file == path and c.span.line == o.span.line]
    if o.role == "internal" or (o.role == "literal" and "." in o.name):
        doc = action_doc(o.name)
        return [_file_location(*doc.where)] if doc is not None and doc.where and Path(doc.where[0]).is_file() else []
    if o.role == "var":
        first = next(x for x in index.files[path].scan.occs if x.role == "var" and x.clause == o.clause and x.name == o.name)
        return [_location(first.span, lines_of)]
    if _is_goal(o):
        plans = index.plans("achieve", o.name, o.arity, "+") + index.plans("achieve", o.name, o.arity, "-")
        return [_location(c.span, lines_of) for c in plans]
    found = index.of("belief", o.name, o.arity) + index.of("rule", o.name, o.arity)
    if _is_test(o):
        found += index.plans("test", o.name, o.arity)
    return [_location(c.span, lines_of) for c in found]


def _same(o: Occ, x: Occ) -> bool:
    if o.role == "var" or x.role == "var":
        return o.role == x.role and x.span.file == o.span.file and x.clause == o.clause and x.name == o.name
    if o.role in ("internal", "include", "label") or x.role in ("internal", "include", "label"):
        return o.role == x.role and x.name == o.name
    return x.name == o.name and (o.arity is None or x.arity is None or x.arity == o.arity)


def _occurrences(index: AslIndex, o: Occ) -> list[Occ]:
    return [x for x in index.occs() if _same(o, x)]


def references(index: AslIndex, path: str, line: int, column: int, lines_of: LinesOf, *,
               include_declaration: bool = True) -> list[T.Location]:
    """Every occurrence of the name at the cursor in the program's files (a variable: in its clause)."""
    o = occ_at(index, path, line, column)
    if o is None:
        return []
    declared = {"trigger", "fact", "head", "initial"}
    return [_location(x.span, lines_of) for x in _occurrences(index, o) if include_declaration or x.role not in declared]


class AslRenameRefused(RenameRefused):
    """The name at the cursor cannot be renamed (the message says why)."""


def rename(index: AslIndex, path: str, line: int, column: int, new_name: str,
           lines_of: LinesOf) -> dict[str, list[T.TextEdit]]:
    """The edits, by URI, that rename a goal, belief or rule (its name and arity) in the program, or a variable in its clause."""
    o = occ_at(index, path, line, column)
    if o is None or o.role in ("internal", "include", "label"):
        raise AslRenameRefused("only a goal, a belief, a rule or a variable can be renamed here")
    if o.role == "var":
        if not _VAR.match(new_name):
            raise AslRenameRefused(f"`{new_name}` is not a variable (a capital letter or `_`, then letters, digits, `_`)")
    elif not _ATOM.match(new_name):
        raise AslRenameRefused(f"`{new_name}` is not a name (a small letter, then letters, digits and `_`)")
    edits: dict[str, list[T.TextEdit]] = {}
    for x in _occurrences(index, o):
        edits.setdefault(uri_of(x.span.file), []).append(T.TextEdit(lines_of(x.span.file).range(x.span), new_name))
    return edits
