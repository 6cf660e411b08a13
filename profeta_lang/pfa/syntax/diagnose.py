"""Syntax errors in a user's words, at the place a reader looks: a mistake the scanner found, or what Lark raised.

:func:`_problem_diagnostic` words a mistake of :mod:`.scanner` (a string or
a bracket never closed, a guard's brackets, values nested too deep);
:func:`_diagnose` words a Lark exception (first looking for a line of Python
pasted where a ``.pfa`` line was expected), placed at the token, the end of
its line or the next line of code, with the token's text as the file has
it. Most of the sentences come from :mod:`.messages`.
"""

from __future__ import annotations

import re

from lark import Token
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedToken
from lark.indenter import DedentError

from ...core.errors import Diagnostic, Severity
from ...core.ir import Span
from .lalr import _literals
from .messages import (
    PREFIX_HINT,
    describe_character,
    describe_unexpected,
    misspelled_keyword,
    string_prefix,
)
from .scanner import COND_FILL, GUARD_OPEN, MAX_NESTING, Problem

_CLOSER = {"(": ")", "[": "]", "{": "}"}


def _problem_diagnostic(p: Problem, path: str) -> Diagnostic:
    """The words for a mistake the scanner found."""
    span = Span(path, p.line, p.column)
    if p.kind == "string":
        if len(p.text) == 3:
            hint = f"close it with {p.text} (a triple-quoted string may span lines)"
        else:
            hint = f"add the closing {p.text} on the same line (or use triple quotes for several lines)"
        return Diagnostic(Severity.ERROR, "this string is never closed", span, hint, "syntax")
    if p.kind == "guard":
        return Diagnostic(
            Severity.ERROR,
            "the brackets of this guard do not balance",
            span,
            "write the guard as `(lambda: <condition>)`, with as many `)` as `(`",
            "syntax",
        )
    if p.kind == "depth":
        return Diagnostic(
            Severity.ERROR,
            f"brackets nested more than {MAX_NESTING} deep",
            span,
            "build a value this deep in a Python statement or module, and pass it by name",
            "syntax",
        )
    closer = _CLOSER[p.text]
    return Diagnostic(
        Severity.ERROR,
        f"this `{p.text}` is never closed",
        span,
        f"add `{closer}` at the end of the {'body' if p.text == '[' else 'arguments'}",
        "syntax",
    )


def _line_text(lines: list[str], line: int) -> str:
    if 1 <= line <= len(lines):
        return lines[line - 1]
    return ""


def _diagnose(exc: Exception, path: str, lines: list[str]) -> Diagnostic:
    line_no = getattr(exc, "line", None)
    if isinstance(line_no, int) and 1 <= line_no <= len(lines):
        known = _known_line_mistake(lines[line_no - 1], path, line_no)
        if known is not None:
            return known
    if isinstance(exc, UnexpectedCharacters):
        text = _line_text(lines, exc.line)
        col = exc.column
        before = text[: col - 1]
        char = text[col - 1] if 0 < col <= len(text) else "\n"
        msg, hint = describe_character(char, before, text[col - 1 :])
        return Diagnostic(Severity.ERROR, msg, Span(path, exc.line, col), hint, "syntax")
    if isinstance(exc, UnexpectedToken):
        tok = exc.token
        expected = set(exc.expected) if exc.expected else set()
        if getattr(exc, "interactive_parser", None) is not None:
            try:
                expected = set(exc.interactive_parser.accepts()) or expected
            except Exception:
                pass
        line = tok.line if tok.line is not None and tok.line > 0 else len(lines)
        col = tok.column if tok.column is not None and tok.column > 0 else 1
        if tok.type in ("_NL",) and tok.line is not None:
            # A newline token starts at the end of the line it ends.
            text = _line_text(lines, line)
            col = len(text.rstrip()) + 1
            code_part = text.split("#", 1)[0].rstrip() if "#" in text else text.rstrip()
            col = len(code_part) + 1
        if tok.type in ("_INDENT", "_DEDENT") or tok.type == "$END":
            line, col = _after_last_code(lines, line)
            if tok.type == "_INDENT":
                line = _next_code_line(lines, tok.line or 1)
                text = _line_text(lines, line)
                col = len(text) - len(text.lstrip()) + 1
        if expected == {"PYCOND"}:
            # The scanner found no `:` ending the line outside brackets and strings.
            text = _line_text(lines, line)
            return Diagnostic(
                Severity.ERROR,
                "expected `:` at the end of this line, after the condition",
                Span(path, line, len(text.split("#", 1)[0].rstrip()) + 1),
                "`if` and `elif` lines end with `:` (their block follows on indented lines); "
                "the condition's brackets and strings must close on its line",
                "syntax",
            )
        context = _line_text(lines, line)[: col - 1]
        if tok.type == "STRING" and string_prefix(context):
            prefix = string_prefix(context)
            return Diagnostic(
                Severity.ERROR,
                f"a string cannot have a prefix here: `{prefix}\"...\"`",
                Span(path, line, col - len(prefix)),
                PREFIX_HINT,
                "syntax",
            )
        near = misspelled_keyword(context) if tok.type in ("NAME", "STRING", "STAR") else None
        if near is not None:
            word, keyword = near
            start = len(context) - len(context.lstrip()) + 1
            return Diagnostic(
                Severity.ERROR, f"unknown keyword `{word}`", Span(path, line, start), f"did you mean `{keyword}`?", "syntax"
            )
        if tok.type == "_NL" or not context.strip():
            context = _prev_code(lines, line, col)
        msg, hint = describe_unexpected(expected, tok.type, _unmasked(tok, lines), _literals(), context)
        if tok.type in ("_INDENT", "_DEDENT"):
            msg, hint = _with_tab(lines, line, msg, hint)
        return Diagnostic(Severity.ERROR, msg, Span(path, line, col), hint, "syntax")
    if isinstance(exc, UnexpectedEOF):
        line, col = _after_last_code(lines, len(lines))
        return Diagnostic(Severity.ERROR, "unexpected end of file", Span(path, line, col), "is a `]` or `)` missing?", "syntax")
    if isinstance(exc, DedentError):
        m = re.search(r"line (\d+)", str(exc))
        line = int(m.group(1)) if m else 1
        msg, hint = _with_tab(
            lines,
            line,
            "this line's indentation matches no enclosing block",
            "indent the lines of a `def` or `if` block by the same amount",
        )
        return Diagnostic(Severity.ERROR, msg, Span(path, line, 1), hint, "syntax")
    return Diagnostic(Severity.ERROR, f"cannot parse this file: {exc}", Span(path, 1, 1), None, "syntax")


