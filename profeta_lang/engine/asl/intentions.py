"""What a Jason agent's reasoning works on: events, intended means, intentions, and how a step fails or waits.

Also the small rules of Jason's literals the agent applies: ``source(self)``
on what an agent adds itself, goals renamed apart before a plan is chosen for
them, the tail recursion Jason optimises.
"""

from __future__ import annotations

import itertools
from typing import Any, Callable, Iterator

from . import program as P
from .stdlib.annots import add_annot_sorted
from .terms import (
    ArithmeticError_,
    Struct,
    annot_list,
    rename,
    resolve,
    to_text,
    variables,
)

__all__ = ["PlanFailed", "IntentionDropped", "Suspend", "Event", "IM", "Intention", "SELF", "PERCEPT", "SRC_SELF", "SRC_PERCEPT", "SELF_ONLY",
           "with_source", "fresh", "plain", "tail_call", "step_term", "source_annot", "with_annot"]

SELF = Struct("self")
PERCEPT = Struct("percept")
SRC_SELF = Struct("source", (SELF,))
SRC_PERCEPT = Struct("source", (PERCEPT,))
#: The annotations of what an agent adds itself, one tuple for all: the hot cycle knows it by identity (hot.py).
SELF_ONLY = (SRC_SELF,)


class PlanFailed(Exception):
    """A step failed: ``error`` is Jason's error id (``ia_failed``, ``action_failed``, ...), ``msg`` its message."""

    def __init__(self, error: str, msg: str = "", span: Any = None):
        super().__init__(msg or error)
        self.error = error
        self.msg = msg
        self.span = span


class IntentionDropped(Exception):
    """Raised by a step that dropped its own intention (``.drop_intention``): nothing more of it runs, no failure."""


class Suspend(Exception):
    """Raised by an internal action run as a step: the intention waits (``.wait``, ``.send(..., askOne, ..., A)``).

    ``until``: a time on the agent's clock; ``pattern``: a trigger ``(op, kind, literal)`` to wait for;
    ``reply``: a message id whose answer resumes it. ``on_wake(env, value) -> env`` binds what the wake brings.
    """

    def __init__(self, until: float | None = None, pattern: Any = None, reply: Any = None,
                 on_wake: Callable | None = None, on_timeout: Callable | None = None, what: str = "",
                 condition: Any = None):
        super().__init__(what)
        self.condition = condition  # a condition checked each cycle (.wait(not busy, 300))
        self.ms: Any = None  # .wait(Ms)'s time, for .suspended's reason
        self.until = until
        self.pattern = pattern
        self.reply = reply
        self.on_wake = on_wake
        self.on_timeout = on_timeout
        self.what = what


class Event:
    """An event: ``op`` ``+``/``-``, ``kind`` ``belief``/``achieve``/``test``, its literal, and its intention (None: external)."""

    __slots__ = ("op", "kind", "literal", "intention", "key")

    def __init__(self, op: str, kind: str, literal: Any, intention: "Intention | None" = None, key: Any = None):
        self.op = op
        self.kind = kind
        self.literal = literal
        self.intention = intention
        self.key = key  # (op, kind, functor, arity, neg), when its poster knew it (the plans' index key), or None

    def text(self) -> str:
        return self.op + {"belief": "", "achieve": "!", "test": "?"}[self.kind] + to_text(self.literal)


class IM:
    """An intended means: a plan, its bindings, the steps left (last first), and the literal it was chosen for."""

    __slots__ = ("plan", "env", "todo", "literal", "op", "kind", "fail_base", "atomic", "reply_to", "fast")

    def __init__(self, plan: P.Plan, env: dict, literal: Any, op: str, kind: str, atomic: bool | None = None):
        self.plan = plan
        self.env = env
        self.todo = list(reversed(plan.body))
        self.literal = literal
        self.op = op
        self.kind = kind
        self.fail_base: int | None = None
        self.reply_to: Any = None  # (message, system) when this answers an askOne by a +? plan
        self.fast: dict | None = None  # id(step) -> (step, closure, lone) of the plan's compiled steps (fast_steps.py)
        self.atomic = plan.label is not None and plan.has_annot("atomic") if atomic is None else atomic

    def trigger_text(self) -> str:
        return self.op + {"belief": "", "achieve": "!", "test": "?"}[self.kind] + to_text(resolve(self.literal, self.env))


