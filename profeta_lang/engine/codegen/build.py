"""Compiling plan modules: the source of each plan, its code object (cached by shape), and its ``make(C)``."""

from __future__ import annotations

import builtins
import os
import types
from typing import Any

from ...core import ir
from ...core.errors import PlanFailure
from ...core.ir import TriggerKind
from ...core.terms import match_args
from ...core.trace import TraceKind
from ..queues import Intention
from ..rules import holds, solve
from .body import write_run
from .context import write_applies
from .source import PlanSource, where

__all__ = ["GENERATED_FILE", "plan_source", "build", "cache_info", "compile_program"]


#: The file name of generated code in tracebacks: inside the package (so
#: reports skip its frames, faults.user_frame) and engine bookkeeping (so a
#: signal never raises in it, faults.interruptible).
GENERATED_FILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "<compiled plans>")


# Names every generated module reads as globals.
_GLOBALS: dict[str, Any] = {
    "__builtins__": builtins,
    "STEP": TraceKind.STEP,
    "ACHIEVE_SIGN": TriggerKind.ACHIEVE._value_,
    "ACHIEVE": TriggerKind.ACHIEVE,
    "DEL_SIGN": TriggerKind.DEL._value_,
    "BELIEF": ir.BeliefKind.BELIEF,
    "MATCH": match_args,
    "NEW": object.__new__,
    "PlanFailure": PlanFailure,
    "SOLVE": solve,  # rule queries and `|` (R26, R27)
    "HOLDS": holds,  # `not` (R26)
}

_GLOBALS["INTENTION"] = Intention

# The source of a plan's module, comments left out -> its compiled ``make``.
_CODE: dict[str, types.CodeType] = {}


_CODE_MAX = 50_000


_stats = {"hits": 0, "misses": 0}



def plan_source(plan: ir.Plan, comments: bool = True) -> PlanSource:
    """Write ``plan``'s module (see the module docstring); ``comments=False``: the code alone."""
    src = PlanSource(comments)
    w = src.lines.append
    head = (str(plan).splitlines() or [""])[0] if comments else ""
    src.comment(lambda: f"# {where(plan.span)}  {head}")
    w("def make(C):")
    unpack_at = len(src.lines)
    w("")  # the constants' unpacking, written once they are known
    bound = write_applies(src, plan)
    write_run(src, plan, bound)
    w("    return applies, run")
    names = ", ".join(f"c{i}" for i in range(len(src.consts)))
    src.lines[unpack_at] = f"    ({names},) = C" if src.consts else "    () = C"
    return src


def build(plan: ir.Plan) -> tuple[Any, Any]:
    """``(applies, run)`` for ``plan``: its module generated, compiled (or found in the cache) and made."""
    src = plan_source(plan, comments=False)
    code_text = src.code()
    code = _CODE.get(code_text)
    if code is None:
        code = _compile_module(code_text)
    else:
        _stats["hits"] += 1
    make = types.FunctionType(code, _GLOBALS, "make")
    return make(tuple(src.consts))


def _compile_module(code_text: str) -> types.CodeType:
    """Compile one plan module and keep its ``make`` in the cache."""
    _stats["misses"] += 1
    if len(_CODE) >= _CODE_MAX:
        _CODE.clear()
    module = compile(code_text, GENERATED_FILE, "exec")
    code = _CODE[code_text] = next(c for c in module.co_consts if isinstance(c, types.CodeType))
    return code


def cache_info() -> dict[str, int]:
    """How many plan modules were compiled (misses), found compiled (hits), and are held (size)."""
    return {"hits": _stats["hits"], "misses": _stats["misses"], "size": len(_CODE)}


def compile_program(program: ir.Program) -> tuple[str, str]:
    """``(source, summary)``: every plan's module, in program order, and one line on what was compiled.

    Each module is also compiled (so a plan the generator gets wrong is
    found here, not at run time) and kept in the cache.
    """
    parts = []
    shapes = set()
    for n, plan in enumerate(program.plans, 1):
        src = plan_source(plan)
        code_text = src.code()
        shapes.add(code_text)
        if code_text not in _CODE:
            _compile_module(code_text)
        parts.append(f"# ---- plan {n} of {len(program.plans)}\n" + src.text())
    plans = len(program.plans)
    summary = (f"# {plans} plan{'s' if plans != 1 else ''} compiled to Python, "
               f"{len(shapes)} distinct module{'s' if len(shapes) != 1 else ''}")
    return "\n".join(parts), summary

