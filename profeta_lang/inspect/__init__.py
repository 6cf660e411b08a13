"""The inspector: a running (or recorded) ``.pfa`` agent, or a System of them, watched and controlled from a web page.

:class:`Inspector` (:mod:`.control`) watches an engine through its trace
(:mod:`.watch`: an engine with no inspector pays nothing), keeps the last
cycles as frames with belief deltas (:mod:`.timeline`), builds JSON-able
views on the engine's thread (:mod:`.state`), and pauses, steps, resumes,
takes the REPL's ``+b``/``-b``/``!g`` lines (:mod:`.commands`) and breaks
at a plan. :func:`inspect_recording` (:mod:`.recorded`) serves a ``--record``
file's whole run. The web server (:mod:`.server`) is the only module that
imports a web library. Jason's ``.asl`` agents are not inspected.

May import: :mod:`profeta_lang.launch`, ``replay``, ``views``, ``pfa``,
``python``, ``agents``, ``engine`` and ``core``; ``cli`` imports it.
"""

from .control import Inspector
from .recorded import inspect_recording

__all__ = ["Inspector", "inspect_recording"]
