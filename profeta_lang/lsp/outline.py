"""Semantic tokens and the document outline of a ``.pfa`` file, from its syntax and the reference index."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterator

from lsprotocol import types as T

from ..core.ir import DeclKind, Span
from ..core.terms import is_var_name
from ..pfa.compile.model import Compiled
from ..pfa.syntax import tree as S
from .convert import Lines

__all__ = ["LEGEND", "semantic_tokens", "document_symbols"]

TOKEN_TYPES = [
    "namespace",  # a stage
    "event",  # the trigger of a plan
    "variable",  # a plan variable ("X")
    "parameter",  # a plan-group parameter
    "function",  # an action
    "struct",  # a belief
    "interface",  # a goal
    "class",  # a sensor, a plan group
    "macro",  # Python code: a guard, a statement
    "enumMember",  # a constant
]
TOKEN_MODIFIERS = ["declaration", "definition"]
LEGEND = T.SemanticTokensLegend(token_types=TOKEN_TYPES, token_modifiers=TOKEN_MODIFIERS)

_ENTITY_TYPE = {
    DeclKind.ACTION: "function",
    DeclKind.SENSOR: "class",
    DeclKind.GOAL: "interface",
    DeclKind.BELIEF: "struct",
    DeclKind.SINGLETON: "struct",
    DeclKind.REACTOR: "struct",
    DeclKind.RULE: "struct",
}
_REF_TYPE = {"stage": "namespace", "group": "class", "const": "enumMember"}


@dataclass(frozen=True, slots=True)
class _Token:
    line: int  # 1-based
    start: int  # 1-based character column
    end: int  # exclusive
    type: str
    definition: bool = False


def _unit(result: Compiled, path: str) -> Any:
    return next((u for u in result.units if u.path == path and u.tree is not None), None)


def _single_line(span: Span | None) -> bool:
    return span is not None and span.end_column is not None and span.end_line in (None, span.line)


# ---------------------------------------------------------------- semantic tokens


def semantic_tokens(result: Compiled, path: str, lines: Lines) -> list[int]:
    """The file's tokens, encoded as the protocol wants (five integers each, positions relative)."""
    unit = _unit(result, path)
    if unit is None:
        return []
    overlays: list[_Token] = []
    bases: list[_Token] = []
    for ref in result.index.in_file(path) if result.index is not None else ():
        if not _single_line(ref.span):
            continue
        if ref.kind == "entity":
            ent = result.entities.get(ref.name)
            kind = _ENTITY_TYPE.get(ent.kind) if ent is not None else None
        else:
            kind = _REF_TYPE.get(ref.kind)
        if kind:
            overlays.append(_Token(ref.span.line, ref.span.column, ref.span.end_column, kind, ref.definition))
    for kind, span in _syntax_tokens(unit.tree.statements, frozenset()):
        target = bases if kind == "macro" else overlays
        target.append(_Token(span.line, span.column, span.end_column, kind))
    # Triggers and variables win over what the index says about the same characters.
    ranked = sorted(overlays, key=lambda t: (t.line, t.start, t.type not in ("event", "variable", "parameter")))
    chosen: list[_Token] = []
    for tok in ranked:
        if chosen and chosen[-1].line == tok.line and tok.start < chosen[-1].end:
            continue
        chosen.append(tok)
    chosen.extend(_carve(bases, chosen))
    chosen.sort(key=lambda t: (t.line, t.start))
    data: list[int] = []
    prev_line, prev_start = 0, 0
    for tok in chosen:
        text = lines.line(tok.line - 1)
        start = lines.codec.to_units(text, tok.start - 1)
        length = lines.codec.to_units(text, tok.end - 1) - start
        if length <= 0:
            continue
        line = tok.line - 1
        delta_start = start - prev_start if line == prev_line else start
        data += [line - prev_line, delta_start, length, TOKEN_TYPES.index(tok.type), 1 if tok.definition else 0]
        prev_line, prev_start = line, start
    return data


def _carve(bases: list[_Token], overlays: list[_Token]) -> Iterator[_Token]:
    """The parts of each base token (Python code) not covered by an overlay token."""
    by_line: dict[int, list[_Token]] = {}
    for o in overlays:
        by_line.setdefault(o.line, []).append(o)
    for base in bases:
        start = base.start
        for o in sorted(by_line.get(base.line, ()), key=lambda t: t.start):
            if o.end <= start or o.start >= base.end:
                continue
            if o.start > start:
                yield _Token(base.line, start, o.start, base.type)
            start = max(start, o.end)
        if start < base.end:
            yield _Token(base.line, start, base.end, base.type)


def _syntax_tokens(lines: tuple, params: frozenset) -> Iterator[tuple[str, Span]]:
    """(type, span) of triggers, variables, parameters, guards and statements, from the syntax."""
    for st in lines:
        if isinstance(st, S.Plan):
            if _single_line(st.head.name_span):
                yield "event", st.head.name_span
            yield from _call_tokens(st.head, params)
            yield from _condition_tokens(st.context, params)
            body = st.body if isinstance(st.body, tuple) else (st.body,)
            for item in body:
                yield from _value_tokens(item, params, step=True)
        elif isinstance(st, S.RuleLine):
            yield from _call_tokens(st.head, params)
            yield from _condition_tokens(st.body, params)
        elif isinstance(st, S.Def):
            inner = params | frozenset(st.params)
            for span in st.param_spans:
                if _single_line(span):
                    yield "parameter", span
            yield from _syntax_tokens(st.body, inner)
        elif isinstance(st, S.If):
            for _cond, span, body in st.branches:
                if span is not None and _single_line(span):
                    yield "macro", span
                yield from _syntax_tokens(body, params)
        elif isinstance(st, S.Instance):
            for a in st.call.args:
                yield from _value_tokens(a, params)


