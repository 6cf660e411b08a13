"""A system's standard output: each line starts with the name of the agent whose code wrote it.

``show_line`` in a system has always written ``[r1] `` first
(``Engine.output_prefix``); what a Python action printed did not, so the
lines of several agents could not be told apart. :func:`agent_output`
puts an :class:`AgentOutput` in ``sys.stdout`` for the length of a run: it
writes the prefix of the engine running the code that writes
(:func:`~profeta_lang.engine.running.running_engine`) at the start of every
line, for ``print()``, ``sys.stdout.write`` and the built-ins alike.
"""

from __future__ import annotations

import contextlib
import sys
import threading
from typing import Any, Iterator

from ..engine.running import running_engine

__all__ = ["AgentOutput", "agent_output"]


class AgentOutput:
    """A text stream over ``stream`` that starts each line with the running agent's ``output_prefix``.

    A line one agent left open is ended before another agent writes, so that
    each line names one agent; a line that starts with the prefix already
    (code that writes it itself) does not get it twice. What no agent writes (the command's own
    lines) goes through as it is. Safe to write from several threads.
    """

    #: read by ``show``/``show_line``, which then leave the prefix to this stream
    prefixes_agents = True

    def __init__(self, stream: Any):
        self.stream = stream
        self._lock = threading.Lock()
        self._open: str | None = None  # the prefix of the line left open, None at a line's start

    def write(self, text: str) -> int:
        """Write ``text``, the running agent's prefix first on each line it starts."""
        if not text:
            return 0
        engine = running_engine()
        prefix = getattr(engine, "output_prefix", "") if engine is not None else ""
        with self._lock:
            out = []
            if self._open is not None and self._open != prefix:
                out.append("\n")  # another agent's line was left open: it ends here
                self._open = None
            for line in text.splitlines(keepends=True):
                # A line that starts with the prefix already is code that wrote it itself, as it had to
                # before (programs/warehouse, a `stamp()` before a `show_line`): once is enough.
                if self._open is None and not line.startswith(prefix):
                    out.append(prefix)
                out.append(line)
                self._open = None if line.endswith("\n") else prefix
            self.stream.write("".join(out))
        return len(text)

    def writelines(self, lines: Any) -> None:
        """Write each of ``lines``."""
        for line in lines:
            self.write(line)

    def flush(self) -> None:
        """Flush the stream underneath."""
        self.stream.flush()

    def __getattr__(self, name: str) -> Any:
        # encoding, isatty(), fileno(), buffer...: the stream's own
        return getattr(self.stream, name)


@contextlib.contextmanager
def agent_output() -> Iterator[AgentOutput]:
    """``sys.stdout`` as an :class:`AgentOutput` meanwhile; the stream it was before, after."""
    before = sys.stdout
    wrapped = AgentOutput(before)
    sys.stdout = wrapped
    try:
        yield wrapped
    finally:
        if sys.stdout is wrapped:  # (code that put its own stream there keeps it)
            sys.stdout = before
