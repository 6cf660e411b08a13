"""What every REPL session shares: executing a line, the command table and ``help``, the session commands.

:class:`BaseSession` reads a line and hands it to a ``cmd_NAME`` method, a
signed line (``+b(...)``, ``!g(...)``, ...) to :meth:`BaseSession._signed`,
and a bare ``g(...)`` to :meth:`BaseSession._call`. A bad line is a
:class:`~profeta_lang.repl.line.LineError`, shown as ``<repl>:1:col: error:
...`` with a caret; an error of any other kind is one line, never a
traceback, and the session goes on. The ``.pfa`` session
(:class:`~profeta_lang.repl.session.Session`) and the Jason one
(:class:`~profeta_lang.repl.asl.AslSession`) add their commands and their
table (:attr:`BaseSession.COMMANDS`).
"""

from __future__ import annotations

import difflib
from typing import Callable

from ..core.report import register_source, render
from .line import SOURCE, WORD, LineError

__all__ = ["BaseSession"]


class BaseSession:
    """A line reader over ``cmd_NAME`` methods; subclasses give the table, the signs and what a session holds."""

    #: command -> (argument synopsis, one-line help), in the order ``help`` lists them
    COMMANDS: dict[str, tuple[str, str]] = {}
    #: words a user of another tool types for a command that has another name here
    SYNONYMS: dict[str, str] = {}
    #: the first characters that make a line an attitude (``+b``, ``!g``, ...) rather than a command
    SIGNS = "+-!"
    #: commands whose argument may start with ``(`` (otherwise ``word(...)`` is a call of a goal)
    TAKES_PATTERNS: tuple[str, ...] = ("kb", "plans")
    #: the last line of ``help``
    VALUES_HELP = ""
    #: the hints for a goal's or a belief's name typed as a command
    GOAL_HINT = "to achieve the goal, write {name}(...)"
    BELIEF_HINT = "to assert the belief, write +{name}(...); to see it, kb {name}(...)"

    write: Callable[[str], None]
    path: str | None
    rich_tables: bool = False

    # ------------------------------------------------------------ what subclasses give

    def load(self, path: str, column: int = 1) -> bool:  # pragma: no cover - each session loads its own way
        raise NotImplementedError

    def goal_names(self) -> dict[str, set[int]]:
        return {}

    def belief_names(self) -> dict[str, set[int]]:
        return {}

    def _signed(self, sign: str, text: str, col: int) -> None:  # pragma: no cover
        raise NotImplementedError

    def _call(self, text: str, col: int) -> None:
        """``g(...)`` with no sign: a goal to achieve."""
        self._signed("!", "!" + text, col - 1)

    def settle(self, timeout: float = 5.0, *, with_sensors: bool = False) -> bool:
        """Wait for a background run to settle (see the ``.pfa`` session); nothing runs in the background here."""
        return True

    def prompt_text(self) -> str:
        """The prompt of an interactive session."""
        return "profeta> "

    # ------------------------------------------------------------ tables

    def table(self, headers: list[str], rows: list[list[str]]) -> None:
        if not rows:
            return
        if self.rich_tables:
            from rich.console import Console
            from rich.table import Table

            t = Table(*headers, show_edge=False, header_style="bold")
            for r in rows:
                t.add_row(*r)
            console = Console(force_terminal=True, width=max(80, _term_width()), highlight=False)
            with console.capture() as cap:
                console.print(t, end="")
            self.write(cap.get().rstrip("\n"))
            return
        widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(headers)]
        fmt = lambda cells: "  ".join(c.ljust(w) for c, w in zip(cells, widths)).rstrip()  # noqa: E731
        self.write(fmt(headers))
        for r in rows:
            self.write(fmt(r))

    # ------------------------------------------------------------ executing lines

    def execute(self, line: str) -> bool:
        """Run one command line; False when the session should end."""
        text = line.rstrip("\r\n")
        if not text.strip() or text.lstrip().startswith("#"):
            return True
        register_source(SOURCE, text + "\n")
        try:
            return self._dispatch(text)
        except KeyboardInterrupt:
            self.write("interrupted")
        except LineError as exc:
            self.write(render(exc.diagnostic))
        except Exception as exc:  # never a traceback, never the end of the session
            self.write(f"error: {type(exc).__name__}: {exc}")
        return True

    def _dispatch(self, text: str) -> bool:
        stripped = text.lstrip()
        col = len(text) - len(stripped) + 1
        first = stripped[0]
        if first in self.SIGNS:
            self._signed(first, stripped, col)
            return True
        m = WORD.match(stripped)
        if m is None:
            signs = ", ".join(self.SIGNS[:-1]) + " or " + self.SIGNS[-1]
            raise LineError(f"a command starts with a name, {signs}, not `{first}`", col, col + 1,
                            "`help` lists the commands")
        word = m.group(0)
        rest = stripped[m.end():]
        if rest.lstrip().startswith("(") and word not in self.TAKES_PATTERNS:
            self._call(stripped, col)
            return True
        arg = rest.strip()
        arg_col = col + m.end() + (len(rest) - len(rest.lstrip()))
        handler = getattr(self, f"cmd_{word}", None)
        if handler is None or word.startswith("_"):
            commands = [c for c in self.COMMANDS if c[0].isalpha()]
            close = ([self.SYNONYMS[word]] if word in self.SYNONYMS
                     else difflib.get_close_matches(word, commands, 1))
            hint = f"did you mean `{close[0]}`?" if close else "`help` lists the commands"
            if word in self.goal_names():
                hint = self.GOAL_HINT.format(name=word)
            elif word in self.belief_names():
                hint = self.BELIEF_HINT.format(name=word)
            raise LineError(f"unknown command `{word}`", col, col + len(word), hint)
        result = handler(arg, arg_col)
        return result is not False

    # ------------------------------------------------------------ session

    def cmd_load(self, arg: str, col: int) -> None:
        if not arg:
            raise LineError("expected a file: load FILE", col)
        self.load(arg, col)

    def cmd_reload(self, arg: str, col: int) -> None:
        self._no_arg("reload", arg, col)
        if self.path is None:
            raise LineError("nothing to reload: load FILE first", 1, 7)
        self.load(self.path)

    def cmd_help(self, arg: str, col: int) -> None:
        width = max(len(c) + len(a) + 1 for c, (a, _) in self.COMMANDS.items())
        for c, (a, text) in self.COMMANDS.items():
            self.write(f"  {(c + ' ' + a).strip():<{width}}  {text}")
        if self.VALUES_HELP:
            self.write("  " + self.VALUES_HELP)

    def cmd_quit(self, arg: str, col: int) -> bool:
        return False

    cmd_exit = cmd_quit

    def _no_arg(self, cmd: str, arg: str, col: int) -> None:
        if arg:
            raise LineError(f"`{cmd}` takes no argument", col, col + len(arg))


def _term_width() -> int:
    import shutil

    return shutil.get_terminal_size((100, 24)).columns
