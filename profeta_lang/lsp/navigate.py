"""Hover, go to definition, find references and rename: readings of the compiler's reference index."""

from __future__ import annotations

import inspect
import re
from pathlib import Path
from typing import Any, Callable

from lsprotocol import types as T

from ..core.ir import Span
from ..engine import builtins as pb
from ..pfa.analysis.index import Ref
from ..pfa.analysis.pystatic import source_of
from ..pfa.compile.model import Compiled
from .convert import Lines, uri_of

__all__ = ["ref_at", "hover", "definition", "references", "rename"]

LinesOf = Callable[[str], Lines]
"""Gives the :class:`Lines` of a file by path."""

_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_RENAMABLE = {"entity", "stage", "group", "const"}


def ref_at(result: Compiled, path: str, line: int, column: int) -> Ref | None:
    """The name occurrence at 1-based ``line``:``column`` of ``path``."""
    if result.index is None:
        return None
    return result.index.at(path, line, column)


def word_at(text: str, column: int) -> str | None:
    """The identifier covering the 1-based ``column`` of a line, if any."""
    for m in _WORD.finditer(text):
        if m.start() < column <= m.end() + 1:
            return m.group()
    return None


# ---------------------------------------------------------------- hover


def hover(result: Compiled, path: str, line: int, column: int, line_text: str) -> str | None:
    """Markdown about the name at the cursor, or None."""
    ref = ref_at(result, path, line, column)
    if ref is None:
        word = word_at(line_text, column)
        if word == "set_stage":
            return _doc_block("set_stage(name)", "built-in", inspect.getdoc(pb.set_stage))
        if word == "wait":
            return _doc_block("wait(+event(...), seconds) | wait(async_action(...), seconds) | wait(seconds)", "built-in",
                              inspect.getdoc(pb.wait))
        return None
    if ref.kind == "entity":
        return _hover_entity(result, ref.name)
    if ref.kind == "stage":
        return _hover_stage(result, ref.name)
    if ref.kind == "group":
        found = result.groups.get(ref.name)
        if found is None:
            return None
        definition, _unit = found
        return _doc_block(f"def {ref.name}({', '.join(definition.params)})", "plan group", f"defined at {definition.span}")
    if ref.kind == "const":
        for unit in result.units:
            if unit.path == ref.scope and ref.name in unit.consts:
                return _doc_block(f"const {ref.name} = {unit.consts[ref.name]!r}", "constant", None)
        return None
    if ref.kind == "include":
        return f"include: `{ref.scope}`"
    return None


def _doc_block(signature: str, what: str, doc: str | None) -> str:
    text = f"```\n{signature}\n```\n*{what}*"
    return f"{text}\n\n{doc}" if doc else text


def _hover_entity(result: Compiled, name: str) -> str | None:
    ent = result.entities.get(name)
    if ent is None:
        return None
    arity = "any number of arguments" if ent.arity is None else f"{ent.arity} argument{'s' if ent.arity != 1 else ''}"
    what = f"{ent.kind.value}, {arity}"
    signature = f"{ent.kind.value} {name}/{'N' if ent.arity is None else ent.arity}"
    if ent.origin == "builtin":
        return _doc_block(signature, f"built-in {what}", inspect.getdoc(ent.cls))
    rules = _rules_of(result, name)
    if getattr(ent.cls, "_pfa_made", False):  # declared in a .pfa file, no Python class behind it
        where = None if ent.kind.value == "rule" else f"declared at {ent.span}" if ent.span else None
        return _doc_block(signature, what, "\n\n".join(p for p in (where, rules) if p) or None)
    where = source_of(ent.cls)
    doc = ent.cls.__doc__ if "__doc__" in vars(ent.cls) else None
    parts = [p for p in (inspect.cleandoc(doc) if doc else None, f"defined in Python at {where[0]}:{where[1]}" if where else None) if p]
    if ent.kind.value in ("action", "sensor"):
        signature = f"{ent.kind.value} {name}{_python_signature(ent.cls)}"
    if ent.span is not None:
        parts.append(f"declared at {ent.span}")
    if rules:
        parts.append(rules)
    return _doc_block(signature, what, "\n\n".join(parts) or None)


