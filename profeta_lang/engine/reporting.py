"""Diagnostics and trace events: what an engine tells its reporter and its observers, never failing while it tells."""

from __future__ import annotations

from typing import Any

from ..core import ir
from ..core.errors import Diagnostic, Severity
from ..core.faults import format_traceback, user_frame
from ..core.trace import TraceEvent, TraceKind

__all__ = ["Reporting"]


class Reporting:
    """Reports and traces for :class:`~profeta_lang.engine.Engine` (a mixin: the engine holds the state)."""

    _MAX_REPORTS_PER_CYCLE = 100  # past this, one cycle's reports are counted, then summed up (R18)

    def _diagnostic(self, severity: Severity, message: str, span: ir.Span | None, exc: BaseException | None = None,
                    hint: str | None = None) -> Diagnostic:
        """A diagnostic; for a fault in user code, with where it was raised and the whole traceback."""
        if exc is None:
            return Diagnostic(severity, message, span, hint)
        return Diagnostic(severity, message, span, hint, origin=user_frame(exc), traceback=format_traceback(exc))

    def _report(self, severity: Severity, message: str, span: ir.Span | None, *, exc: BaseException | None = None,
                hint: str | None = None, **extra: Any) -> None:
        diag = self._diagnostic(severity, message, span, exc, hint)
        if self._observers:
            kind = TraceKind.FAILURE if severity is Severity.ERROR else TraceKind.WARNING
            self._emit(kind, diagnostic=diag, **extra)
        self._deliver(diag)

    def _deliver(self, diag: Diagnostic) -> None:
        """Count ``diag`` and hand it to the reporter, which may do anything but take the engine down.

        One cycle hands over at most 100 reports; the rest are counted and
        summed up in one line when the next cycle reports (a plan that
        fails the same way in a loop must not flood the log).
        """
        if diag.severity is Severity.ERROR:
            self.failures += 1
        else:
            self.warnings += 1
        if self._report_cycle != self.cycle:
            self._sum_up_held()
            self._report_cycle = self.cycle
            self._reports_in_cycle = 0
        self._reports_in_cycle += 1
        if self._reports_in_cycle > self._MAX_REPORTS_PER_CYCLE:
            self._reports_held += 1
            if not self._wake.flag:  # a dozing agent in a system (agents/dozing.py) cycles to sum them up
                self._wake.set()
            return
        self._hand_over(diag)

    def _sum_up_held(self) -> None:
        held, self._reports_held = self._reports_held, 0
        if held:
            self._hand_over(Diagnostic(Severity.WARNING, f"{held:,} more report{'s' if held != 1 else ''} of cycle "
                                       f"{self._report_cycle} were not shown (at most {self._MAX_REPORTS_PER_CYCLE} a cycle)"))

    def _hand_over(self, diag: Diagnostic) -> None:
        try:
            self.reporter(diag)
        except KeyboardInterrupt:
            raise
        except BaseException:  # noqa: BLE001 - a broken reporter must not take the engine down
            pass

    def _emit(self, kind: TraceKind, **data: Any) -> None:
        event = TraceEvent(kind, self.cycle, self.clock.now(), data)
        for fn in self._observers:  # (a tuple, replaced, never changed: add_observer)
            try:
                fn(event)
            except KeyboardInterrupt:
                raise
            except BaseException:  # noqa: BLE001 - an observer must not take the engine down
                pass
