"""Loading a program for a verb, its diagnostics reported; the texts :func:`~.main.main` got in place of files."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Iterator

from ..core.errors import Severity
from ..core.report import render
from .output import count, plural, stderr

__all__ = ["IMPORT_HELP", "load_program", "given_sources", "sources_given"]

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
    result = _compile(path, run_imports=run_imports)
    for d in result.diagnostics:
        if d.severity is Severity.ERROR or warnings:
            stderr(render(d))
    if result.program is None:
        errors, _ = count(result.diagnostics)
        stderr("profeta: " + refusal.format(path=path, errors=plural(errors, "error")))
        return None
    return result.program
