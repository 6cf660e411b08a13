"""``profeta repl``'s :class:`Session`: explore a running program from a prompt.

A :class:`Session` holds one engine (and the program it was loaded from) and
executes command lines: ``+b(...)``, ``-b(...)``, ``!g(...)``, ``kb``,
``plans``, ``step``, ``run``/``pause``, ... (``help`` lists them,
:data:`COMMANDS`; see ``docs/repl.md``). Loading and the session's own
commands are here; the others are mixed in from :mod:`.attitudes` (``+``,
``-``, ``!``), :mod:`.show` (``kb``, ``plans``, ...) and :mod:`.running`
(``step``, ``run``, ...). It writes everything through one function, so the
same session serves a terminal (prompt_toolkit: history, completion; rich
tables) and piped input (plain text, each command echoed after ``> ``),
which is how tests drive it (:mod:`.terminal`).

A bad line never ends the session: it gets ``<repl>:1:col: error: ...``,
the line, a caret, and the engine is untouched.
"""

from __future__ import annotations

import sys
import threading
from pathlib import Path
from typing import Any, Callable

from ..core import ir
from ..core.clock import RealClock
from ..core.errors import Diagnostic, Severity
from ..core.report import render
from ..launch.build import build_engine, uses_virtual_time
from ..views.trace import TextTrace
from .attitudes import Attitudes
from .base import BaseSession
from .clock import PacedClock
from .line import LineError
from .running import RunCommands
from .show import ShowCommands

__all__ = ["Session", "COMMANDS"]

#: command -> (argument synopsis, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "+b(...)": ("", "assert a belief (an undeclared name becomes a plain belief)"),
    "-b(...)": ("", "retract a belief"),
    "!g(...)": ("", "achieve a goal (or just type g(...))"),
    "kb": ("[PATTERN]", "the beliefs; a pattern with variables (\"X\", _) filters; of a rule, its solutions"),
    "plans": ("[NAME]", "the plans (of trigger NAME) with their source positions"),
    "stage": ("", "the current stage"),
    "stages": ("", "every stage"),
    "intentions": ("", "the intention stack, top first, with each intention's remaining steps"),
    "events": ("", "the event queue, oldest first"),
    "step": ("[N|Ss]", "run N cycles (default 1), or S seconds of engine time (step 5s), and show what happened"),
    "run": ("", "run in the background (the prompt stays usable)"),
    "pause": ("", "stop a background run"),
    "wait": ("[SECONDS]", "wait until a background run halts or has nothing left to do (at most SECONDS, 10)"),
    "trace": ("on|off", "show every cycle's decisions while running"),
    "load": ("FILE", "load another program (a fresh engine)"),
    "reload": ("", "load the program again from its file (a fresh engine)"),
    "help": ("", "this list"),
    "quit": ("", "leave (or Ctrl-D)"),
}

# Words a user of another BDI tool or shell types for a command that has another name here.
_SYNONYMS = {
    "beliefs": "kb", "belief": "kb", "facts": "kb", "bb": "kb", "ls": "kb",
    "goals": "events", "queue": "events", "stack": "intentions", "intents": "intentions",
    "go": "run", "continue": "run", "stop": "pause", "next": "step", "cycle": "step", "open": "load",
}