class Intention:
    """A stack of intended means (the top last) and what it waits for, if anything."""

    __slots__ = ("id", "stack", "waiting", "suspended_by_user")

    _ids = itertools.count(1)

    def __init__(self) -> None:
        self.id = next(Intention._ids)
        self.stack: list[IM] = []
        self.waiting: Suspend | None = None
        self.suspended_by_user = False

    @property
    def atomic(self) -> bool:
        return any(im.atomic for im in self.stack)



# markers for loops pushed on an IM's steps
class _WhileAgain:
    __slots__ = ("node", "backup")

    def __init__(self, node: P.While, backup: dict):
        self.node = node
        self.backup = backup


class _ForNext:
    __slots__ = ("node", "solutions", "backup")

    def __init__(self, node: P.For, solutions: Iterator[dict], backup: dict):
        self.node = node
        self.solutions = solutions
        self.backup = backup


def tail_call(stack: list, lit: Any) -> None:
    """Jason's tail recursion optimisation: ``+!g <- ...; !g.`` replaces its own intended means instead of growing the stack.

    The means on top ends with the ``!g`` that posted this event, of the same
    name and arity: it is popped, so a loop written as recursion runs in
    constant space. (Its bindings are not passed on: a goal's caller gets
    them from the last means of the chain.)
    """
    top = stack[-1]
    if top.op != "+" or top.kind != "achieve" or len(top.todo) != 1 or top.fail_base is not None:
        return
    step = top.todo[0]
    if type(step) is not P.Achieve or step.new:
        return
    tl = top.literal
    if type(tl) is not Struct or type(lit) is not Struct or tl.functor != lit.functor or len(tl.args) != len(lit.args):
        return
    stack.pop()


def plain(t: Any) -> Any:
    """A goal's literal without annotations: a goal's bindings pass back through its arguments."""
    if type(t) is Struct and t.annots:
        return Struct(t.functor, t.args, (), t.neg)
    return t


def with_source(lit: Any, src: Struct, *, replace: bool = False) -> Any:
    """``lit`` with ``src`` among its annotations, unless it names a source already."""
    if type(lit) is not Struct:
        return lit
    if type(lit.annots) is tuple and not lit.annots:  # (what with_annot gives then, without its sort)
        return Struct(lit.functor, lit.args, (src,), lit.neg)
    if not replace and source_annot(lit) is not None:
        return lit
    return with_annot(lit, src)


def fresh(t: Any) -> Any:
    """``t`` with its free variables renamed apart, so that a plan chosen for it does not share them."""
    if not variables(t):
        return t
    return rename(t, {})


def step_term(s: Any, env: dict) -> Any:
    """The step as a term, for ``code(...)``."""
    lit = getattr(s, "literal", None) or getattr(s, "term", None) or getattr(s, "formula", None)
    if lit is None:
        return None
    try:
        return resolve(lit, env)
    except (ArithmeticError_, RecursionError):  # the step failed evaluating it: shown as written
        return lit


def source_annot(t: Any) -> Any:
    """The first ``source(S)`` annotation's S, or None."""
    for a in annot_list(getattr(t, "annots", ())):
        if type(a) is Struct and a.functor == "source" and len(a.args) == 1:
            return a.args[0]
    return None


def with_annot(t: Struct, annot: Any) -> Struct:
    """``t`` with ``annot`` added in Jason's order of annotations, unless it has it already."""
    return add_annot_sorted(t, annot)


def hard_deadline(lit: Any) -> Any:
    """The ``hard_deadline(Ms)`` annotation of a goal, or None."""
    if type(lit) is not Struct:
        return None
    for a in annot_list(lit.annots):
        if type(a) is Struct and a.functor == "hard_deadline" and len(a.args) == 1 and type(a.args[0]) in (int, float):
            return a.args[0]
    return None


def add_source(lit: Any, src: Struct) -> Any:
    """``lit`` with the annotation ``src`` at the end, unless it has it (a message's literal: Jason adds no sort)."""
    if type(lit) is not Struct:
        return lit
    annots = lit.annots if type(lit.annots) is tuple else ()
    if src in annots:
        return lit
    return Struct(lit.functor, lit.args, annots + (src,), lit.neg)
