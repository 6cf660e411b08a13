"""Logical consequence, as Jason computes it: a condition's solutions over the belief base and the rules.

A condition is a term (:mod:`.terms`): a literal (beliefs of its key, oldest
first, then each rule of its key in program order, each rule renamed apart
before use), an internal action's literal (``.member(X, L)``: its solutions),
or a :class:`~.terms.Formula`: ``&`` (depth first, left to right), ``|``
(the left's solutions, then the right's), ``not`` (negation as failure), and
the relations ``=`` (unification), ``==``/``\\==`` (the same term, not
unifying), ``<``, ``<=``, ``>``, ``>=`` (numbers, else Jason's standard
order of terms) and ``=..`` (a literal and ``[functor, args, annotations]``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Iterator

from . import program as P
from .stdlib.order import compare as _order_compare
from .terms import TRUE, Arith, Formula, PlanTerm, Struct, Var, deref, rename, resolve
from .text import body_text, trigger_text
from .unify import unify

if TYPE_CHECKING:
    from .agent import AslAgent

__all__ = ["solve", "holds_once", "compare"]


def solve(agent: "AslAgent", cond: Any, env: dict) -> Iterator[dict]:
    """Each set of bindings under which ``cond`` holds, in Jason's order."""
    cond = deref(cond, env)
    t = type(cond)
    if t is Struct:
        f = cond.functor
        if f[0] == ".":
            yield from agent.internal_solutions(cond, env)
            return
        if not cond.args and not cond.neg:
            if f == "true":
                yield env
                return
            if f == "false":
                return
        yield from agent.bb.query(cond, env)
        rules = agent.rules.get(cond.key)
        if rules:
            for rule in rules:
                fresh: dict = {}
                head = rename(rule.head, fresh)
                e = env
                for p, v in zip(cond.args, head.args):
                    e = unify(p, v, e)
                    if e is None:
                        break
                else:
                    yield from solve(agent, rename(rule.body, fresh), e)
        return
    if t is Formula:
        op = cond.op
        a = cond.args
        if op == "&":
            for e in solve(agent, a[0], env):
                yield from solve(agent, a[1], e)
            return
        if op == "|":
            yield from solve(agent, a[0], env)
            yield from solve(agent, a[1], env)
            return
        if op == "not":
            for _ in solve(agent, a[0], env):
                return
            yield env
            return
        if op == "=":
            e = unify(a[0], a[1], env)
            if e is not None:
                yield e
            return
        if op == "=..":
            e = _univ(a[0], a[1], env)
            if e is not None:
                yield e
            return
        x = resolve(a[0], env)
        y = resolve(a[1], env)
        if op == "==":
            if x == y and _same_annots(x, y):
                yield env
            return
        if op == "\\==":
            if not (x == y and _same_annots(x, y)):
                yield env
            return
        c = compare(x, y)
        if (op == "<" and c < 0) or (op == "<=" and c <= 0) or (op == ">" and c > 0) or (op == ">=" and c >= 0):
            yield env
        return
    if t is Var:  # an unbound variable as a condition: nothing to prove
        return
    if t is Arith:
        return
    if cond is True:
        yield env


def holds_once(agent: "AslAgent", cond: Any, env: dict) -> dict | None:
    """The first solution of ``cond``, or None."""
    for e in solve(agent, cond, env):
        return e
    return None


def _same_annots(x: Any, y: Any) -> bool:
    if type(x) is Struct and type(y) is Struct:
        return x == y  # Struct equality compares annotations as sets
    return True


def _univ(t: Any, parts: Any, env: dict) -> dict | None:
    """``p(a, b)[x] =.. [p, [a, b], [x]]``, either way; a plan term: ``[Label, {Trigger}, Context, {Body}]``."""
    t = resolve(t, env)
    if type(t) is PlanTerm and type(t.value) is P.Plan:
        plan = t.value
        context = plan.context if plan.context is not None else TRUE
        trig = PlanTerm(plan.trigger, trigger_text(plan.trigger))
        return unify((plan.label, trig, context, PlanTerm(plan.body, body_text(plan.body))), parts, env)
    if type(t) is Struct:
        return unify((Struct(t.functor), t.args, tuple(t.annots) if type(t.annots) is tuple else ()), parts, env)
    if type(t) is Var:
        p = resolve(parts, env)
        if type(p) is tuple and len(p) == 3 and type(p[0]) is Struct and type(p[1]) is tuple:
            annots = p[2] if type(p[2]) is tuple else ()
            return unify(t, Struct(p[0].functor, p[1], annots), env)
        return None
    return unify((t, (), ()), parts, env)


def compare(x: Any, y: Any) -> int:
    """-1, 0 or 1: numbers by value, anything else in Jason's standard order of terms."""
    if type(x) in (int, float) and type(y) in (int, float):
        return -1 if x < y else (1 if x > y else 0)
    return _order_compare(x, y)
