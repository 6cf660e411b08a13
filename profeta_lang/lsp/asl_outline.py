"""The outline of an ``.asl`` file and completion in it, from an :class:`~.asl_index.AslIndex`.

Completion looks at the text just before the cursor: after ``.`` the
internal actions (with how they are called and their doc), after ``!``,
``!!``, ``+!`` or ``-!`` the goals of the program (its files and their
includes: plans' triggers, initial goals, goals posted), after ``?`` its
beliefs and rules, after ``+``, ``-`` or ``-+`` its beliefs.
"""

from __future__ import annotations

import re

from lsprotocol import types as T

from .asl_docs import internal_actions
from .asl_index import AslIndex
from .convert import Lines

__all__ = ["document_symbols", "complete", "ASL_TRIGGERS"]

ASL_TRIGGERS = [".", "!", "?", "+", "-"]
"""The characters after which an editor asks for ``.asl`` completions."""

_SYMBOL_KIND = {
    "plan": T.SymbolKind.Method,
    "rule": T.SymbolKind.Function,
    "belief": T.SymbolKind.Constant,
    "goal": T.SymbolKind.Event,
    "include": T.SymbolKind.Module,
}
_DETAIL = {"rule": "rule", "belief": "initial belief", "goal": "initial goal", "include": "include"}
# `.name` where an internal action may start (not `p(a).` ending a clause, nor `a.b`).
_INTERNAL = re.compile(r"(?:^|[^A-Za-z0-9_)\]'\"])\.((?:[A-Za-z0-9_]+\.?)*)\Z")
_GOAL = re.compile(r"(?:!!|[+-]!|!)([a-z][A-Za-z0-9_]*)?\Z")
_TEST = re.compile(r"(?:[+-]\?|\?)([a-z][A-Za-z0-9_]*)?\Z")
_BELIEF = re.compile(r"(?:-\+|\+\+|--|\+<|\+>|[+-])([a-z][A-Za-z0-9_]*)?\Z")


def document_symbols(index: AslIndex, path: str, lines: Lines) -> list[T.DocumentSymbol]:
    """The file's plans (by trigger, with their labels), rules, initial beliefs and goals, and includes, in order."""
    f = index.files.get(path)
    if f is None:
        return []
    out = []
    for c in sorted(f.clauses, key=lambda c: (c.span.line, c.span.column)):
        rng = lines.range(c.span)
        first = lines.line(c.span.line - 1)
        end = len(first) + 1 if c.span.end_line != c.span.line else (c.span.end_column or len(first) + 1)
        sel = T.Range(rng.start, lines.position(c.span.line, end))
        detail = (f"@{c.label}" if c.label else "plan") if c.kind == "plan" else _DETAIL[c.kind]
        name = c.text if c.kind != "include" else c.name
        out.append(T.DocumentSymbol(name=name, kind=_SYMBOL_KIND[c.kind], range=rng, selection_range=sel, detail=detail))
    return out


def _item(label: str, kind: T.CompletionItemKind, detail: str, doc: str | None, rng: T.Range) -> T.CompletionItem:
    return T.CompletionItem(label=label, kind=kind, detail=detail, filter_text=label,
                            documentation=T.MarkupContent(T.MarkupKind.Markdown, doc) if doc else None,
                            text_edit=T.TextEdit(rng, label))


def _names(index: AslIndex | None, kinds: set[str], roles: set[str], path: str, line: int) -> dict[str, set[int]]:
    """Name -> arities, of the clauses of ``kinds`` (``plan:achieve`` a plan of that trigger) and the names of ``roles``.

    The name being typed (on the cursor's line ``line``, 1-based, of ``path``) is not one of them.
    """
    found: dict[str, set[int]] = {}
    if index is None:
        return found
    for c in index.clauses():
        tag = f"plan:{c.trigger_kind}" if c.kind == "plan" else c.kind
        if tag in kinds and c.arity is not None:
            found.setdefault(c.name, set()).add(c.arity)
    for o in index.occs():
        if o.role in roles and o.arity is not None and not (o.span.file == path and o.span.line == line):
            found.setdefault(o.name, set()).add(o.arity)
    return found


def _described(name: str, arities: set[int], what: str, index: AslIndex, plans_of: str | None) -> str:
    text = ", ".join(f"{name}/{n}" for n in sorted(arities))
    if plans_of:
        n = sum(len(index.plans(plans_of, name, a)) for a in arities)
        text += f": {n} plan{'s' if n != 1 else ''}" if n else ""
    return f"{what} {text}"


def complete(index: AslIndex | None, path: str, lines: Lines, line: int, column: int) -> list[T.CompletionItem]:
    """Items for the cursor at 0-based ``line`` and character ``column``."""
    prefix = lines.line(line)[:column]
    m = _INTERNAL.search(prefix)
    if m:
        start = column - len(m.group(1))
        rng = T.Range(lines.position(line + 1, start + 1), lines.position(line + 1, column + 1))
        items = []
        for name, doc in sorted(internal_actions().items()):
            detail = doc.signature + (f"  ({doc.arity} argument{'s' if doc.arity != '1' else ''})" if doc.arity else "")
            items.append(_item(name[1:], T.CompletionItemKind.Function, detail, doc.doc or None, rng))
        return items
    for pattern, kinds, roles, what, plans_of, kind in (
        (_GOAL, {"plan:achieve", "goal"}, {"goal", "initial"}, "goal", "achieve", T.CompletionItemKind.Interface),
        (_TEST, {"belief", "rule", "plan:test"}, {"fact", "head", "belief", "test"}, "belief", None,
         T.CompletionItemKind.Struct),
        (_BELIEF, {"belief", "rule", "plan:belief"}, {"fact", "head", "belief"}, "belief", "belief",
         T.CompletionItemKind.Struct),
    ):
        m = pattern.search(prefix)
        if m is None:
            continue
        typed = m.group(1) or ""
        rng = T.Range(lines.position(line + 1, column - len(typed) + 1), lines.position(line + 1, column + 1))
        names = _names(index, kinds, roles, path, line + 1)
        return [_item(name, kind, _described(name, arities, what, index, plans_of), None, rng)
                for name, arities in sorted(names.items()) if index is not None]
    return []
