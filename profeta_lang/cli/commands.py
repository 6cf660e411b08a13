"""The registry of the ``profeta`` command's verbs, :data:`COMMANDS`, and its exit codes.

A verb plugs in by decorating its handler with :func:`command` in a module
that :mod:`.main` imports; :func:`~.main.build_parser` adds every registered
verb to the command line.

Exit codes:

==== =====================================================================
0    ``run``: the program called ``halt()`` (``halt(N)`` exits with N), or went idle with ``--until-idle``;
     ``check``/``fmt``: nothing to report; ``graph``, ``repl``: done
1    ``check``: errors found; ``fmt --check``/``--diff``: a file would change; ``run --fail-fast``: stopped at a failure
2    wrong command line
3    the program could not be loaded (syntax or semantic errors, import failures)
4    runtime abort: the engine stopped on an unexpected exception
124  ``run``: a cycle or wall-time limit was reached before ``halt()``
130  interrupted (Ctrl-C, SIGINT)
141  ``run``: its standard output closed (``profeta run prog.pfa | head``): stopped quietly, its files finished
143  terminated (SIGTERM): the program stopped and its files were finished, as on Ctrl-C
==== =====================================================================
"""

from __future__ import annotations

import argparse
from typing import Callable

__all__ = [
    "COMMANDS", "command", "Handler", "EXIT_OK", "EXIT_FINDINGS", "EXIT_USAGE", "EXIT_LOAD", "EXIT_ABORT", "EXIT_LIMIT",
    "EXIT_INTERRUPTED", "EXIT_TERMINATED",
]

EXIT_OK = 0
EXIT_FINDINGS = 1
EXIT_USAGE = 2
EXIT_LOAD = 3
EXIT_ABORT = 4
EXIT_LIMIT = 124
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143

Handler = Callable[[argparse.Namespace], int]
COMMANDS: dict[str, tuple[str, Callable[[argparse.ArgumentParser], None], Handler]] = {}


def command(name: str, help: str, configure: Callable[[argparse.ArgumentParser], None]) -> Callable:
    """Register subcommand ``name``: decorate ``handler(args) -> exit code``; ``configure`` adds its options."""

    def wrap(handler: Handler) -> Handler:
        COMMANDS[name] = (help, configure, handler)
        return handler

    return wrap
