"""Which engine's code runs on this thread: what ``now()`` reads, and whose name a system's output carries.

A guard, a statement or an action is plain Python: it does not get the
engine it runs for. :data:`RUNNING` holds that engine for the thread
running it: :meth:`Engine.run <profeta_lang.engine.Engine.run>` and
:meth:`~profeta_lang.engine.Engine.step` set it, a
:class:`~profeta_lang.agents.system.System` sets itself, standing for the
agent whose cycle it runs (``System.stepping``), and the engine's own
threads (AsyncAction workers, AsyncSensor threads, ``start()``/``stop()``
hooks) set it for their engine.
"""

from __future__ import annotations

import threading
from typing import Any

__all__ = ["RUNNING", "running_engine", "now"]

#: ``RUNNING.engine``: the engine whose code runs on this thread (absent: none).
RUNNING = threading.local()


def running_engine() -> Any:
    """The engine whose code runs on this thread, or None."""
    engine = getattr(RUNNING, "engine", None)
    # A system stepping its agents stands for the one it steps now (System.stepping).
    return getattr(engine, "stepping", engine)


def now() -> float:
    """The time on the clock of the engine running this code (virtual seconds on a virtual clock).

    In a ``.pfa`` file it needs no import: ``"T = now()"`` in a body,
    ``(lambda: now() > 30)`` in a context. In a system, every agent reads
    the one clock they share.
    """
    engine = running_engine()
    if engine is None:
        raise RuntimeError("now() is the time of the engine running the code that calls it, "
                           "and no engine runs on this thread")
    return engine.clock.now()