def _unmasked(tok: Token, lines: list[str]) -> str:
    """A token's text as the file has it (a masked guard or condition has the same place and length)."""
    value = str(tok)
    if value[:1] not in (GUARD_OPEN, COND_FILL) or not tok.line or not tok.end_line:
        return value
    first, last = tok.line, tok.end_line
    if first == last:
        return _line_text(lines, first)[tok.column - 1 : tok.end_column - 1]
    parts = [_line_text(lines, first)[tok.column - 1 :]]
    parts += [_line_text(lines, k) for k in range(first + 1, last)]
    parts.append(_line_text(lines, last)[: tok.end_column - 1])
    return "\n".join(parts)


def _with_tab(lines: list[str], line: int, msg: str, hint: str | None) -> tuple[str, str | None]:
    """An indentation error's words, saying so when the line's indentation holds a tab."""
    text = _line_text(lines, line)
    indent = text[: len(text) - len(text.lstrip(" \t"))]
    if "\t" not in indent:
        return msg, hint
    return (
        f"{msg}: the indentation holds a tab",
        "indent with spaces only (a tab counts as 8 columns, which rarely matches the lines around it)",
    )


def _next_code_line(lines: list[str], line: int) -> int:
    k = line + 1
    while k <= len(lines):
        t = lines[k - 1].strip()
        if t and not t.startswith("#"):
            return k
        k += 1
    return line


_PY_CLASS = re.compile(r"\s*class\s+([A-Za-z_][A-Za-z0-9_]*)\s*\(\s*(\w+)")
_PY_LINE = re.compile(r"\s*(print|return|for|while|with|try|except|lambda)\b")


def _known_line_mistake(text: str, path: str, line: int) -> Diagnostic | None:
    """A whole line of Python where a .pfa line was expected (pasted from a DSL program)."""
    m = _PY_CLASS.match(text)
    if m:
        name, base = m.group(1), m.group(2)
        decl = {"Belief": "belief", "SingletonBelief": "singleton", "Reactor": "reactor", "Goal": "goal"}.get(base)
        hint = (
            f"declare it in .pfa: `{decl} {name}/N`, N being its number of arguments"
            if decl
            else "actions and sensors are Python classes: define them in a module and `import` it"
        )
        col = len(text) - len(text.lstrip()) + 1
        return Diagnostic(Severity.ERROR, "a Python class cannot be defined in a .pfa file", Span(path, line, col), hint, "syntax")
    m = _PY_LINE.match(text)
    if m and not text.strip().startswith("lambda"):
        col = len(text) - len(text.lstrip()) + 1
        return Diagnostic(
            Severity.ERROR,
            f"`{m.group(1)}` is Python, not a .pfa line",
            Span(path, line, col),
            'Python runs in guards `(lambda: ...)`, in body statements `"..."` and in imported modules',
            "syntax",
        )
    return None


def _after_last_code(lines: list[str], upto: int) -> tuple[int, int]:
    k = min(upto, len(lines))
    while k > 1 and not lines[k - 1].strip():
        k -= 1
    text = lines[k - 1] if lines else ""
    return k, len(text.rstrip()) + 1


def _prev_code(lines: list[str], line: int, col: int) -> str:
    text = _line_text(lines, line)[: col - 1]
    if text.strip():
        return text
    k = line - 1
    while k >= 1:
        t = lines[k - 1].split("#", 1)[0]
        if t.strip():
            return t
        k -= 1
    return ""
