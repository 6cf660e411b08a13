"""``profeta repl``'s front ends: a terminal (prompt_toolkit: history, completion) or piped input.

:func:`main` picks one: interactive on a terminal, line by line when piped
(each command echoed after ``> ``), which is how tests drive it.
"""

from __future__ import annotations

import re
import sys
import threading
from pathlib import Path
from typing import Any, Iterable

from .asl import AslSession, is_asl
from .base import BaseSession
from .line import LineError
from .session import Session

__all__ = ["main", "run_piped", "name_completer"]


def run_piped(session: BaseSession, lines: Iterable[str]) -> None:
    """Execute ``lines`` one by one, each echoed after ``> `` (scripts, tests)."""
    for line in lines:
        text = line.rstrip("\r\n")
        session.settle()
        session.write(f"> {text}")
        if not session.execute(text):
            break


def name_completer(session: Any) -> Any:
    """A prompt_toolkit completer of the session's commands and names (after ``+``, ``-``, ``!`` too)."""
    from prompt_toolkit.completion import Completer, Completion

    class _Names(Completer):
        def get_completions(self, document, complete_event):  # noqa: ANN001 - prompt_toolkit's API
            m = _WORD_BEFORE.search(document.text_before_cursor)
            word = m.group(0) if m else ""
            if not word:
                return
            for name in session.completions():
                if name.startswith(word) and name != word:
                    yield Completion(name, start_position=-len(word))

    return _Names()


def _interactive(session: Any) -> None:
    from prompt_toolkit import PromptSession
    from prompt_toolkit.history import FileHistory, InMemoryHistory
    from prompt_toolkit.patch_stdout import patch_stdout

    try:
        history: Any = FileHistory(str(Path.home() / ".profeta_history"))
    except Exception:
        history = InMemoryHistory()
    prompt = PromptSession(history=history, completer=name_completer(session), complete_while_typing=False)
    with patch_stdout(raw=True):
        while True:
            try:
                line = prompt.prompt(session.prompt_text())
            except KeyboardInterrupt:
                session.interrupted()
                continue
            except EOFError:
                break
            if not session.execute(line):
                break


class _Switching:
    """The session the lines go to; ``load`` of the other kind of file (.pfa, or .asl/.mas2j) makes one of that kind.

    The new session loads the file first: when that fails, the old one stays, as a failed ``load`` keeps
    the old program. The old session is closed (its environment stopped, its recording closed).
    """

    def __init__(self, session: Any, make: Any):
        self.session = session
        self._make = make
        session.switch = self._switch

    def __getattr__(self, name: str) -> Any:
        return getattr(self.session, name)

    def _switch(self, path: str, column: int) -> bool:
        new = self._make(path)
        new.write(f"{path} is {'a Jason file' if is_asl(path) else 'a .pfa program'}: "
                  f"a {'Jason' if is_asl(path) else '.pfa'} session takes over")
        if not new.load(path, column):
            new.close()
            new.write("the session goes on as it was")
            return False
        self.session.close()
        self.session = new
        new.switch = self._switch
        return True


_WORD_BEFORE = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*\Z")


def main(path: str | None = None, *, virtual: bool | None = None, record: str | None = None,
         stdin: Any = None, stdout: Any = None, seed: int | None = None) -> int:
    """``profeta repl [FILE]``: interactive on a terminal, line by line when piped.

    An ``.asl`` agent or a ``.mas2j`` project gets an :class:`~.asl.AslSession`, anything else a
    :class:`~.session.Session`.
    """
    stdin = stdin or sys.stdin
    interactive = stdin.isatty() and (stdout or sys.stdout).isatty()
    lock = threading.Lock()

    def write(text: str) -> None:
        stream = stdout or sys.stdout  # looked up each time: prompt_toolkit's patch_stdout replaces it
        with lock:
            stream.write(text + "\n")
            stream.flush()

    def make(file: str | None) -> Any:
        if is_asl(file):
            return AslSession(write, virtual=virtual, rich_tables=interactive, seed=seed)
        return Session(write, virtual=virtual, rich_tables=interactive)

    if is_asl(path) and record:
        write("profeta: --record works with .pfa programs only")
        return 2
    session: Any = _Switching(make(path), make)
    try:
        if path is not None:
            try:
                session.load(path)
            except LineError as exc:
                write(f"profeta: {exc.diagnostic.message}")
        if record:
            try:
                session.start_recording(record)
            except OSError as exc:
                write(f"profeta: cannot write the recording {record}: {exc.strerror or exc}")
                return 2
        if interactive:
            write("profeta repl: `help` lists the commands, Ctrl-D leaves")
            _interactive(session)
        else:
            run_piped(session, stdin)
    except KeyboardInterrupt:
        pass
    finally:
        session.close()
    return 0
