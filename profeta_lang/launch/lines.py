"""A command line typed by a person (the REPL's prompt, the inspector's command box): :class:`LineError`, a bad one.

It lives here, below the tools, so that every tool that takes ``+b(...)``,
``-b(...)`` and ``!g(...)`` lines (:mod:`.attitudes`) reports a bad one the
same way: ``<repl>:1:col: error: ...`` with the line and a caret.
"""

from __future__ import annotations

import re

from ..core import ir
from ..core.errors import Diagnostic, Severity

__all__ = ["SOURCE", "WORD", "LineError"]

SOURCE = "<repl>"

WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


class LineError(Exception):
    """A bad command line: its diagnostic is shown, nothing was done."""

    def __init__(self, message: str, column: int = 1, end_column: int | None = None, hint: str | None = None):
        super().__init__(message)
        self.diagnostic = Diagnostic(
            Severity.ERROR, message, ir.Span(SOURCE, 1, column, 1 if end_column else None, end_column), hint
        )

    @classmethod
    def at(cls, message: str, span: ir.Span | None, hint: str | None = None) -> "LineError":
        if span is None:
            return cls(message, 1, None, hint)
        return cls(message, span.column, span.end_column, hint)
