"""Parse ``.pfa`` text into a :class:`~.syntax.File`, with errors in a user's words.

The grammar is ``grammar/profeta.lark`` (:mod:`.grammar`). Parsing is LALR(1). On a
syntax error the logical line that holds it is blanked out and the file is
parsed again, so that one run reports every broken line (up to
:data:`MAX_ERRORS`).
"""

from __future__ import annotations

import re
from typing import Any

from lark import Token
from lark.exceptions import (
    UnexpectedCharacters,
    UnexpectedEOF,
    UnexpectedInput,
    UnexpectedToken,
    VisitError,
)
from lark.indenter import DedentError

from ...core.errors import Diagnostic, ProfetaSyntaxError, Severity
from ...core.ir import Span
from . import tree as S
from .fastpath import plan_lines
from .grammar import (  # also exported here, as before the grammar had a module
    grammar_path,
    lark_options,
    make_lark,
)
from .lalr import _PARSE_LOCK, _TRANSFORMER, _lark, _literals, _prepare
from .messages import (
    PREFIX_HINT,
    describe_character,
    describe_unexpected,
    misspelled_keyword,
    string_prefix,
)
from .nodes import _BadLiteral
from .scanner import COND_FILL, GUARD_OPEN, MAX_NESTING, Problem

__all__ = ["grammar_path", "lark_options", "make_lark", "parse", "parse_or_raise", "MAX_ERRORS"]

#: Stop reporting syntax errors in one file after this many.
MAX_ERRORS = 30


# ---------------------------------------------------------------- logical lines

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


def _logical_extent(lines: list[str], line_no: int) -> tuple[int, int]:
    """First and last line (1-based) of the logical line that holds ``line_no``."""
    line_no = max(1, min(line_no, len(lines)))
    start = line_no
    # Go up over continuation lines: those after a backslash, or more
    # indented than the statement and inside brackets.
    while start > 1:
        prev = lines[start - 2].rstrip()
        cur = lines[start - 1]
        cur_indent = len(cur) - len(cur.lstrip())
        if prev.endswith("\\"):
            start -= 1
            continue
        if prev.endswith(("[", "(", ",", "&", ">>", "/")) and cur.strip() and cur_indent > 0:
            start -= 1
            continue
        if cur.lstrip().startswith(("]", ")", ">>", "/", "&")):
            start -= 1
            continue
        break
    end = line_no
    while end < len(lines):
        cur = lines[end - 1].rstrip()
        nxt = lines[end]
        nxt_s = nxt.strip()
        if cur.endswith("\\") or cur.endswith(("[", "(", ",", "&", ">>", "/")):
            if nxt_s:
                end += 1
                continue
        if nxt_s.startswith(("]", ")", ">>", "&")):
            end += 1
            continue
        break
    head = lines[start - 1]
    if re.match(r"\s*(def|if|elif|else|class)\b", head):
        # A broken block header takes its block with it: its lines would only
        # give "unexpected indentation" errors.
        indent = len(head) - len(head.lstrip())
        while end < len(lines):
            nxt = lines[end]
            if nxt.strip() and len(nxt) - len(nxt.lstrip()) <= indent:
                break
            end += 1
    return start, end


def _blank(lines: list[str], start: int, end: int) -> None:
    for k in range(start - 1, end):
        lines[k] = ""
    _drop_empty_blocks(lines)


_BLOCK_HEAD = re.compile(r"\s*(def|if|elif|else)\b.*:\s*(#.*)?$")


def _drop_empty_blocks(lines: list[str]) -> None:
    """Blank block headers whose lines were all blanked (they would only give layout errors)."""
    changed = True
    while changed:
        changed = False
        for i, line in enumerate(lines):
            if not line.strip() or not _BLOCK_HEAD.match(line):
                continue
            indent = len(line) - len(line.lstrip())
            j = i + 1
            while j < len(lines) and (not lines[j].strip() or lines[j].lstrip().startswith("#")):
                j += 1
            if j >= len(lines) or len(lines[j]) - len(lines[j].lstrip()) <= indent:
                lines[i] = ""
                changed = True


# ---------------------------------------------------------------- entry points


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


