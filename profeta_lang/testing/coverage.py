"""Plan coverage over a test session: which plans ever ran, counted by ``file:line``.

``pytest --profeta-coverage`` makes one :class:`PlanCoverage` for the
session; every run started by :func:`profeta_lang.testing.run_program` (or
watched with :func:`profeta_lang.testing.watch`) registers its program's
plans and counts the plans chosen. The table at the end of the session lists
every plan with its count, so the plans no test exercised stand out. An
``.asl`` run (:func:`profeta_lang.testing.run_asl`) registers and counts its
agents' plans the same way (:meth:`PlanCoverage.add_plan`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from ..core import ir
from ..core.trace import TraceEvent, TraceKind
from ..views.trace import plan_text

__all__ = ["PlanCoverage", "active", "activate"]

_active: "PlanCoverage | None" = None


def active() -> "PlanCoverage | None":
    """The session's coverage, when ``--profeta-coverage`` is on."""
    return _active


def activate(coverage: "PlanCoverage | None") -> "PlanCoverage | None":
    """Make ``coverage`` the session's; returns the one it replaces."""
    global _active
    old, _active = _active, coverage
    return old


def _key(plan: ir.Plan) -> tuple[str, int, str, str]:
    span = plan.span
    file = os.path.abspath(span.file) if span is not None else "?"
    return (file, span.line if span is not None else 0, plan.stage or "", plan_text(plan))


class PlanCoverage:
    """Counts of plans chosen, keyed by plan (file, line, stage, head); unexercised plans count 0.

    Args:
        root: paths under it are shown relative to it (the pytest rootdir).
    """

    def __init__(self, root: Path | str | None = None):
        self.root = Path(root).resolve() if root is not None else None
        self.counts: dict[tuple[str, int, str, str], int] = {}

    def add_program(self, program: ir.Program) -> None:
        """Register every plan of ``program`` (count 0 until chosen)."""
        for plan in program.plans:
            self.counts.setdefault(_key(plan), 0)

    def add_plan(self, file: str, line: int, head: str, stage: str = "") -> None:
        """Register one plan by where it is written and its head (an ``.asl`` plan: ``+!g(X) : c(X)``)."""
        self.counts.setdefault((os.path.abspath(file), line, stage, head), 0)

    def count_plan(self, file: str, line: int, head: str, stage: str = "") -> None:
        """Count one choice of the plan registered with :meth:`add_plan`."""
        key = (os.path.abspath(file), line, stage, head)
        self.counts[key] = self.counts.get(key, 0) + 1

    def __call__(self, ev: TraceEvent) -> None:
        """The observer: count each plan chosen."""
        if ev.kind is TraceKind.PLAN:
            key = _key(ev.data["plan"])
            self.counts[key] = self.counts.get(key, 0) + 1

    def _where(self, file: str, line: int) -> str:
        path = Path(file)
        if self.root is not None:
            try:
                path = path.relative_to(self.root)
            except ValueError:
                pass
        return f"{path}:{line}"

    def missed(self) -> list[str]:
        """``file:line  head`` of every registered plan that never ran."""
        return [f"{self._where(f, n)}  {head}" for (f, n, _s, head), c in sorted(self.counts.items()) if c == 0]

    def table(self) -> list[str]:
        """The report: a header, one row per plan (count, ``file:line``, stage, head), a total."""
        rows = [(str(c), self._where(f, n), s, head) for (f, n, s, head), c in sorted(self.counts.items())]
        if not rows:
            return ["no plans were run"]
        ran = sum(1 for (_, _, _, _), c in self.counts.items() if c)
        head = ("runs", "where", "stage", "plan")
        widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head[:3])]

        def line(cells: Any) -> str:
            return "  ".join([cells[0].rjust(widths[0]), cells[1].ljust(widths[1]), cells[2].ljust(widths[2]), cells[3]]).rstrip()

        out = [line(head)]
        out.extend(line(r) + ("   <- never ran" if r[0] == "0" else "") for r in rows)
        out.append(f"{ran} of {len(rows)} plans ran ({100 * ran // len(rows)}%)")
        return out
