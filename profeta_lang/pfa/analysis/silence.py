"""``# profeta: ignore[code]``: a warning the author has read and accepts, kept out of the report.

A finding is silenced by a comment at the end of the line it points at::

    +obstacle() >> [ stop_robot(), wait_seconds(30) ]  # profeta: ignore[blocking-wait] as in the paper

``ignore[a, b]`` silences the findings with those codes (the ``code`` of
``profeta check --format json``), a bare ``ignore`` every warning of the
line. Errors are never silenced: a program with an error does not run, and
hiding why would only move the mistake. Anything after the mark is the
author's reason, for the reader.
"""

from __future__ import annotations

import re

from ...core.errors import Diagnostic, Severity
from ...core.report import source_line

__all__ = ["silenced", "without_silenced"]

_MARK = re.compile(r"#\s*profeta:\s*ignore(?:\[([^\]]*)\])?")


def silenced(d: Diagnostic) -> bool:
    """Whether ``d`` is a warning (or note) its source line silences with a ``# profeta: ignore`` comment."""
    if d.severity is Severity.ERROR or d.span is None:
        return False
    line = source_line(d.span.file, d.span.line)
    if line is None or "profeta" not in line:
        return False
    mark = _MARK.search(line)
    if mark is None:
        return False
    codes = mark.group(1)
    if codes is None:  # a bare `ignore`: every warning of the line
        return True
    return d.code is not None and d.code in {c.strip() for c in codes.split(",")}


def without_silenced(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    """``diagnostics`` less the silenced ones, in their order."""
    return [d for d in diagnostics if not silenced(d)]
