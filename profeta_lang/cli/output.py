"""How the ``profeta`` command says things: lines on stderr, findings counted, diagnostics as JSON or in colour."""

from __future__ import annotations

import sys

from ..core.errors import Diagnostic, Severity
from ..core.report import render

__all__ = ["stderr", "count", "plural", "diag_json", "render_coloured"]


def stderr(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def count(diags: list[Diagnostic]) -> tuple[int, int]:
    errors = sum(1 for d in diags if d.severity is Severity.ERROR)
    warnings = sum(1 for d in diags if d.severity is Severity.WARNING)
    return errors, warnings


def plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def diag_json(d: Diagnostic) -> dict:
    s = d.span
    return {
        "file": s.file if s else None,
        "line": s.line if s else None,
        "column": s.column if s else None,
        "end_line": s.end_line if s else None,
        "end_column": s.end_column if s else None,
        "severity": d.severity.value,
        "message": d.message,
        "hint": d.hint,
        "code": d.code,
    }


def render_coloured(d: Diagnostic) -> str:
    """:func:`render` with ANSI colours (through rich): severity, caret and hint stand out."""
    from rich.console import Console
    from rich.text import Text

    colour = {"error": "bold red", "warning": "bold yellow", "note": "bold cyan"}[d.severity.value]
    lines = render(d).split("\n")
    out = Text()
    head = lines[0]
    marker = f"{d.severity.value}:"
    before, _, after = head.partition(marker)
    out.append(before, style="bold")
    out.append(marker, style=colour)
    out.append(after, style="bold")
    for line in lines[1:]:
        out.append("\n")
        if line.strip() and set(line.strip()) == {"^"}:
            out.append(line, style=colour)
        elif line.startswith("  hint:"):
            out.append("  hint:", style="bold cyan")
            out.append(line[len("  hint:"):])
        else:
            out.append(line)
    console = Console(force_terminal=True, color_system="standard", width=10_000, highlight=False)
    with console.capture() as cap:
        console.print(out, end="")
    return cap.get()
