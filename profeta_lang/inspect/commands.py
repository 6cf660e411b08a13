"""The inspector's command box: ``+b(...)``, ``-b(...)``, ``!g(...)`` (or ``g(...)``) lines, read as the REPL reads them.

:class:`Commands` hosts the REPL's own :class:`~profeta_lang.launch.attitudes.Attitudes`
(the same checks: known names, arities, ground arguments; the same messages),
on one watched engine. The line is queued as the engine's external input
(``assert_belief`` / ``retract_belief`` / ``achieve``: thread-safe, R15), so
it may come from the server's thread while the run thread runs. The beliefs
the checks look at are the inspector's copy, not the live KB.
"""

from __future__ import annotations

import dataclasses
import threading
from typing import Any, Callable, Iterable

from ..core.report import register_source, render
from ..launch.attitudes import Attitudes
from ..launch.lines import WORD, LineError

__all__ = ["Commands", "SOURCE"]

#: The source name a bad command line is reported under: ``<inspector>:1:5: error: ...``.
SOURCE = "<inspector>"


class Commands(Attitudes):
    """The REPL's ``+``, ``-``, ``!`` lines on one watched engine.

    Args:
        watch: the agent's :class:`~profeta_lang.inspect.watch.Watch` (its engine, its belief copy).
        program: the agent's ``.pfa`` path, compiled once for the names it declares (None: the plans' names only).
        queued: called after a line was queued (a run that ended idle starts again).
        running: whether the run goes on (else the reply says the input waits for a step or a run).
    """

    def __init__(self, watch: Any, program: str | None, queued: Callable[[], None],
                 running: Callable[[], bool] = lambda: True):
        self._watch = watch
        self.engine = watch.engine
        self._program = program
        self._compiled: Any = None
        self._queued = queued
        self._running = running
        self.declared: dict[str, int] = {}
        self._said: list[str] = []
        self._lock = threading.Lock()  # one line at a time: `declared` and what was said are per line

    @property
    def running(self) -> bool:
        """Whether the run goes on: the REPL's reply then says nothing of stepping (its ``_when``)."""
        return self._running()

    @property
    def compiled(self) -> Any:
        """The agent's program as the front end compiled it (its declarations), or None."""
        if self._compiled is None and self._program:
            try:
                from ..pfa import compile_file

                result = compile_file(self._program)
                self._compiled = result if result.program is not None else False
            except Exception:  # noqa: BLE001 - without it, the plans' own names are checked
                self._compiled = False
        return self._compiled or None

    def write(self, text: str) -> None:
        """What the REPL would print: kept as the reply's ``said``."""
        self._said.append(text)

    def _believed(self) -> Iterable[tuple[str, int]]:
        with self._watch.lock:
            entries = list(self._watch.timeline.beliefs().values())
        return [(e[0], len(e[1])) for e in entries]

    def run(self, line: str) -> dict:
        """Check and queue one line: ``{"ok": True, "said": [...]}`` or ``{"ok": False, "error": text}``."""
        text = str(line).rstrip("\r\n")
        with self._lock:
            self._said = []
            register_source(SOURCE, text + "\n")
            try:
                self._line(text)
            except LineError as exc:
                return {"ok": False, "error": _rendered(exc) + "\n"}
            except Exception as exc:  # noqa: BLE001 - never a traceback to the page
                return {"ok": False, "error": f"{SOURCE}:1:1: error: {type(exc).__name__}: {exc}\n"}
            said = list(self._said)
        self._queued()
        return {"ok": True, "said": said}

    def _line(self, text: str) -> None:
        stripped = text.lstrip()
        if not stripped:
            raise LineError("expected +b(...), -b(...) or !g(...)", 1)
        col = len(text) - len(stripped) + 1
        first = stripped[0]
        if first in "+-!":
            self._attitude(first, stripped[1:], col + 1)
            return
        m = WORD.match(stripped)
        if m is not None and stripped[m.end():].lstrip().startswith("("):
            self._attitude("!", stripped, col)  # g(...) with no sign: a goal, as at the REPL's prompt
            return
        raise LineError(f"a command starts with +, - or !, not `{first}`", col, col + 1,
                        "+b(...) asserts a belief, -b(...) retracts it, !g(...) achieves a goal")


def _rendered(exc: LineError) -> str:
    diag = exc.diagnostic
    if diag.span is not None:
        diag = dataclasses.replace(diag, span=dataclasses.replace(diag.span, file=SOURCE))
    return render(diag)
