"""What the ways of ``profeta run`` share: the reporter, the files written, agents' names, a signal's exit code."""

from __future__ import annotations

import signal
import sys
from pathlib import Path
from typing import Any, Callable

from ..core.errors import Diagnostic, Severity
from .output import stderr

__all__ = ["make_reporter", "FailFast", "FAIL_FAST_LINE", "open_output", "agent_name", "close_all", "signal_exit",
           "program_digest"]

#: What ``profeta run --fail-fast`` says last, after the failure's own diagnostic.
FAIL_FAST_LINE = "profeta: stopped at the first failure (--fail-fast)"


def make_reporter(quiet: bool, verbose: bool = False) -> Callable[[Diagnostic], None]:
    """The run's reporter: errors always, warnings unless ``quiet``, handled failures and tracebacks with ``verbose``."""
    from ..core.report import StderrReporter

    return StderrReporter(verbose=verbose, quiet=quiet)


class FailFast:
    """``--fail-fast``: a reporter that passes every diagnostic on and stops the run at the first failure.

    A failure is an error no plan handled (a ``-g`` plan that takes a failing
    goal over is the program's own recovery, R12); warnings never stop a run.
    ``stop`` is the engine's or the system's ``stop`` (safe from any thread);
    :attr:`failed` says whether it was called.
    """

    def __init__(self, report: Callable[[Diagnostic], None]):
        self.report = report
        self.stop: Callable[[], None] | None = None
        self.failed = False

    def attach(self, stop: Callable[[], None]) -> None:
        """Stop the run with ``stop``; at once if a failure came already (while the program loaded)."""
        self.stop = stop
        if self.failed:
            stop()

    def __call__(self, diagnostic: Diagnostic) -> None:
        self.report(diagnostic)
        if diagnostic.severity is Severity.ERROR and not diagnostic.handled and not self.failed:
            self.failed = True
            if self.stop is not None:
                self.stop()


def open_output(path: str, what: str):
    try:
        if path.endswith(".gz"):
            import gzip

            return gzip.open(path, "wt", encoding="utf-8")
        return open(path, "w", encoding="utf-8")
    except OSError as exc:
        stderr(f"profeta: cannot write the {what} {path}: {exc.strerror or exc}")
        return None


def agent_name(given: str | None, program: Any, path: str) -> str:
    """An agent's name: the command line's, else the program's ``option name``, else the file's stem."""
    return given or str(program.options.get("name") or Path(path).stem)


def close_all(closers: list[Callable[[], None]]) -> None:
    """Finish the recording and trace files, whatever went wrong before."""
    for close in closers:
        try:
            close()
        except Exception:
            pass


def signal_exit(signals: Any) -> int | None:
    """After a run: the exit code of the SIGINT or SIGTERM that stopped it (said in one line), or None."""
    from ..launch.signals import SignalStop, exit_code_for

    sys.stdout.flush()
    if signals.signum == signal.SIGPIPE:  # nobody reads the output any more: ended quietly, as Unix tools end
        return exit_code_for(signal.SIGPIPE)
    if signals.signum not in SignalStop._HANDLED:
        return None
    stderr("profeta: interrupted" if signals.signum == signal.SIGINT else "profeta: terminated (SIGTERM)")
    return exit_code_for(signals.signum)


def signalled_outcome(outcome: Any, signals: Any) -> Any:
    """How a run ended, for its recordings: ``outcome``, unless a signal stopped it (SIGTERM: terminated,
    SIGINT: interrupted, the wall-clock alarm: the time limit), which the run itself sees as a stop."""
    from ..engine.machine import RunResult

    if signals.signum == signal.SIGALRM:  # the wall-clock limit, reached inside user code that blocked
        return RunResult.TIME_LIMIT
    if signals.signum == signal.SIGTERM:
        return RunResult.TERMINATED
    if signals.signum is not None:
        return RunResult.INTERRUPTED
    return outcome


def program_digest(path: str) -> str | None:
    """The SHA-1 a recording keeps of the program's file (the replay package, imported only when a run records)."""
    from ..replay import source_digest

    return source_digest(path)
