"""The compiler's findings as the protocol's diagnostics, one list per file.

An error in an included file is published in that file, and once more at
the ``include`` line of the root file that leads to it (with the included
findings as related information), so the file being edited shows it too.
"""

from __future__ import annotations

from collections import deque
from typing import Callable

from lsprotocol import types as T

from ..core.errors import Diagnostic, Severity
from ..core.ir import Span
from ..pfa.compile.fragment import Checked
from ..pfa.compile.model import Compiled
from .convert import Lines, uri_of
from .session import Session

__all__ = ["by_file"]

_SEVERITY = {
    Severity.ERROR: T.DiagnosticSeverity.Error,
    Severity.WARNING: T.DiagnosticSeverity.Warning,
    Severity.NOTE: T.DiagnosticSeverity.Information,
}


def _convert(d: Diagnostic, span: Span, lines: Lines, related: list | None = None) -> T.Diagnostic:
    where = T.Location(uri_of(span.file), lines.range(span))
    info = [T.DiagnosticRelatedInformation(where, f"hint: {d.hint}")] if d.hint else []
    return T.Diagnostic(
        range=where.range,
        message=d.message,
        severity=_SEVERITY.get(d.severity, T.DiagnosticSeverity.Information),
        code=d.code,
        source="profeta",
        related_information=(info + (related or [])) or None,
    )


def _reach(result: Compiled, root: str) -> dict[str, Span]:
    """For each file the root includes, directly or not: the root's ``include`` leading to it."""
    edges: dict[str, list] = {}  # by resolved path: a fragment's compile may name it otherwise (`../x.pfa`)
    for ref in result.index.refs if result.index is not None else ():
        if ref.kind == "include" and ref.scope:
            edges.setdefault(Session.key(ref.span.file), []).append(ref)
    leads: dict[str, Span] = {}
    root = Session.key(root)
    for first in edges.get(root, ()):
        queue = deque([first.scope])
        while queue:
            file = queue.popleft()
            if file in leads or Session.key(file) == root:
                continue
            leads[file] = first.span
            queue.extend(r.scope for r in edges.get(Session.key(file), ()))
    return leads


def by_file(checked: Checked, lines_of: Callable[[str], Lines]) -> dict[str, list[T.Diagnostic]]:
    """Diagnostics by file path: the checked file's, and each included file's (an empty list clears a file).

    A fragment checked through its includer publishes only its own and its
    includes' findings (:mod:`profeta_lang.pfa.compile.fragment`), not the includer's.
    """
    result, root = checked.result, checked.path
    out: dict[str, list[T.Diagnostic]] = {f: [] for f in checked.files}
    out.setdefault(root, [])
    leads = _reach(result, root)
    at_include: dict[Span, list[Diagnostic]] = {}
    for d in checked.diagnostics:
        span = d.span or Span(root, 1, 1)
        out.setdefault(span.file, []).append(_convert(d, span, lines_of(span.file)))
        if span.file != root and d.severity is Severity.ERROR and span.file in leads:
            at_include.setdefault(leads[span.file], []).append(d)
    root_lines = lines_of(root)
    for include, found in at_include.items():
        related = [
            T.DiagnosticRelatedInformation(T.Location(uri_of(d.span.file), lines_of(d.span.file).range(d.span)), d.message)
            for d in found
        ]
        n = len(found)
        summary = Diagnostic(
            Severity.ERROR,
            f"the included program has {n} error{'s' if n != 1 else ''}: {found[0].span}: {found[0].message}",
            include,
            None,
            "include",
        )
        out[root].append(_convert(summary, include, root_lines, related))
    return out
