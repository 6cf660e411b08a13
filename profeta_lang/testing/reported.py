"""What a test run reported, as a list: :class:`Errors` of :class:`Reported` diagnostics.

``run.errors`` was once one string (every diagnostic rendered); iterating it
gave characters. It is now a list of :class:`Reported`, one a diagnostic,
each with its ``message``, ``severity``, ``at`` (``file:line``) and the
``plan`` whose step failed. The old uses keep working: ``str(run.errors)`` is
the old text, ``run.errors == ""`` compares it, and ``"some words" in
run.errors`` looks for them in that text.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable

from ..core.errors import Diagnostic
from ..core.report import render

__all__ = ["Errors", "Reported"]


@dataclass(frozen=True)
class Reported:
    """One diagnostic a run reported: ``message`` at ``at`` (``file:line``), in ``plan`` (its head) or None.

    ``severity`` is ``"error"`` or ``"warning"``; ``handled`` says a failure
    plan took it; ``diagnostic`` is the engine's own record. ``str()`` is the
    diagnostic rendered as ``profeta run`` prints it (line and caret included).
    """

    message: str
    severity: str
    at: str | None
    plan: str | None
    handled: bool
    diagnostic: Diagnostic

    def __str__(self) -> str:
        return render(self.diagnostic)


class Errors(list):
    """A list of :class:`Reported`; ``str()``, ``==`` and ``in`` with a str read the rendered text, as before."""

    __hash__ = None  # type: ignore[assignment]  (a list, unhashable)

    def __init__(self, items: Iterable[Reported] = ()):
        super().__init__(items)

    def __str__(self) -> str:
        return "".join(str(r) + "\n" for r in self)

    def __contains__(self, item: Any) -> bool:
        # `"raised InjectedFault" in run.errors` was a substring test on the text: keep it one.
        if isinstance(item, str):
            return item in str(self)
        return super().__contains__(item)

    def __eq__(self, other: object) -> bool:
        # `run.errors == ""` compared the text: keep it a comparison of the text.
        if isinstance(other, str):
            return str(self) == other
        return super().__eq__(other)

    def __ne__(self, other: object) -> bool:
        return not self == other


def reported(diagnostics: Iterable[Diagnostic], where: Any, plans: dict[tuple[str, Any], str]) -> Errors:
    """``diagnostics`` as :class:`Errors`; ``where(span)`` is ``file:line``, ``plans`` maps (message, span) to a plan head."""
    return Errors(Reported(d.message, d.severity.value, where(d.span), plans.get((d.message, d.span)), bool(d.handled), d)
                  for d in diagnostics)
