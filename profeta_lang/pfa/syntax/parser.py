"""Parse ``.pfa`` text into a :class:`~.tree.File`, with errors in a user's words.

The grammar is ``grammar/profeta.lark`` (:mod:`.grammar`). Parsing is LALR(1). On a
syntax error the logical line that holds it is blanked out and the file is
parsed again, so that one run reports every broken line (up to
:data:`MAX_ERRORS`).
"""

from __future__ import annotations

import re
from typing import Any

from lark.exceptions import UnexpectedInput, VisitError
from lark.indenter import DedentError

from ...core.errors import Diagnostic, ProfetaSyntaxError, Severity
from . import tree as S
from .diagnose import _diagnose, _problem_diagnostic
from .fastpath import plan_lines
from .grammar import (  # also exported here, as before the grammar had a module
    grammar_path,
    lark_options,
    make_lark,
)
from .lalr import _PARSE_LOCK, _TRANSFORMER, _lark, _prepare
from .nodes import _BadLiteral

__all__ = ["grammar_path", "lark_options", "make_lark", "parse", "parse_or_raise", "MAX_ERRORS"]

#: Stop reporting syntax errors in one file after this many.
MAX_ERRORS = 30


# ---------------------------------------------------------------- logical lines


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


def _blank(lines: list[str], start: int, end: int, *, tidy: bool = True) -> None:
    """Blank lines ``start``..``end``; with ``tidy``, also the block headers left empty (one pass over the file).

    Blanking many extents at once passes ``tidy=False`` for each and tidies once
    at the end: tidying after each one re-read the whole file per broken line.
    """
    for k in range(start - 1, end):
        lines[k] = ""
    if tidy:
        _drop_empty_blocks(lines)


_BLOCK_HEAD = re.compile(r"\s*(def|if|elif|else)\b.*:\s*(#.*)?$")


def _drop_empty_blocks(lines: list[str]) -> None:
    """Blank block headers whose lines were all blanked (they would only give layout errors).

    One pass from the bottom up: a header blanked here can only empty the
    headers above it, which are read after it.
    """
    following: int | None = None  # the indentation of the next line that holds code, None at end of file
    for i in range(len(lines) - 1, -1, -1):
        line = lines[i]
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        indent = len(line) - len(line.lstrip())
        if _BLOCK_HEAD.match(line) and (following is None or following <= indent):
            lines[i] = ""
            continue
        following = indent


# ---------------------------------------------------------------- entry points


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
        _blank(lines, start, end, tidy=False)
    if problems:
        _drop_empty_blocks(lines)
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
