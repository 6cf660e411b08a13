"""Jason's internal actions and arithmetic functions that need no agent: lists, strings, types, random, order, printing, collections.

The agent (:mod:`..agent`) looks an internal action up in :data:`REGISTRY`
and calls it::

    for env2 in REGISTRY[".member"]((X, L), env, agent):   # one bindings dict per solution
        ...

``args`` are the call's terms as written (the action resolves them), ``env``
the bindings, ``ctx`` the agent, of which these actions use only
``ctx.random`` (a ``random.Random``; :class:`JavaRandom` gives Java's numbers
for a seed), and where present ``ctx.clock`` (a virtual clock: ``.date``,
``.time``), ``ctx.parse_term`` (``.term2string`` reading a term) and
``ctx.solve`` (``.min``/``.max`` over a query's answers). No solution: the
action fails; :class:`AslActionError` (with Jason's ``error`` name): wrong
arguments. An action that needs the agent's state (``.print``, ``.send``,
``.findall``...) is registered into the same :data:`REGISTRY` by the agent,
with :func:`internal`.

Arithmetic functions (``math.abs(X)``, ``.length(L)`` in an expression) are in
:data:`FUNCTIONS`, the very dict :func:`..terms.evaluate` consults, so
resolving ``math.max(A, B) + 1`` computes it. :func:`sort_key` is Jason's
standard order of terms; :func:`print_args` is what ``.print`` writes.

Modules by topic: :mod:`.lists`, :mod:`.strings`, :mod:`.types`,
:mod:`.numbers`, :mod:`.times`, :mod:`.annots`, :mod:`.functions`,
:mod:`.collections` (``.set.*``, ``.queue.*``, ``.map.*`` and their terms); the
registry in :mod:`.registry`, the order in :mod:`.order`, printing in
:mod:`.printing`, Java's generator in :mod:`.jrandom`.
"""

from __future__ import annotations

# Importing the topic modules registers their actions and functions.
from . import annots, collections, functions, lists, numbers, strings, times, types  # noqa: F401
from .jrandom import JavaRandom
from .order import compare, sort_key
from .printing import print_args
from .registry import (
    FUNCTIONS,
    REGISTRY,
    ArithFunction,
    AslActionError,
    InternalAction,
    function,
    internal,
    resolved,
    wrong,
)

__all__ = [
    "REGISTRY", "FUNCTIONS", "InternalAction", "ArithFunction", "AslActionError", "internal", "function",
    "resolved", "wrong", "sort_key", "compare", "print_args", "JavaRandom",
]
