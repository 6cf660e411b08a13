"""Agents that talk: engines on one bus (:mod:`.bus`), in one process on one clock (:mod:`.system`), over Zenoh (:mod:`.zenoh`), through a fleet's router (:mod:`.fleet`, :mod:`.router`, :mod:`.certs`).

A bridge: it carries messages (:mod:`profeta_lang.core.messages`) between
engines and hands each to its receiver as external input (R15, R23); it knows
no plan language. May import: :mod:`profeta_lang.core`, :mod:`profeta_lang.engine`,
and Zenoh (the ``zenoh`` extra) only inside :mod:`.zenoh` and :mod:`.router`
(``cryptography`` only inside :mod:`.certs`).
"""

from .bus import LocalBus
from .system import System

__all__ = ["LocalBus", "System"]