def _condition_tokens(items: tuple, params: frozenset) -> Iterator[tuple[str, Span]]:
    """A context's guards and the variables of its calls, inside ``not`` and ``|`` too."""
    for item in S.context_leaves(items):
        if type(item) is S.GuardText:
            if _single_line(item.span):
                yield "macro", item.span
        else:
            yield from _call_tokens(item, params)


def _call_tokens(call: S.Call, params: frozenset) -> Iterator[tuple[str, Span]]:
    if call.name in params and _single_line(call.name_span):
        yield "parameter", call.name_span
    for a in call.args:
        yield from _value_tokens(a, params)


def _value_tokens(node: Any, params: frozenset, *, step: bool = False) -> Iterator[tuple[str, Span]]:
    if isinstance(node, S.Str):
        if step:
            if _single_line(node.span):
                yield "macro", node.span
        elif is_var_name(node.value) and _single_line(node.span):
            yield "variable", node.span
    elif isinstance(node, S.Name):
        if node.id in params and _single_line(node.span):
            yield "parameter", node.span
    elif isinstance(node, S.Call):
        yield from _call_tokens(node, params)
    elif isinstance(node, S.Signed):
        yield from _call_tokens(node.call, params)
    elif isinstance(node, (S.ListV, S.TupleV)):
        for i in node.items:
            yield from _value_tokens(i, params, step=step)


# ---------------------------------------------------------------- outline


def _plan_name(plan: S.Plan) -> str:
    return f"{plan.sign}{plan.head.name}/{len(plan.head.args)}"


def _symbol(name: str, kind: T.SymbolKind, span: Span, lines: Lines, children: list | None = None,
            end: Span | None = None, detail: str | None = None) -> T.DocumentSymbol:
    selection = lines.range(span)
    last = lines.range(end) if end is not None else selection
    full = T.Range(T.Position(selection.start.line, 0), T.Position(last.end.line, len(lines.line(last.end.line))))
    return T.DocumentSymbol(name=name, kind=kind, range=full, selection_range=selection, detail=detail,
                            children=children or None)


def _last_span(lines: tuple) -> Span | None:
    for st in reversed(lines):
        inner = st.body if isinstance(st, S.Def) else (st.branches[-1][2] if isinstance(st, S.If) else None)
        found = _last_span(inner) if inner else None
        span = found or getattr(st, "span", None)
        if span is not None:
            return span
    return None


def _symbols(lines_of_file: tuple, lines: Lines) -> list[T.DocumentSymbol]:
    out = []
    for st in lines_of_file:
        if isinstance(st, S.Plan) and st.head.name_span is not None:
            out.append(_symbol(_plan_name(st), T.SymbolKind.Event, st.head.name_span, lines))
        elif isinstance(st, S.RuleLine) and st.head.name_span is not None:
            out.append(_symbol(f"rule {st.head.name}/{len(st.head.args)}", T.SymbolKind.Function, st.head.name_span,
                               lines, detail="rule"))
        elif isinstance(st, S.Def) and st.span is not None:
            out.append(_symbol(f"def {st.name}", T.SymbolKind.Class, st.span, lines, _symbols(st.body, lines),
                               _last_span(st.body), f"({', '.join(st.params)})"))
        elif isinstance(st, S.If):
            for _cond, span, body in st.branches:
                out.extend(_symbols(body, lines))
        elif isinstance(st, S.Instance) and st.call.name_span is not None:
            out.append(_symbol(f"{st.call.name}(...)", T.SymbolKind.Object, st.call.name_span, lines, detail="plan group instance"))
        elif isinstance(st, S.Const) and st.span is not None:
            out.append(_symbol(st.name, T.SymbolKind.Constant, st.span, lines))
    return out


def document_symbols(result: Compiled, path: str, lines: Lines) -> list[T.DocumentSymbol]:
    """The outline: global lines first, then each stage holding the lines after it."""
    unit = _unit(result, path)
    if unit is None:
        return []
    out: list[T.DocumentSymbol] = []
    current: list = []
    stage: S.Stage | None = None
    stages: list[tuple[S.Stage, list]] = []
    for st in unit.tree.statements:
        if isinstance(st, S.Stage):
            if stage is None:
                out.extend(_symbols(tuple(current), lines))
            else:
                stages.append((stage, current))
            stage, current = st, []
        else:
            current.append(st)
    if stage is None:
        out.extend(_symbols(tuple(current), lines))
    else:
        stages.append((stage, current))
    for st, body in stages:
        name_span = st.name.span or st.span
        out.append(_symbol(f'stage("{st.name.value}")', T.SymbolKind.Namespace, name_span, lines,
                           _symbols(tuple(body), lines), _last_span(tuple(body)) or name_span))
    return out
