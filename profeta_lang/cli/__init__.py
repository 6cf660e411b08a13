"""The ``profeta`` command: ``run``, ``check``, ``fmt``, ``graph``, ``compile``, ``repl`` and ``lsp``.

The top of the package: it may import every other part. :mod:`.main` builds
the command line from the verbs registered in :mod:`.commands` (which lists
the exit codes); each verb is a module of its own (:mod:`.check`,
:mod:`.run`, :mod:`.graph`, :mod:`.compile`, :mod:`.interactive`,
:mod:`.fmt`), on the shared :mod:`.load`, :mod:`.output` and
:mod:`.run_common`.
"""

from .commands import (
    EXIT_ABORT,
    EXIT_FINDINGS,
    EXIT_INTERRUPTED,
    EXIT_LIMIT,
    EXIT_LOAD,
    EXIT_OK,
    EXIT_TERMINATED,
    EXIT_USAGE,
)
from .main import main

__all__ = ["EXIT_ABORT", "EXIT_FINDINGS", "EXIT_INTERRUPTED", "EXIT_LIMIT", "EXIT_LOAD", "EXIT_OK", "EXIT_TERMINATED",
           "EXIT_USAGE", "main"]
