"""``profeta repl``: explore a running program from a prompt (docs/repl.md).

:mod:`.session` holds the :class:`Session` (its commands mixed in from
:mod:`.attitudes`, :mod:`.show` and :mod:`.running`), :mod:`.terminal` the
front ends and :func:`main`. May import: the front ends,
:mod:`profeta_lang.launch`, :mod:`profeta_lang.replay`,
:mod:`profeta_lang.views`, and the terminal libraries (prompt_toolkit, rich).
"""

from .session import Session
from .terminal import main

__all__ = ["Session", "main"]
