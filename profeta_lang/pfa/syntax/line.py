"""One atom typed on its own (a REPL line): ``name(args)`` in the language's term syntax.

:func:`parse_atom` reads the text of one call, such as ``pallet("X", 2.5)``,
with the ``.pfa`` grammar, and gives back the name and the IR terms of its
arguments (``"X"`` a variable, ``"_"``/``_`` anonymous, numbers, strings,
tuples, lists, ``True``/``False``/``None`` and the names passed in
``constants``). Errors are :class:`~profeta_lang.core.errors.Diagnostic` s whose
columns point into the caller's line.
"""

from __future__ import annotations

from typing import Any, Mapping

from ...core.errors import Diagnostic, Severity
from ...core.ir import Span
from ...core.terms import ANON, is_var_name, to_term
from . import tree as S
from .parser import parse

__all__ = ["parse_atom"]

_PREFIX = "achieve "
_LITERALS = {"True": True, "False": False, "None": None}


def _shift(span: Span | None, path: str, line: int, delta: int) -> Span | None:
    if span is None:
        return None
    end = span.end_column + delta if span.end_column else None
    return Span(path, line, max(1, span.column + delta), line if end else None, end)


def _error(message: str, span: Span | None, hint: str | None = None) -> Diagnostic:
    return Diagnostic(Severity.ERROR, message, span, hint, "syntax")


def parse_atom(
    text: str,
    path: str = "<repl>",
    line: int = 1,
    column: int = 1,
    constants: Mapping[str, Any] | None = None,
) -> tuple[tuple[str, tuple, Span | None, tuple] | None, list[Diagnostic]]:
    """Parse ``text`` (one call) found at ``path:line:column``.

    Returns ``((name, args, name_span, arg_spans), [])`` or ``(None, [errors])``.
    """
    delta = column - 1 - len(_PREFIX)
    if not text.strip():
        return None, [_error("expected a name and its arguments, like b(1, \"X\")", Span(path, line, column))]
    tree, diags = parse(_PREFIX + text, "<atom>")
    if diags:
        out = []
        for d in diags[:1]:
            msg = d.message.replace("the end of the file", "the end of the line")
            hint = d.hint
            if msg.startswith("expected the end of the line"):
                hint = "one command per line"
            out.append(Diagnostic(d.severity, msg, _shift(d.span, path, line, delta), hint, d.code))
        return None, out
    stmts = tree.statements if tree is not None else ()
    if len(stmts) != 1 or not isinstance(stmts[0], S.AchieveLine):
        return None, [_error("expected one name and its arguments, like b(1, \"X\")", Span(path, line, column))]
    call: S.Call = stmts[0].call
    names = dict(_LITERALS)
    names.update(constants or {})
    args = []
    errors: list[Diagnostic] = []
    for node in call.args:
        value = _value(node, names, path, line, delta, errors)
        if errors:
            return None, errors
        args.append(value)
    spans = tuple(_shift(getattr(a, "span", None), path, line, delta) for a in call.args)
    return (call.name, tuple(args), _shift(call.name_span, path, line, delta), spans), []


def _value(node: Any, names: dict, path: str, line: int, delta: int, errors: list) -> Any:
    if isinstance(node, S.Str):
        return to_term(node.value)
    if isinstance(node, S.Num):
        return node.value
    if isinstance(node, S.Name):
        if node.id == "_":
            return ANON
        if node.id in names:
            return names[node.id]
        hint = None
        if is_var_name(node.id):
            hint = f'a variable is written in double quotes: "{node.id}"'
        elif node.id[:1].islower():
            hint = f'a string constant is written in quotes: "{node.id}"'
        errors.append(_error(f"unknown name `{node.id}`", _shift(node.span, path, line, delta), hint))
        return None
    if isinstance(node, S.TupleV):
        return tuple(_value(i, names, path, line, delta, errors) for i in node.items)
    if isinstance(node, S.ListV):
        return [_value(i, names, path, line, delta, errors) for i in node.items]
    span = _shift(getattr(node, "span", None), path, line, delta)
    errors.append(_error("a call cannot be an argument here", span,
                         'arguments are values: strings, numbers, variables in quotes ("X")'))
    return None
