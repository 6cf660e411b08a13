"""Jason's unification: two terms made one, both ways, with annotations as Jason's unifier takes them.

:func:`unify` never changes the bindings it is given: it returns a new dict
(or the same one, when it bound nothing), or ``None`` when the terms do not
unify, so a search backtracks by keeping its old dict. A literal's
annotations unify as a subset (``b[source(A)]`` with ``b[x, source(bob)]``);
lists unify item by item, a :class:`~.terms.Partial`'s tail with the rest.
"""

from __future__ import annotations

from typing import Any

from . import program as P
from .terms import (
    TRUE,
    AnnotVar,
    Arith,
    Formula,
    Partial,
    PlanTerm,
    Struct,
    Var,
    _resolve_annot_var,
    annot_list,
    deref,
    resolve,
    without_annots,
)
from .text import body_text

__all__ = ["unify", "unify_annots"]


def unify(a: Any, b: Any, env: dict) -> dict | None:
    """The bindings under which ``a`` and ``b`` are one term (``a``'s annotations a subset of ``b``'s), or None."""
    a = deref(a, env)
    b = deref(b, env)
    if a is b:
        return env
    ta, tb = type(a), type(b)
    if ta is Arith:
        a = resolve(a, env)
        ta = type(a)
    if tb is Arith:
        b = resolve(b, env)
        tb = type(b)
    if ta is Var:
        if tb is Var and a.name == "_" and b.name == "_":
            return env
        return _bind(a, b, env)
    if tb is Var:
        return _bind(b, a, env)
    if ta is AnnotVar:
        return _unify_annot_var(a, b, env)
    if tb is AnnotVar:
        return _unify_annot_var(b, a, env)
    if ta is Struct:
        if tb is not Struct or a.functor != b.functor or a.neg != b.neg or len(a.args) != len(b.args):
            return None
        for x, y in zip(a.args, b.args):
            env = unify(x, y, env)
            if env is None:
                return None
        if a.annots:
            return unify_annots(a.annots, b.annots, env)
        return env
    if ta is tuple or ta is Partial:
        if tb is not tuple and tb is not Partial:
            return None
        return _unify_lists(a, b, env)
    if ta is Formula:
        if tb is not Formula or a.op != b.op or len(a.args) != len(b.args):
            return None
        for x, y in zip(a.args, b.args):
            env = unify(x, y, env)
            if env is None:
                return None
        return env
    if ta in (int, float) and tb in (int, float):
        return env if a == b else None
    if ta is PlanTerm and tb is PlanTerm:
        return _unify_plan_terms(a.value, b.value, env)
    if ta is tb and a == b:
        return env
    return None


# ---------------------------------------------------------------- plans and bodies as terms


def _unify_plan_terms(a: Any, b: Any, env: dict) -> dict | None:
    """``{@L +!g : C <- B} = {...}``: plans part by part, triggers, rules, bodies as Jason's unifier takes them."""
    ta, tb = type(a), type(b)
    if ta is P.Plan and tb is P.Plan:
        if a.label is not None:
            if b.label is None:
                return None
            env = unify(a.label, b.label, env)
            if env is None:
                return None
        env = _unify_triggers(a.trigger, b.trigger, env)
        if env is None:
            return None
        env = unify(a.context if a.context is not None else TRUE, b.context if b.context is not None else TRUE, env)
        if env is None:
            return None
        return unify_bodies(a.body, b.body, env, in_plan=True)
    if ta is P.Trigger or tb is P.Trigger:  # {+!g} as a trigger against {+!g} read as a body of one step
        x, y = P.trigger_of(a), P.trigger_of(b)
        return None if x is None or y is None else _unify_triggers(x, y, env)
    if ta is P.Rule and tb is P.Rule:
        env = unify(a.head, b.head, env)
        return None if env is None else unify(a.body, b.body, env)
    if ta is tuple and tb is tuple:
        return unify_bodies(a, b, env)
    return None


def _unify_triggers(a: P.Trigger, b: P.Trigger, env: dict) -> dict | None:
    if a.op != b.op or a.kind != b.kind:
        return None
    return unify(a.literal, b.literal, env)


def body_term(steps: tuple) -> PlanTerm:
    """Steps as a plan-body term, printed as Jason prints it."""
    return PlanTerm(tuple(steps), body_text(tuple(steps)))


