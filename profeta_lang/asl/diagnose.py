"""A syntax error in an ``.asl`` text as a Diagnostic in plain words at ``file:line:col``, with hints for usual slips.

Lark says which token it did not expect and which terminals it would have
taken. This module says it as a reader would: ``expected `.` at the end of
the plan`` at the place the ``.`` is missing (found by trying the text with
one inserted: whichever of ``.`` or ``;`` lets the parse go furthest), a
``:-`` where a plan's ``<-`` goes, a ``<-`` in a rule, a bracket or a string
never closed, and Jason's constructs that parse in Jason but are not
supported here yet (forks ``|||``, sub-plans).
"""

from __future__ import annotations

from lark import Token
from lark.exceptions import (
    UnexpectedCharacters,
    UnexpectedEOF,
    UnexpectedInput,
    UnexpectedToken,
)

from ..core.errors import Diagnostic, Severity
from ..core.ir import Span
from .grammar import asl_parser

__all__ = ["syntax_diagnostic"]

_OPEN = {"(": ")", "[": "]", "{": "}"}
_CLOSE = {v: k for k, v in _OPEN.items()}

_WORDS = {"VAR": "a variable", "ATOM": "a name", "NUMBER": "a number", "STRING": "a string", "$END": "the end"}
#: What may start a term; named together as "a term" when a term may come.
_TERM_STARTS = {
    "ATOM", "VAR", "UNNAMEDVAR", "NUMBER", "STRING", "TRUE", "FALSE", "BEGIN", "END",
    "(", "[", "{", "~", "::", "-", "+", "not",
}
_LITERAL_STARTS = {"ATOM", "VAR", "UNNAMEDVAR", "TRUE", "FALSE", "BEGIN", "END", "~", "::"}
_OPERATORS = {"+", "-", "*", "/", "**", "DIV", "MOD", "<", "<=", ">", ">=", "==", "\\==", "=", "=..", "&", "|"}
_ORDER = [".", ";", ",", ")", "]", "}", "<-", ":", ":-", "|", "&"]


def syntax_diagnostic(exc: UnexpectedInput, text: str, path: str, start: str = "start") -> Diagnostic:
    """What ``exc`` (raised parsing ``text`` from ``start``) means, as an error at its place."""
    if isinstance(exc, UnexpectedCharacters):
        return _characters(exc, text, path)
    tokens = _tokens(text)
    if isinstance(exc, UnexpectedEOF) or (isinstance(exc, UnexpectedToken) and exc.token.type == "$END"):
        tok = None
        pos = len(text)
        expected = set(exc.expected)
    else:
        tok = exc.token
        pos = tok.start_pos
        expected = set(exc.expected)
    before = [t for t in tokens if t.start_pos < pos]
    return _token(text, path, start, tok, pos, expected, before)


# ---------------------------------------------------------------- characters the lexer cannot read


def _characters(exc: UnexpectedCharacters, text: str, path: str) -> Diagnostic:
    span = Span(path, exc.line, exc.column)
    char = exc.char
    if char == '"':
        return _error(
            "this string is not closed", span, 'a string ends with `"` on the same line (a line break in it is `\\n`)'
        )
    if char == "'":
        return _error("this quoted name is not closed", span, "a quoted name ends with `'`")
    if text.startswith("/*", exc.pos_in_stream):
        return _error("this comment is not closed", span, "a comment `/*` ends with `*/`")
    return _error(f"unexpected character `{char}`", span, "comments start with `//` or `/*`" if char in "#%" else None)


# ---------------------------------------------------------------- tokens the parser did not expect


def _token(text, path, start, tok, pos, expected, before) -> Diagnostic:
    where = Span(path, tok.line, tok.column, tok.end_line, tok.end_column) if tok is not None else _end_span(path, text)
    value = str(tok) if tok is not None else ""
    kind, clause_start = _clause_kind(before + ([tok] if tok is not None else []))
    if value == "/" and text.startswith("/*", pos):
        return _error("this comment is not closed", where, "a comment `/*` ends with `*/`")
    if "|||" in text[clause_start : pos + 200] or "|&|" in text[clause_start : pos + 200]:
        return _error("not supported yet: forks (`|||`, `|&|`) in a plan's body", where)
    if kind == "sub-plans":
        return _error("not supported yet: sub-plans (`{ ... }` after a plan)", where)
    if value == ":-" and "<-" in _names(expected):
        return _error(
            "expected `<-` before the plan's body: `:-` is for rules",
            where,
            "a plan is `+!goal : context <- body.`, a rule `head :- condition.`",
        )
    if value == "<-" and kind in ("belief", "rule"):
        return _error(
            f"`<-` begins a plan's body, but this {kind} is not a plan",
            where,
            "a rule is `head :- condition.`; a plan starts with a trigger: `+b`, `-b`, `+!g`",
        )
    unclosed = _unclosed(before)
    if tok is not None and value in _CLOSE and unclosed and _OPEN[unclosed[-1].value] != value:
        opener = unclosed[-1]
        return _error(
            f"expected `{_OPEN[opener.value]}` to close the `{opener.value}` at {opener.line}:{opener.column},"
            f" not `{value}`",
            where,
        )
    fix = _missing(text, start, pos, before + ([tok] if tok is not None else []), kind)
    if fix is not None:
        message, (line, column), hint = fix
        return _error(message, Span(path, line, column), hint)
    if tok is None and unclosed:
        opener = unclosed[-1]
        return _error(
            f"the `{opener.value}` at {opener.line}:{opener.column} is not closed",
            Span(path, opener.line, opener.column, opener.end_line, opener.end_column),
            f"close it with `{_OPEN[opener.value]}`",
        )
    got = f"`{value}`" if tok is not None else "the end of the text"
    hint = None
    if unclosed and _OPEN[unclosed[-1].value] in _names(expected):
        opener = unclosed[-1]
        hint = f"the `{opener.value}` at {opener.line}:{opener.column} is not closed"
    return _error(f"unexpected {got}: expected {_expected_words(expected)}", where, hint)


