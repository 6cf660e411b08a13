"""The ``profeta`` command: ``run``, ``check``, ``fmt``, ``graph``, ``compile``, ``repl`` and ``lsp``.

The top of the package: it may import every other part. Exit codes are
listed in :mod:`.main`.
"""

from .main import (
    EXIT_ABORT,
    EXIT_FINDINGS,
    EXIT_INTERRUPTED,
    EXIT_LIMIT,
    EXIT_LOAD,
    EXIT_OK,
    EXIT_TERMINATED,
    EXIT_USAGE,
    main,
)

__all__ = ["EXIT_ABORT", "EXIT_FINDINGS", "EXIT_INTERRUPTED", "EXIT_LIMIT", "EXIT_LOAD", "EXIT_OK", "EXIT_TERMINATED",
           "EXIT_USAGE", "main"]
