"""What the checks of a compiled program share: findings made and placed (an error, a warning, the plan group's site)."""

from __future__ import annotations

from ...core.errors import Diagnostic, Severity
from ...core.ir import Span

__all__ = ["err", "warn", "at_site"]


def at_site(d: Diagnostic, site: str) -> Diagnostic:
    note = f"in the plan group instantiated by {site}"
    return Diagnostic(d.severity, d.message, d.span, f"{d.hint} ({note})" if d.hint else note, d.code)


def err(out: list, msg: str, span: Span | None, hint: str | None = None, code: str | None = None) -> None:
    out.append(Diagnostic(Severity.ERROR, msg, span, hint, code))


def warn(out: list, msg: str, span: Span | None, hint: str | None = None, code: str | None = None) -> None:
    out.append(Diagnostic(Severity.WARNING, msg, span, hint, code))