def _rules_of(result: Compiled, name: str) -> str | None:
    """The rules that conclude ``name`` (R27), a line each with its place, or None."""
    rules = [r for r in result.rules if r.head.name == name]
    if not rules:
        return None
    lines = [f"{len(rules)} rule{'s' if len(rules) != 1 else ''}, tried in this order after the beliefs of the name:"]
    for r in rules[:30]:
        lines.append(f"* `{r}` (line {r.span.line})" if r.span else f"* `{r}`")
    if len(rules) > 30:
        lines.append(f"* ... and {len(rules) - 30} more")
    return "\n".join(lines)


def _python_signature(cls: Any) -> str:
    try:
        return str(inspect.signature(cls)).replace("=Ellipsis", "=...")
    except (TypeError, ValueError):
        return "(...)"


def _hover_stage(result: Compiled, name: str) -> str:
    plans = [p for p in result.plans if p.stage == name]
    lines = [f'```\nstage("{name}")\n```', f"*stage*, {len(plans)} plan{'s' if len(plans) != 1 else ''}"]
    for plan in plans[:30]:
        trigger = plan.trigger
        where = f"line {plan.span.line}" if plan.span else ""
        lines.append(f"* `{trigger.kind.value if trigger.kind.value != '!' else ''}{trigger.atom.name}/{trigger.atom.arity}` {where}")
    if len(plans) > 30:
        lines.append(f"* ... and {len(plans) - 30} more")
    return "\n".join(lines)


# ---------------------------------------------------------------- locations


def _location(span: Span, lines_of: LinesOf) -> T.Location:
    return T.Location(uri_of(span.file), lines_of(span.file).range(span))


def _line_location(file: str, line: int) -> T.Location:
    pos = T.Position(max(0, line - 1), 0)
    return T.Location(uri_of(file), T.Range(pos, pos))


def definition(result: Compiled, path: str, line: int, column: int, lines_of: LinesOf) -> list[T.Location]:
    """Where the name at the cursor is defined: in a ``.pfa`` file, or the Python class behind it."""
    ref = ref_at(result, path, line, column)
    if ref is None:
        return []
    if ref.kind == "include":
        return [_line_location(ref.scope, 1)] if ref.scope else []
    found = [_location(r.span, lines_of) for r in result.index.definitions(ref.key)]
    if ref.kind == "entity":
        ent = result.entities.get(ref.name)
        if ent is not None and (ent.origin in ("python", "builtin") or not getattr(ent.cls, "_pfa_made", False)):
            where = source_of(ent.cls)
            if where is not None and Path(where[0]).is_file():
                found.insert(0, _line_location(where[0], where[1]))
    return found


def references(result: Compiled, path: str, line: int, column: int, lines_of: LinesOf, *,
               include_declaration: bool = True) -> list[T.Location]:
    """Every occurrence of the name at the cursor in the program's ``.pfa`` files."""
    ref = ref_at(result, path, line, column)
    if ref is None:
        return []
    return [
        _location(r.span, lines_of)
        for r in result.index.occurrences(ref.key)
        if include_declaration or not r.definition
    ]


class RenameRefused(Exception):
    """The name at the cursor cannot be renamed (the message says why)."""


def rename(result: Compiled, path: str, line: int, column: int, new_name: str, lines_of: LinesOf) -> dict[str, list[T.TextEdit]]:
    """The edits, by URI, that rename the name at the cursor in every ``.pfa`` file of the program."""
    ref = ref_at(result, path, line, column)
    if ref is None or ref.kind not in _RENAMABLE:
        raise RenameRefused("only a belief, goal, rule, stage, plan group or constant can be renamed here")
    if ref.kind == "stage":
        if not new_name or any(c in new_name for c in "\"'\\\n"):
            raise RenameRefused("a stage name cannot be empty or hold quotes, backslashes or line breaks")
    elif not _IDENT.match(new_name):
        raise RenameRefused(f"`{new_name}` is not a name (letters, digits and `_`, not starting with a digit)")
    if ref.kind == "entity":
        ent = result.entities.get(ref.name)
        if ent is None or ent.origin != "pfa" or not getattr(ent.cls, "_pfa_made", False):
            raise RenameRefused(f"`{ref.name}` is defined in Python (or built in): rename it there")
        if new_name in result.entities:
            raise RenameRefused(f"`{new_name}` is already a name in this program")
    if ref.kind == "group" and new_name in result.groups:
        raise RenameRefused(f"plan group `{new_name}` already exists")
    edits: dict[str, list[T.TextEdit]] = {}
    for r in result.index.occurrences(ref.key):
        edits.setdefault(uri_of(r.span.file), []).append(T.TextEdit(lines_of(r.span.file).range(r.span), new_name))
    return edits
