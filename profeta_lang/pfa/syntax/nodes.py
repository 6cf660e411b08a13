"""Syntax-tree nodes made from a token's text and span: the transformer Lark calls and the fast path build them alike.

The Lark transformer (:mod:`.transformer`) and the fast path (:mod:`.fastpath`,
which makes no Lark tokens) make strings, numbers, calls and signed calls with
these functions, so that both give the very same nodes and spans. A literal
that Python refuses raises :class:`_BadLiteral`, which the parser reports as
a syntax error.
"""

from __future__ import annotations

import ast
import warnings

from lark import Token

from ...core.ir import Span
from . import tree as S
from .frozen import maker

__all__ = ["call_node", "literal_value", "number_node", "signed_node", "string_node"]


# Spans and the nodes below without the frozen dataclass's __init__ (:mod:`.frozen`):
# a third of the cost, and the parser makes a span per token and a node per value.
_span = maker(Span)
_Str, _Num, _Name, _ListV, _TupleV, _Call, _Signed, _GuardText, _Plan, _Decl, _DeclItem = map(
    maker, (S.Str, S.Num, S.Name, S.ListV, S.TupleV, S.Call, S.Signed, S.GuardText, S.Plan, S.Decl, S.DeclItem)
)


def _tok_span(path: str, tok: Token) -> Span:
    return _span(path, tok.line, tok.column, tok.end_line, tok.end_column)


def _join(path: str, a: Span | None, b: Span | None) -> Span | None:
    if a is None:
        return b
    if b is None:
        return a
    return _span(path, a.line, a.column, b.end_line, b.end_column)


class _BadLiteral(Exception):
    """A string or number token that Python does not accept (a leading zero, a bad escape)."""

    def __init__(self, message: str, span: Span):
        super().__init__(message)
        self.message = message
        self.span = span


def literal_value(raw: str, kind: str, span: Span) -> object:
    """What a STRING or NUMBER token means in Python; :class:`_BadLiteral` when Python refuses it."""
    if raw.isdigit() and (raw[0] != "0" or len(raw) == 1):
        return int(raw)  # the common case, without the cost of literal_eval
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "\d" in a string means what Python makes of it
            return ast.literal_eval(raw)
    except (ValueError, SyntaxError) as exc:
        what = "string" if kind == "STRING" else "number"
        detail = getattr(exc, "msg", None) or str(exc)
        raise _BadLiteral(f"this {what} is not valid Python: {detail}", span) from None


def string_node(raw: str, span: Span, kind: str = "STRING") -> S.Str:
    """A string literal's node."""
    if len(raw) >= 2 and raw[0] == '"' and "\\" not in raw and raw[:3] != '"""':
        return _Str(raw[1:-1], raw, span)  # the common case, without literal_eval
    return _Str(literal_value(raw, kind, span), raw, span)


def number_node(raw: str, span: Span) -> S.Num:
    """A number literal's node (without a sign)."""
    return _Num(literal_value(raw, "NUMBER", span), raw, span)


def call_node(path: str, name: str, name_span: Span, args: tuple) -> S.Call:
    """``name(args)``'s node; its span runs from the name to the closing bracket."""
    end = args[-1].span if args and args[-1].span else name_span
    full = _span(path, name_span.line, name_span.column, end.end_line, (end.end_column or 0) + (1 if args else 2))
    return _Call(name, args, full, name_span)


def signed_node(path: str, sign: str, line: int, column: int, call: S.Call) -> S.Signed:
    """``+call`` or ``-call``'s node, the sign at ``line``:``column``; its span runs from the sign to the call's end."""
    if call.span is None:
        return _Signed(sign, call, _span(path, line, column, line, column + len(sign)))
    return _Signed(sign, call, _span(path, line, column, call.span.end_line, call.span.end_column))
