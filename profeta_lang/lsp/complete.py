"""Completion: what the grammar accepts at the cursor, filled in with the program's names.

The statement before the cursor is fed to Lark's interactive LALR parser
(the grammar of :mod:`profeta_lang.pfa.syntax.grammar`); the terminals it accepts
next say whether a keyword, a name or nothing fits. Inside the string of
``set_stage("...")`` the stages are offered, inside another string of a plan
the variables bound earlier in it.
"""

from __future__ import annotations

import re
from functools import lru_cache

from lark import Lark
from lark.exceptions import LarkError
from lark.lexer import PatternStr
from lsprotocol import types as T

from ..core.ir import DeclKind
from ..engine import builtins as pb
from ..pfa.compile.model import Compiled
from ..pfa.syntax.grammar import make_lark

__all__ = ["complete"]

_SET_STAGE = re.compile(r"""set_stage\(\s*(["'])([^"'\\]*)\Z""")
_VARIABLE = re.compile(r"""["']([A-Z][A-Za-z0-9_]*)["']""")
_PARTIAL = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_KINDS = {
    DeclKind.ACTION: T.CompletionItemKind.Function,
    DeclKind.SENSOR: T.CompletionItemKind.Class,
    DeclKind.GOAL: T.CompletionItemKind.Interface,
}
_LOOK_BACK = 12


@lru_cache(maxsize=1)
def _parser() -> Lark:
    """The .pfa grammar without the compiler's transformer: only to ask what comes next."""
    return make_lark()


@lru_cache(maxsize=1)
def _keywords() -> dict[str, str]:
    """Terminal name -> keyword text, for the grammar's keywords (``belief``, ``stage``, ``def``...)."""
    out = {}
    for term in _parser().terminals:
        if isinstance(term.pattern, PatternStr) and term.pattern.value.isidentifier():
            out[term.name] = term.pattern.value
    return out


def accepted(before: str) -> set[str] | None:
    """The terminals the grammar accepts after ``before`` (one statement's text), or None when it does not parse."""
    try:
        ip = _parser().parse_interactive(before)
        ip.exhaust_lexer()
        return set(ip.accepts())
    except LarkError:
        return None


def _statement_before(lines: list[str], line: int, column: int) -> list[str]:
    """Candidate texts ending at the cursor: from the cursor's line, then from each line above."""
    prefix = lines[line][:column]
    out = []
    for start in range(line, max(-1, line - _LOOK_BACK), -1):
        chunk = lines[start:line] + [prefix]
        first = chunk[0]
        chunk[0] = first.lstrip(" \t")
        out.append("\n".join(chunk))
        if start < line and lines[start][:1] not in (" ", "\t", ""):
            break  # a line at the left margin starts a statement: no need to look above it
    return out


def complete(result: Compiled | None, lines: list[str], line: int, column: int) -> list[T.CompletionItem]:
    """Items for the cursor at 0-based ``line`` and character ``column``."""
    prefix = lines[line][:column] if line < len(lines) else ""
    stage = _SET_STAGE.search(prefix)
    if stage:
        names = sorted(set(result.stages) if result is not None else set())
        return [T.CompletionItem(label=n, kind=T.CompletionItemKind.EnumMember, detail="stage") for n in names]
    if _in_string(prefix):
        return _variables(lines, line, prefix)
    partial = _PARTIAL.search(prefix)
    cut = column - (len(partial.group()) if partial else 0)
    accepts = None
    for text in _statement_before(lines, line, cut):
        accepts = accepted(text)
        if accepts is not None:
            break
    at_start = not lines[line][:cut].strip()
    items: list[T.CompletionItem] = []
    keywords = _keywords()
    if accepts is None:
        words = sorted(set(keywords.values())) if at_start else []
        names_fit = True
    else:
        words = sorted({keywords[t] for t in accepts if t in keywords})
        names_fit = "NAME" in accepts
    items += [T.CompletionItem(label=w, kind=T.CompletionItemKind.Keyword) for w in words]
    if names_fit and result is not None:
        items += _names(result, at_start)
    return items


def _in_string(prefix: str) -> bool:
    quote = None
    i = 0
    while i < len(prefix):
        c = prefix[i]
        if quote:
            if c == "\\":
                i += 1
            elif c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == "#":
            return False
        i += 1
    return quote is not None


def _variables(lines: list[str], line: int, prefix: str) -> list[T.CompletionItem]:
    """Variables bound earlier in the plan the cursor is in (its lines up to the cursor)."""
    start = line
    while start > 0 and start > line - _LOOK_BACK and lines[start][:1] in (" ", "\t") and ">>" not in lines[start]:
        start -= 1
    text = "\n".join(lines[start:line] + [prefix])
    seen = []
    for m in _VARIABLE.finditer(text):
        if m.group(1) not in seen:
            seen.append(m.group(1))
    return [T.CompletionItem(label=v, kind=T.CompletionItemKind.Variable, detail="variable bound earlier") for v in seen]


def _names(result: Compiled, at_start: bool) -> list[T.CompletionItem]:
    items = []
    for name, ent in sorted(result.entities.items()):
        arity = "N" if ent.arity is None else str(ent.arity)
        kind = _KINDS.get(ent.kind, T.CompletionItemKind.Struct)
        items.append(T.CompletionItem(label=name, kind=kind, detail=f"{ent.kind.value} {name}/{arity}"))
    if not at_start:
        items.append(T.CompletionItem(label="set_stage", kind=T.CompletionItemKind.Function,
                                      detail="built-in: set_stage(name)", documentation=pb.set_stage.__doc__))
        items.append(T.CompletionItem(label="wait", kind=T.CompletionItemKind.Function,
                                      detail="built-in: wait(+event(...), seconds), wait(action(...), seconds), wait(seconds)",
                                      documentation=pb.wait.__doc__))
    for name, (definition, _unit) in sorted(result.groups.items()):
        items.append(T.CompletionItem(label=name, kind=T.CompletionItemKind.Module,
                                      detail=f"plan group ({', '.join(definition.params)})"))
    for unit in result.units[:1]:
        for name, value in unit.consts.items():
            items.append(T.CompletionItem(label=name, kind=T.CompletionItemKind.Constant, detail=f"const = {value!r}"))
    return items
