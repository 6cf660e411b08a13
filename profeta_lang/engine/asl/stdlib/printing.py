"""What ``.print`` and ``.println`` write after ``[agent] ``: Jason's ``println.argsToString``.

Each argument in turn, with no separator: a string without its quotes, a
free variable as its name followed by ``<no-value>``, anything else as Jason's
``toString`` (:func:`~..terms.to_text`): strings inside a list or a structure
keep their quotes (``["a",b]``, ``f("x")``), lists print as ``[a,b]``, an
integral number without ``.0``, annotations in brackets.
"""

from __future__ import annotations

from ..terms import Var, resolve, to_text

__all__ = ["print_args"]


def print_args(args: tuple, env: dict | None = None) -> str:
    """The text ``.print(*args)`` writes; ``args`` resolved already, or resolved here under ``env``."""
    out = []
    for t in args:
        if env is not None:
            t = resolve(t, env)
        if type(t) is str:
            out.append(t)
        elif type(t) is Var:
            out.append(to_text(t) + "<no-value>")
        else:
            out.append(to_text(t))
    return "".join(out)