def parse(text: str, path: str = "<string>") -> tuple[S.File | None, list[Diagnostic]]:
    """Parse ``text``; return the file and every syntax error found.

    When there are errors, the file returned holds only the lines that parse
    (None when even that failed); a caller that needs the whole file must
    check that the list of errors is empty.
    """
    if not text.endswith("\n"):
        text += "\n"
    lines = text.split("\n")
    if _FAST_PATH:
        fast = _parse_with_fast_path(lines, path)
        if fast is not None:  # Lark found nothing wrong: nor would it have below
            return fast, []
    diagnostics: list[Diagnostic] = []
    _, _, problems = _prepare(text)
    for problem in problems:
        diagnostics.append(_problem_diagnostic(problem, path))
        start, end = _logical_extent(lines, problem.line)
        if problem.kind == "string" and len(problem.text) == 3:
            end = len(lines)  # the rest of the file is inside the string
        _blank(lines, start, end)
    seen_lines: set[int] = set()
    for _ in range(MAX_ERRORS + 1):
        try:
            with _PARSE_LOCK:
                _TRANSFORMER.path = path
                current, _TRANSFORMER.originals, _ = _prepare("\n".join(lines))
                items = _lark().parse(current)
        except (UnexpectedInput, DedentError, _BadLiteral, VisitError) as exc:
            if isinstance(exc, VisitError):
                if not isinstance(exc.orig_exc, _BadLiteral):
                    raise exc.orig_exc from None
                exc = exc.orig_exc
            if isinstance(exc, _BadLiteral):
                diag = Diagnostic(Severity.ERROR, exc.message, exc.span, None, "syntax")
            else:
                diag = _diagnose(exc, path, lines)
            line = diag.span.line if diag.span else 1
            if line in seen_lines and not lines[line - 1].strip():
                # Blanking did not help (an error at end of file or in layout): stop.
                diagnostics.append(diag)
                break
            seen_lines.add(line)
            diagnostics.append(diag)
            start, end = _logical_extent(lines, line)
            token = getattr(exc, "token", None)
            if token is not None and isinstance(token.end_line, int) and token.line == line:
                end = max(end, min(token.end_line, len(lines)))  # a guard over several lines goes with its line
            if all(not lines[k - 1].strip() for k in range(start, end + 1)):
                break
            _blank(lines, start, end)
            continue
        # With syntax errors, the tree holds the lines that parse (the broken ones blanked
        # out), so that the compiler can still report what is wrong in the others.
        return S.File(path, tuple(items)), _dedupe(diagnostics)
    return None, _dedupe(diagnostics)


#: Read one-line top-level plans without Lark (:mod:`.fastpath`); False to compare.
_FAST_PATH = True


def _placeholder(line: int) -> str:
    return f"\x00profeta-fast-{line}"


def _parse_with_fast_path(lines: list[str], path: str) -> S.File | None:
    """The file with its one-line plans read by :mod:`.fastpath` and the rest by Lark.

    Each run of such plans (lines with nothing but blank lines and comments
    between them) becomes one ``stage(...)`` placeholder for Lark, on the
    run's first line, the run's other lines blanked (a few tokens for the
    run instead of dozens per plan: Lark's cost is per token); then the
    run's plans take its place again. None when Lark finds anything wrong:
    the caller parses the original text the usual way, so that every
    diagnostic is Lark's.
    """
    with _PARSE_LOCK:
        _TRANSFORMER.path = path
        plans = plan_lines(lines, _TRANSFORMER)
        if not plans:
            return None
        masked = list(lines)
        runs = _plan_runs(lines, plans)
        for first, run in runs.items():
            masked[first - 1] = f'stage("{_placeholder(first)}")'
            for number in run[1:]:
                masked[number - 1] = ""
        try:
            current, _TRANSFORMER.originals, problems = _prepare("\n".join(masked))
            if problems:
                return None
            items = _lark().parse(current)
        except Exception:
            return None
    out = []
    for item in items:
        if isinstance(item, S.Stage) and item.name.span is not None:
            number = item.name.span.line
            if item.name.value == _placeholder(number) and number in runs:
                out.extend(plans[n] for n in runs.pop(number))
                continue
        out.append(item)
    if runs:  # a placeholder went missing: trust only Lark
        return None
    return S.File(path, tuple(out))


def _plan_runs(lines: list[str], plans: dict[int, Any]) -> dict[int, list[int]]:
    """``{first line: [line of each plan of the run]}``: plans with only blank lines and comments between."""
    runs: dict[int, list[int]] = {}
    run: list[int] = []
    for number in sorted(plans):
        if run and not all(_blank_or_comment(lines[k - 1]) for k in range(run[-1] + 1, number)):
            run = []
        if not run:
            runs[number] = run
        run.append(number)
    return runs


def _blank_or_comment(text: str) -> bool:
    code = text.strip()
    return not code or code[0] == "#"


def _dedupe(diags: list[Diagnostic]) -> list[Diagnostic]:
    seen = set()
    out = []
    for d in diags:
        key = (d.span.line if d.span else 0, d.message)
        if key not in seen:
            seen.add(key)
            out.append(d)
    out.sort(key=lambda d: (d.span.line, d.span.column) if d.span else (0, 0))
    return out[:MAX_ERRORS]


def parse_or_raise(text: str, path: str = "<string>") -> S.File:
    """Parse ``text`` or raise :class:`ProfetaSyntaxError` for its first error."""
    tree, diags = parse(text, path)
    if diags:
        d = diags[0]
        raise ProfetaSyntaxError(d.message, d.span, d.hint, d.code)
    return tree