def _missing(text, start, pos, before, kind):
    """``(message, (line, column), hint)`` when a `.` or `;` inserted before ``pos`` lets the parse go further.

    ``before`` are the tokens up to the unexpected one, included.
    """
    tokens, before = before, [t for t in before if t.start_pos < pos]
    if not before:
        return None
    places = [before[-1]]
    for a, b in zip(reversed(tokens[:-1]), reversed(tokens[1:])):
        if b.line > a.end_line:  # the last token on its line: a `.` forgotten at a line's end
            if a is not places[0]:
                places.append(a)
            break
    best = None
    for after in places:
        following = [t for t in tokens if t.start_pos >= after.end_pos]
        # On a tie, `;` when the next line is indented (a step), else `.` (a new plan or belief).
        indented = (following[0].column if following else 1) > 1
        for mark in (";", ".") if indented else (".", ";"):
            got = _reach(text[: after.end_pos] + mark + text[after.end_pos :], start) - 1
            if got > pos and (best is None or got > best[0]):
                best = (got, mark, after)
    if best is None:
        return None
    _, mark, after = best
    at = (after.end_line, after.end_column)
    if mark == ".":
        what = kind if kind in ("plan", "belief", "rule", "initial goal") else "plan"
        return (f"expected `.` at the end of the {what}", at, "each belief, rule, initial goal and plan ends with `.`")
    return ("expected `;` between two steps of the body", at, "the steps of a body are separated by `;`")


def _reach(text: str, start: str) -> int:
    """How far ``text`` parses: the offset of its first error, or past its end."""
    try:
        asl_parser().parse(text, start=start)
    except UnexpectedCharacters as exc:
        return exc.pos_in_stream
    except UnexpectedToken as exc:
        return len(text) if exc.token.type == "$END" else exc.token.start_pos
    except UnexpectedEOF:
        return len(text)
    return len(text) + 1


# ---------------------------------------------------------------- reading the tokens around the error


def _tokens(text: str) -> list[Token]:
    """The text's tokens, up to the first that the lexer cannot read."""
    out: list[Token] = []
    try:
        for t in asl_parser().lex(text):
            out.append(t)
    except UnexpectedInput:
        pass
    return out


def _unclosed(tokens: list[Token]) -> list[Token]:
    stack: list[Token] = []
    for t in tokens:
        v = str(t)
        if v in _OPEN:
            stack.append(t)
        elif v in _CLOSE and stack and _OPEN[stack[-1].value] == v:
            stack.pop()
    return stack


def _clause_kind(tokens: list) -> tuple[str, int]:
    """The last component's kind (plan, belief, rule, initial goal, directive, sub-plans) and offset in the text."""
    depth = 0
    first = 0
    prev = None
    for i, t in enumerate(tokens):
        v = str(t)
        if v in _OPEN:
            depth += 1
        elif v in _CLOSE:
            depth = max(0, depth - 1)
            if depth == 0 and v == "}" and str(tokens[first]) == "{":
                first = i + 1
        elif v == "." and depth == 0:
            first, prev = i + 1, t
    clause = tokens[first:]
    if not clause:
        return "plan", 0
    head, at = str(clause[0]), clause[0].start_pos
    if head == "{":
        subplans = prev is not None and len(clause) > 1 and str(clause[1]) in "+-@^"
        return ("sub-plans" if subplans else "directive"), at
    if head in ("+", "-", "^", "@"):
        return "plan", at
    if head == "!":
        return "initial goal", at
    return ("rule" if any(str(t) == ":-" for t in clause) else "belief"), at


def _names(expected: set) -> list[str]:
    """Lark's terminal names as the text they stand for (``DOT`` is ``.``)."""
    out = []
    for name in expected:
        out.append(_terminal_text().get(name, name))
    return out


def _terminal_text() -> dict[str, str]:
    table = getattr(_terminal_text, "table", None)
    if table is None:
        table = {}
        for t in asl_parser().terminals:
            if t.pattern.type == "str":
                table[t.name] = t.pattern.value
        _terminal_text.table = table
    return table


def _expected_words(expected: set) -> str:
    names = set(_names(expected))
    words: list[str] = []
    if {"ATOM", "NUMBER"} <= names:
        names -= _TERM_STARTS
        words.append("a term")
    elif "ATOM" in names:
        names -= _LITERAL_STARTS
        words.append("a literal")
    if len(names & _OPERATORS) > 3:
        names -= _OPERATORS
        words.append("an operator")
    names.discard("UNNAMEDVAR")
    ordered = [f"`{n}`" for n in _ORDER if n in names]
    rest = sorted(n for n in names if n not in _ORDER)
    ordered += [_WORDS.get(n, f"`{n.lower()}`" if n.isupper() else f"`{n}`") for n in rest]
    words = ordered + words
    if not words:
        return "something else"
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]


def _end_span(path: str, text: str) -> Span:
    line = text.count("\n") + 1
    return Span(path, line, len(text) - (text.rfind("\n") + 1) + 1)


def _error(message: str, span: Span, hint: str | None = None) -> Diagnostic:
    return Diagnostic(Severity.ERROR, message, span, hint, "asl-syntax")
