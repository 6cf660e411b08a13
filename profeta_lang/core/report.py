"""Plain-text rendering of diagnostics: ``file:line:col: error: message``, the line, a caret.

Used by the engine's default reporter (stderr) and as the base of the CLI's
coloured output. Source text is read through :mod:`linecache`, so it works
for ``.pfa`` files, Python modules and text registered by a REPL.
"""

from __future__ import annotations

import linecache
import sys
from typing import TextIO

from .errors import Diagnostic, Severity
from .ir import Span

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


def _quote(span: Span, out: list[str]) -> None:
    """Append the source line of ``span`` and a caret under it (when the line is known)."""
    text = source_line(span.file, span.line)
    if text is None:
        return
    expanded = text.expandtabs(1)
    out.append("    " + expanded)
    col = max(1, span.column)
    width = 1
    if span.end_line == span.line and span.end_column and span.end_column > col:
        width = span.end_column - col
    width = max(1, min(width, len(expanded) - col + 1))
    out.append("    " + " " * (col - 1) + "^" * width)


def render(diag: Diagnostic, *, with_source: bool = True, verbose: bool = False) -> str:
    """The diagnostic as text: headline, the source line with a caret, where user code raised, the hint.

    ``verbose`` adds the whole Python traceback of a fault in user code.
    """
    head = diag.headline()
    if diag.handled:
        head += " (handled)"
    out = [head]
    span = diag.span
    if with_source and span is not None:
        _quote(span, out)
    origin = diag.origin
    if origin is not None and (span is None or (origin.file, origin.line) != (span.file, span.line)):
        out.append(f"  raised at {origin.file}:{origin.line}")
        if with_source:
            _quote(origin, out)
    if diag.hint:
        out.append(f"  hint: {diag.hint}")
    if verbose and diag.traceback:
        out.extend("  | " + line for line in diag.traceback.splitlines())
    return "\n".join(out)


class StderrReporter:
    """The engine's default reporter: writes each diagnostic to a stream (stderr).

    Failures a ``-g`` plan handled are left out unless ``verbose`` (they are
    the program working as written); ``quiet`` leaves out all but errors.
    """

    def __init__(self, stream: TextIO | None = None, *, verbose: bool = False, quiet: bool = False):
        self._stream = stream
        self.verbose = verbose
        self.quiet = quiet

    def __call__(self, diag: Diagnostic) -> None:
        if diag.handled and not self.verbose:
            return
        if self.quiet and diag.severity is not Severity.ERROR:
            return
        stream = self._stream or sys.stderr
        stream.write(render(diag, verbose=self.verbose) + "\n")
        stream.flush()
