"""Starting and stopping a program: an engine built with the program's own options, stopped by a signal.

``profeta run``, ``profeta repl`` and the pytest plugin all start a program
through :func:`build_engine` and read its limits through :func:`run_limits`
(:mod:`.build`); :class:`~.signals.SignalStop` stops a run on Ctrl-C and
SIGTERM. May import: :mod:`profeta_lang.core`, :mod:`profeta_lang.engine` and
the front ends (:mod:`profeta_lang.python`).
"""

from .build import (
    DEFAULT_CYCLE_TIME_LIMIT,
    build_engine,
    run_limits,
    uses_virtual_time,
    watchdog_options,
)

__all__ = ["DEFAULT_CYCLE_TIME_LIMIT", "build_engine", "run_limits", "uses_virtual_time", "watchdog_options"]
