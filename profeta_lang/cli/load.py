"""Loading a program for a verb, its diagnostics reported; the texts :func:`~.main.main` got in place of files."""

from __future__ import annotations

import contextlib
import signal
import threading
from pathlib import Path
from typing import Any, Iterator

from ..core.errors import Diagnostic, LoadTimeLimit, Severity
from ..core.report import render
from .output import count, plural, stderr

__all__ = ["IMPORT_HELP", "load_program", "load_time_limit", "given_sources", "sources_given"]

_sources: dict[str, str] = {}
"""Resolved path -> the text to compile instead of that file's, for the command being run (:func:`sources_given`)."""


@contextlib.contextmanager
def sources_given(sources: dict[str, str] | None) -> Iterator[None]:
    """While a command runs: ``sources`` (path -> text) stand for those files' content (``main(sources=...)``)."""
    global _sources
    _sources = {str(Path(p).resolve()): text for p, text in (sources or {}).items()}
    try:
        yield
    finally:
        _sources = {}


def given_sources() -> dict[str, str]:
    """The texts in force for the command being run: resolved path -> text."""
    return _sources


def _compile(path: str, *, run_imports: bool = True):
    from ..pfa import compile_file

    return compile_file(path, run_imports=run_imports, overrides=_sources)


IMPORT_HELP = ("import the Python modules the files name (their top-level code runs) and evaluate `if` "
               "conditions; by default the modules are only read")


def load_program(path: str, refusal: str, *, warnings: bool, run_imports: bool = True):
    """Compile ``path`` for a command, reporting its diagnostics; the program, or None on errors.

    ``refusal`` is the last line said when it has errors, with ``{path}`` and ``{errors}``.
    """
    if not Path(path).is_file():
        stderr(f"profeta: no such file: {path}")
        return None
    if Path(path).suffix == ".py":
        stderr(f"profeta: {path} is a Python program: run it with `python {path}` (profeta takes .pfa files)")
        return None
    try:
        result = _compile(path, run_imports=run_imports)
    except LoadTimeLimit as exc:
        _say_time_limit(path, exc)
        raise
    for d in result.diagnostics:
        if d.severity is Severity.ERROR or warnings:
            stderr(render(d))
    if result.program is None:
        errors, _ = count(result.diagnostics)
        stderr("profeta: " + refusal.format(path=path, errors=plural(errors, "error")))
        return None
    return result.program


@contextlib.contextmanager
def load_time_limit(seconds: float | None) -> Iterator[None]:
    """While programs load: after ``seconds`` of wall time, :class:`~..core.errors.LoadTimeLimit` is raised
    into whatever runs, a module's top-level code that sleeps or loops included (``--timeout``, R21).

    :func:`load_program` says where it stopped and re-raises it; the command exits as on any time limit.
    Only on the main thread (where signals arrive); None: no limit.
    """
    if seconds is None or threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        yield
        return

    def expired(signum: int, frame: Any) -> None:
        signal.setitimer(signal.ITIMER_REAL, 0)
        raise LoadTimeLimit(seconds)

    saved = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, max(0.001, float(seconds)))
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, saved)


def _say_time_limit(path: str, exc: LoadTimeLimit) -> None:
    limit = f"the {exc.seconds:g} s of --timeout"
    if exc.span is not None:
        stderr(render(Diagnostic(Severity.ERROR, f"importing `{exc.module}` did not finish within {limit}",
                                 exc.span, "its top-level code still ran: it sleeps, waits or loops at import",
                                 "import")))
    else:
        stderr(f"profeta: {path}: loading did not finish within {limit}")
    stderr(f"profeta: {path} not run: time limit reached while loading")
