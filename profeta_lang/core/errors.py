"""The project's errors and diagnostics: one small hierarchy, every error with a span.

Rendering (source line, caret, colours) is not done here but in
:mod:`profeta_lang.core.report` and the CLI.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from .ir import Span

__all__ = [
    "Severity",
    "Diagnostic",
    "ProfetaError",
    "ProfetaSyntaxError",
    "SemanticError",
    "PlanFailure",
    "ProfetaRuntimeError",
    "LoadTimeLimit",
]


class Severity(Enum):
    """How bad a diagnostic is."""

    ERROR = "error"
    """The program cannot be loaded or a step failed."""
    WARNING = "warning"
    """Legal but probably not what was meant."""
    NOTE = "note"
    """Extra information attached to another diagnostic."""


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One finding: where, how bad, what, and optionally a hint and a stable code.

    A fault in user Python code (an action, a sensor, a statement) also says
    where in that code it was raised (``origin``: the innermost frame of the
    user's, shown under the plan's position) and keeps the whole
    ``traceback`` for ``-v`` and for embedders. ``handled`` marks a failure
    that a ``-g`` plan took care of: part of the program's normal running,
    so the command line shows it only with ``-v``.
    """

    severity: Severity
    message: str
    span: Span | None = None
    hint: str | None = None
    code: str | None = None
    origin: Span | None = None
    traceback: str | None = None
    handled: bool = False

    def headline(self) -> str:
        """``file:line:col: error: message`` (or without the position when unknown)."""
        where = f"{self.span}: " if self.span is not None else ""
        return f"{where}{self.severity.value}: {self.message}"


class ProfetaError(Exception):
    """Base of every error the project raises on purpose; carries a span and a hint."""

    severity = Severity.ERROR

    def __init__(self, message: str, span: Span | None = None, hint: str | None = None, code: str | None = None):
        super().__init__(message)
        self.message = message
        self.span = span
        self.hint = hint
        self.code = code

    def diagnostic(self) -> Diagnostic:
        """This error as a :class:`Diagnostic`."""
        return Diagnostic(self.severity, self.message, self.span, self.hint, self.code)

    def __str__(self) -> str:
        return self.diagnostic().headline()


class ProfetaSyntaxError(ProfetaError):
    """Text that does not parse (a ``.pfa`` file, a REPL line, an embedded Python snippet)."""


class SemanticError(ProfetaError):
    """Text that parses but means nothing valid (unknown name, wrong arity, ...)."""


class ProfetaRuntimeError(ProfetaError):
    """A misuse of the engine's API found while running."""


class PlanFailure(Exception):
    """Raised inside a plan step to make the running goal fail (R12); ``fail()`` raises it."""


class LoadTimeLimit(BaseException):
    """Raised into a module's top-level code that is still running when loading's time is up (``--timeout``).

    A ``BaseException``, like ``KeyboardInterrupt``, so that no ``except
    Exception`` of the user's swallows it. The compiler notes where the
    module was imported (``span``, ``module``) on its way out.
    """

    def __init__(self, seconds: float):
        super().__init__(seconds)
        self.seconds = seconds
        self.span: Span | None = None
        self.module: str | None = None