def _var_step(step: Any) -> Any:
    """The variable a pattern's step is (``{ A; B }``), or None."""
    if type(step) in (P.PlanGoal, P.Action):
        t = step.term
        if type(t) is Var:
            return t
    return None


def step_term(step: Any) -> Any:
    """The term of a body step: its literal, action, or condition."""
    for name in ("literal", "term", "formula"):
        t = getattr(step, name, None)
        if t is not None:
            return t
    return None


def unify_bodies(a: tuple, b: tuple, env: dict, in_plan: bool = False) -> dict | None:
    """Two plan bodies: step by step; a variable step takes one step (``{ A; _ }``), the last one what is left.

    What a variable takes of a plan's body (``{+!g <- B}``) Jason prints without braces, as a step."""
    while True:
        if not a:
            if b and _var_step(b[0]) is not None:
                a, b = b, a  # the pattern is on the right
                continue
            return env if not b else None
        if b and _var_step(a[0]) is None and _var_step(b[0]) is not None:
            a, b = b, a
        v = _var_step(a[0])
        if v is not None:
            if len(a) == 1:
                rest = body_term(b)
                rest.bare = in_plan
                return unify(v, rest, env)
            if not b:
                return None
            head = body_term((b[0],))
            head.bare = True
            env = unify(v, head, env)
            if env is None:
                return None
            a, b = a[1:], b[1:]
            continue
        if not b or type(a[0]) is not type(b[0]):
            return None
        x, y = step_term(a[0]), step_term(b[0])
        if x is None or y is None:
            if a[0] != b[0]:
                return None
        else:
            env = unify(x, y, env)
            if env is None:
                return None
        a, b = a[1:], b[1:]


def _unify_annot_var(a: AnnotVar, b: Any, env: dict) -> dict | None:
    """``X[annots]`` with ``b``: b's annotations include them, and X is b without its annotations (Jason's unifier)."""
    value = deref(a.var, env)
    if type(value) is not Var:
        return unify(_resolve_annot_var(a, env), b, env)
    if type(b) is AnnotVar:
        b = deref(b.var, env)
        return env if b is value else _bind(value, b, env)
    if type(b) is not Struct:
        return None
    env = unify_annots(a.annots, b.annots, env)
    if env is None:
        return None
    return _bind(value, without_annots(b), env)


def _bind(v: Var, t: Any, env: dict) -> dict:
    if v.name == "_" and type(v) is Var and v not in env:
        # An anonymous variable binds too (a pattern may read it back), in a copy as any binding.
        pass
    out = dict(env)
    out[v] = t
    return out


def _unify_lists(a: Any, b: Any, env: dict) -> dict | None:
    while True:
        a = deref(a, env)
        b = deref(b, env)
        if type(a) is Var:
            return _bind(a, b, env) if a is not b else env
        if type(b) is Var:
            return _bind(b, a, env)
        ai = a if type(a) is tuple else a.items if type(a) is Partial else None
        bi = b if type(b) is tuple else b.items if type(b) is Partial else None
        if ai is None or bi is None:
            return unify(a, b, env)
        n = min(len(ai), len(bi))
        for x, y in zip(ai[:n], bi[:n]):
            env = unify(x, y, env)
            if env is None:
                return None
        if (type(a) is tuple and len(bi) > n) or (type(b) is tuple and len(ai) > n):
            return None  # a proper list ended while the other still has items
        rest_a = ai[n:] if len(ai) > n or type(a) is tuple else a.tail
        rest_b = bi[n:] if len(bi) > n or type(b) is tuple else b.tail
        if len(ai) > n and type(a) is Partial:
            rest_a = Partial(ai[n:], a.tail)
        if len(bi) > n and type(b) is Partial:
            rest_b = Partial(bi[n:], b.tail)
        if type(rest_a) is tuple and type(rest_b) is tuple:
            return env if not rest_a and not rest_b else None
        a, b = rest_a, rest_b


def unify_annots(pattern: Any, given: Any, env: dict) -> dict | None:
    """Each of ``pattern``'s annotations unified with one of ``given``'s (Jason's subset); a tail takes the rest."""
    items = annot_list(pattern)
    tail = pattern.tail if type(pattern) is Partial else None
    pool = list(annot_list(given))
    for p in items:
        for i, g in enumerate(pool):
            e = unify(p, g, env)
            if e is not None:
                env = e
                del pool[i]
                break
        else:
            return None
    if tail is not None:
        return unify(tail, tuple(pool), env)
    return env
