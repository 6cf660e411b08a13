"""``profeta repl``: explore a running program from a prompt (docs/repl.md).

May import: the front ends, :mod:`profeta_lang.launch`, :mod:`profeta_lang.replay`,
:mod:`profeta_lang.views`, and the terminal libraries (prompt_toolkit, rich).
"""

from .session import Session, main

__all__ = ["Session", "main"]
