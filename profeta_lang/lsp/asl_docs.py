"""What the editor says about Jason's internal actions and arithmetic functions: their signatures and docs.

Read from where the agent finds them: the registry of the pure ones
(:data:`~profeta_lang.engine.asl.stdlib.REGISTRY`, with their numbers of
arguments), the tables of those that need the agent
(:data:`~profeta_lang.engine.asl.actions.STEP` and ``CONTEXT``, filled by
:mod:`~profeta_lang.engine.asl.actions`, ``goals`` and ``meta``) and the
arithmetic functions (``math.abs``, ``.length``). Each docstring opens with
the call as it is written (````.findall(T, Query, L)``: ...``), which is the
signature shown.
"""

from __future__ import annotations

import inspect
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

__all__ = ["ActionDoc", "internal_actions", "functions"]

_SIGNATURE = re.compile(r"``([^`]+)``")

# The statements Jason keeps as internal actions underneath (engine/asl/text.py prints them so).
_STATEMENTS = {
    ".if_then_else": "``.if_then_else(C, Then[, Else])``: what ``if (C) { Then } else { Else }`` is underneath.",
    ".loop": "``.loop(C, Body)``: what ``while (C) { Body }`` is underneath: Body runs while C holds.",
    ".foreach": "``.foreach(C, Body)``: what ``for (C) { Body }`` is underneath: Body runs once for each solution of C.",
}


@dataclass(frozen=True, slots=True)
class ActionDoc:
    """An internal action (or function): its name, how it is called, how many arguments, what it does."""

    name: str
    signature: str
    arity: str
    """``2``, ``1..3``, ``0..N``, or "" when the table does not say."""
    doc: str
    where: tuple[str, int] | None
    """The Python function behind it: its file and line."""
    kind: str = "internal action"


def _signature(name: str, doc: str) -> str:
    m = _SIGNATURE.match(doc.strip())
    return m.group(1) if m and m.group(1).lstrip(".").startswith(name.lstrip(".").split("(")[0]) else name


def _where(fn: Callable | None) -> tuple[str, int] | None:
    try:
        fn = inspect.unwrap(fn)  # type: ignore[arg-type]
        return inspect.getsourcefile(fn) or "", inspect.getsourcelines(fn)[1]
    except (TypeError, OSError):
        return None


def _arity(lo: int, hi: int | None) -> str:
    if lo == hi:
        return str(lo)
    return f"{lo}..{'N' if hi is None else hi}"


@lru_cache(maxsize=1)
def internal_actions() -> dict[str, ActionDoc]:
    """Every internal action an ``.asl`` agent can call, by name with its dot."""
    from ..engine.asl import goals, meta  # noqa: F401  (they register into STEP and CONTEXT)
    from ..engine.asl.actions import CONTEXT, STEP
    from ..engine.asl.stdlib import REGISTRY

    out: dict[str, ActionDoc] = {}
    for name, text in _STATEMENTS.items():
        out[name] = ActionDoc(name, _signature(name, text), "", inspect.cleandoc(text), None)
    for table in (CONTEXT, STEP):  # a name in both: the step's doc (they say the same)
        for name, fn in table.items():
            doc = inspect.getdoc(fn) or ""
            out[name] = ActionDoc(name, _signature(name, doc), "", doc, _where(fn))
    for name, ia in REGISTRY.items():
        if name in out and out[name].doc:
            continue
        doc = inspect.cleandoc(ia.doc) if ia.doc else ""
        out[name] = ActionDoc(name, _signature(name, doc), _arity(ia.min_args, ia.max_args), doc, _where(ia.fn))
    return out


@lru_cache(maxsize=1)
def functions() -> dict[str, ActionDoc]:
    """The arithmetic functions (``math.abs``, ``.length``, ``system.time``), by name."""
    from ..engine.asl.stdlib import FUNCTIONS

    out = {}
    for name, fn in FUNCTIONS.items():
        doc = inspect.cleandoc(fn.doc) if fn.doc else ""
        arity = "/".join(str(n) for n in fn.arities)
        out[name] = ActionDoc(name, _signature(name, doc) if doc.startswith("``") else doc.split(":")[0] or name,
                              arity, doc, _where(fn.fn), "arithmetic function")
    return out
