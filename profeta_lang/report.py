"""Plain-text rendering of diagnostics: ``file:line:col: error: message``, the line, a caret.

Used by the engine's default reporter (stderr) and as the base of the CLI's
coloured output. Source text is read through :mod:`linecache`, so it works
for ``.pfa`` files, Python modules and text registered by a REPL.
"""

from __future__ import annotations

import linecache
import sys
from typing import TextIO

from .errors import Diagnostic

__all__ = ["render", "source_line", "register_source", "StderrReporter"]


def register_source(filename: str, text: str) -> None:
    """Make ``text`` the source of ``filename`` for carets (REPL lines, strings parsed in tests)."""
    lines = text.splitlines(keepends=True)
    linecache.cache[filename] = (len(text), None, lines, filename)


def source_line(filename: str, line: int) -> str | None:
    """Line ``line`` (1-based) of ``filename`` without its newline, or None when unknown."""
    text = linecache.getline(filename, line)
    if not text:
        return None
    return text.rstrip("\r\n")


def render(diag: Diagnostic, *, with_source: bool = True) -> str:
    """The diagnostic as text: headline, then the source line with a caret, then the hint."""
    out = [diag.headline()]
    span = diag.span
    if with_source and span is not None:
        text = source_line(span.file, span.line)
        if text is not None:
            expanded = text.expandtabs(1)
            out.append("    " + expanded)
            col = max(1, span.column)
            width = 1
            if span.end_line == span.line and span.end_column and span.end_column > col:
                width = span.end_column - col
            width = max(1, min(width, len(expanded) - col + 1))
            out.append("    " + " " * (col - 1) + "^" * width)
    if diag.hint:
        out.append(f"  hint: {diag.hint}")
    return "\n".join(out)


class StderrReporter:
    """The engine's default reporter: writes each diagnostic to a stream (stderr)."""

    def __init__(self, stream: TextIO | None = None):
        self._stream = stream

    def __call__(self, diag: Diagnostic) -> None:
        stream = self._stream or sys.stderr
        stream.write(render(diag) + "\n")
        stream.flush()