class Session(Attitudes, ShowCommands, RunCommands, BaseSession):
    """One REPL session: a program, its engine, and the commands that act on them.

    Args:
        write: where output goes (one string, no trailing newline, per call).
        virtual: force a virtual (True) or real (False) clock; None: the program's option.
        rich_tables: draw tables with rich (a terminal); plain text otherwise.
        record: record the engine's external input to this file.
    """

    COMMANDS = COMMANDS
    SYNONYMS = _SYNONYMS
    VALUES_HELP = "values use the language's syntax: 1, 2.5, \"text\", (1, 2); \"X\" and _ are variables"

    def __init__(
        self,
        write: Callable[[str], None],
        *,
        virtual: bool | None = None,
        rich_tables: bool = False,
        record: str | None = None,
    ):
        self.write = write
        self.virtual = virtual
        self.rich_tables = rich_tables
        self.path: str | None = None
        self.compiled: Any = None
        self.engine: Any = None
        self.declared: dict[str, int] = {}  # beliefs declared at the prompt -> arity
        self.trace_on = False
        self._trace: TextTrace | None = None
        self._thread: threading.Thread | None = None
        self._record_path: str | None = None
        self._recorder: Any = None
        self._record_file: Any = None
        self.switch: Callable[[str, int], bool] | None = None  # a Jason file loaded: its own session (terminal.py)
        self._new_engine(None)
        if record:
            self.start_recording(record)

    # ------------------------------------------------------------ program and engine

    def _make_clock(self, program: ir.Program | None):
        virtual = uses_virtual_time(program, self.virtual, default=program is None)
        return PacedClock() if virtual else RealClock()

    def _new_engine(self, program: ir.Program | None) -> None:
        trace = TextTrace(self.write, diagnostics=False) if self.trace_on else None
        # The program's options as `profeta run` applies them; load may raise: the session keeps its engine.
        engine = build_engine(program, clock=self._make_clock(program), reporter=self._report,
                              observers=(trace,) if trace is not None else ())
        if self._recorder is not None:
            self._close_recording("a recording covers one engine; this one starts afresh")
        if self.engine is not None:
            self.engine.shutdown()  # the engine replaced: its stop() hooks run (R20)
        self._trace = trace
        self.engine = engine  # build_engine made it PROFETA's engine too (for PROFETA.assert_belief in actions)
        self.declared = {}

    def start_recording(self, path: str) -> None:
        """Record the current engine's external input to ``path`` (for ``profeta run --replay``)."""
        from ..replay import Recorder, source_digest

        self._record_path = path
        if path.endswith(".gz"):
            import gzip

            self._record_file = gzip.open(path, "wt", encoding="utf-8")
        else:
            self._record_file = open(path, "w", encoding="utf-8")
        clock = "virtual" if self.engine.clock.virtual else "real"
        self._recorder = Recorder(self._record_file, self.engine, program=self.path, clock=clock,
                                  source_sha1=source_digest(self.path))
        self.engine.add_observer(self._recorder)

    def _close_recording(self, note: str | None = None) -> None:
        if self._recorder is not None:
            self._recorder.close()
            self._record_file.close()
            self._recorder = None
            if note:
                self.write(f"recording {self._record_path} closed: {note}")

    def load(self, path: str, column: int = 1) -> bool:
        """Compile and load ``path`` into a fresh engine; on errors keep what was loaded."""
        from ..pfa import compile_file

        self._pause(quiet=True)
        if not Path(path).is_file():
            raise LineError(f"no such file: {path}", column, column + len(path))
        if Path(path).suffix in (".asl", ".mas2j"):
            if self.switch is not None:  # the terminal's: a Jason session takes over
                return self.switch(path, column)
            raise LineError(f"{path} is a Jason file: it has a session of its own", column, column + len(path),
                            f"profeta repl {path}")
        if self.path is not None:
            # A fresh start: the program's own Python modules (a simulated world...) are imported anew.
            _forget_modules_under(Path(path).resolve().parent)
            _forget_modules_under(Path(self.path).resolve().parent)
        result = compile_file(path)
        for d in result.diagnostics:
            if d.severity is Severity.ERROR:
                self.write(render(d))
        if result.program is None:
            errors = sum(1 for d in result.diagnostics if d.severity is Severity.ERROR)
            self.write(f"{path} not loaded: {errors} error{'s' if errors != 1 else ''}"
                       + ("; the previous program is still loaded" if self.path else ""))
            return False
        old_path, old_compiled = self.path, self.compiled
        self.path, self.compiled = path, result
        try:
            self._new_engine(result.program)
        except Exception as exc:
            self.path, self.compiled = old_path, old_compiled
            self.write(f"{path}: loading the program failed: {type(exc).__name__}: {exc}")
            return False
        program = result.program
        n = len(program.plans)
        stages = len(program.stages)
        queued = sum(1 for item in program.setup if isinstance(item, (ir.InitialBelief, ir.InitialGoal)))
        tail = f"; {queued} start-up input{'s' if queued != 1 else ''} queued (step or run)" if queued else ""
        rules = len(program.rules)
        ruled = f", {rules} rule{'s' if rules != 1 else ''}" if rules else ""
        self.write(f"loaded {path}: {n} plan{'s' if n != 1 else ''}, {stages} stage{'s' if stages != 1 else ''}{ruled}{tail}")
        return True

    def close(self) -> None:
        """Stop a background run, shut the engine down (its stop() hooks, R20) and close the recording."""
        self._pause(quiet=True)
        self.engine.shutdown()
        self._close_recording()

    def interrupted(self) -> None:
        """Ctrl-C at the prompt: a background run is paused (and the prompt comes back)."""
        if self.running:
            self._pause()

    # ------------------------------------------------------------ names

    def completions(self) -> list[str]:
        """Every word worth completing: commands, beliefs, goals, actions, stages."""
        words = {c for c in COMMANDS if c[0].isalpha()}
        words.update(self.belief_names())
        words.update(self.goal_names())
        words.update(self.action_names())
        words.update(self.engine.stages())
        return sorted(words)

    # ------------------------------------------------------------ output

    def _report(self, diag: Diagnostic) -> None:
        if diag.handled and not self.trace_on:  # a failure a -g plan took over: shown with `trace on`
            return
        self.write(render(diag))

    # ------------------------------------------------------------ executing lines

    def _signed(self, sign: str, text: str, col: int) -> None:
        self._attitude(sign, text[1:], col + 1)


def _forget_modules_under(directory: Path) -> None:
    """Drop from ``sys.modules`` the modules defined in ``directory`` (not profeta_lang, not installed ones)."""
    import os

    base = str(directory) + os.sep
    ours = str(Path(__file__).resolve().parents[1]) + os.sep  # profeta_lang/
    installed = tuple(str(Path(p).resolve()) + os.sep for p in {sys.prefix, sys.base_prefix, sys.exec_prefix})
    for name, module in list(sys.modules.items()):
        f = getattr(module, "__file__", None)
        if not f:
            continue
        try:
            where = str(Path(f).resolve())
        except (OSError, ValueError):
            continue
        if where.startswith(base) and not where.startswith(ours) and not where.startswith(installed):
            del sys.modules[name]
