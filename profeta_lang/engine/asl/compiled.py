"""A Jason plan made once into Python closures: its trigger's match, its context, the conditions of its body.

What :mod:`.unify` and :mod:`.solver` do for any term, done here for the
terms of one plan, decided when the plan is first taken and not at each
event: a trigger ``+!g(X, Y)`` (distinct variables, no annotations) binds the
event's arguments without a unification; a context is a chain of closures,
each calling the next with its bindings (continuation passing), which finds
the first solution in Jason's order (depth first, left to right, beliefs
oldest first) without a generator a step. A belief literal whose key has
rules, an internal action, ``=..``, a variable as a condition: the general
solver (:func:`.solver.solve`) takes that part, inside the chain.

Nothing here changes what a plan means: each closure gives the bindings that
the general way gives first (``tests/test_asl_fast.py`` runs programs both ways).
"""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING, Any, Callable

from . import program as P
from .fast_steps import body_steps
from .plan_code import generate, generate_choice
from .solver import _same_annots, compare, solve
from .terms import AnnotVar, Arith, Formula, Struct, Var, annot_list, resolve
from .unify import unify

if TYPE_CHECKING:
    from .agent import AslAgent

__all__ = ["CompiledPlan", "compiled", "first_solution", "find_candidates", "ENABLED"]

#: False: every plan goes the general way (:func:`compiled` returns None); the tests compare both.
ENABLED = True

Cont = Callable[[Any, dict], Any]  # (agent, bindings) -> the first solution from here, or None
_NUMBERS = (int, float)


def _found(agent: Any, env: dict) -> dict:
    return env


class CompiledPlan:
    """One plan's closures: ``match(literal)`` (bindings or None), ``context(agent, env)`` (None: no context), ``conds``, ``steps``."""

    __slots__ = ("plan", "match", "context", "atomic", "conds", "steps", "choose", "body", "__weakref__")

    def __init__(self, plan: P.Plan):
        self.plan = plan
        self.match = _matcher(plan.trigger.literal)
        self.context = _context(plan.context) if plan.context is not None else None
        self.atomic = _atomic(plan)
        self.conds: dict[int, tuple] = {}  # id(condition) -> (condition, its first solution), for the body's steps
        _body_conds(plan.body, self.conds)
        self.steps = body_steps(plan.body) or None  # id(step) -> (step, closure, lone), for the means' im.fast
        self.body = tuple(reversed(plan.body))  # (an intended means' first todo, the steps last first)
        # choose(agent, literal): match and context in one generated function (plan_code.py), or None
        self.choose = generate_choice(plan.trigger.literal, plan.context, self._choose)

    def _choose(self, agent: Any, lit: Any) -> Any:
        """What ``choose`` gives, the general way: the context's bindings, None (no solution) or False (no match)."""
        env = self.match(lit)
        if env is None:
            return False
        return env if self.context is None else self.context(agent, env)


def _context(cond: Any) -> Cont:
    """The context's one generated function (plan_code.py), or its chain of closures when it has none."""
    closures = compile_cond(cond, _found)
    return generate(cond, closures) or closures


#: The closures of the plans in use, by what they are made of: the agents that run one program (each
#: with its own copy of a plan, for its label) share them. Weak: they go with the last agent that holds them.
_SHARED: "weakref.WeakValueDictionary[tuple, CompiledPlan]" = weakref.WeakValueDictionary()


def compiled(agent: "AslAgent", plan: P.Plan) -> CompiledPlan | None:
    """The plan's closures (made at its first use, kept by the agent), or None when switched off."""
    cp = agent._compiled.get(plan)
    if cp is None:
        if not ENABLED:
            return None
        # (each agent of a program takes this way once a plan, at its first use: it is kept short)
        key = (id(plan.trigger), id(plan.context), id(plan.body), _atomic(plan))  # (cp.plan keeps those ids taken)
        cp = _SHARED.get(key)
        if cp is None or cp.plan.trigger is not plan.trigger or cp.plan.context is not plan.context \
                or cp.plan.body is not plan.body:
            cp = _SHARED[key] = CompiledPlan(plan)
        agent._compiled[plan] = cp
    return cp


def _atomic(plan: P.Plan) -> bool:
    """``plan.has_annot("atomic")``, without its generator: True when the label has the atom ``atomic``."""
    label = plan.label
    if label is None:
        return False
    annots = label.annots
    for a in (annots if type(annots) is tuple else annot_list(annots)):
        if getattr(a, "functor", None) == "atomic" and not a.args:
            return True
    return False


def first_solution(agent: "AslAgent", plan: P.Plan, cond: Any, env: dict) -> dict | None:
    """The first solution of a condition of ``plan``'s body (``X = Y + 1``, an ``if``'s, a ``while``'s), or None."""
    cp = agent._compiled.get(plan)
    if cp is not None:
        entry = cp.conds.get(id(cond))
        if entry is not None and entry[0] is cond:
            return entry[1](agent, env)
    for e in solve(agent, cond, env):
        return e
    return None


def find_candidates(agent: "AslAgent", op: str, kind: str, lit: Any) -> list[P.Plan]:
    """The plans whose trigger may unify with an event's (its key's, and those of a variable), in library order."""
    if type(lit) is not Struct:
        return list(agent._var_plans)
    found = agent._index.get((op, kind, lit.functor, len(lit.args), lit.neg), ())
    if not agent._var_plans:
        return list(found)
    var_plans = [p for p in agent._var_plans if p.trigger.op == op and p.trigger.kind == kind]
    if not var_plans:
        return list(found)
    return [p for p in agent.plans if p in found or p in var_plans]


def _body_conds(body: tuple, out: dict) -> None:
    for s in body:
        t = type(s)
        if t is P.Check:
            out[id(s.formula)] = (s.formula, compile_cond(s.formula, _found))
        elif t is P.If:
            for cond, branch in s.branches:
                out[id(cond)] = (cond, compile_cond(cond, _found))
                _body_conds(branch, out)
            _body_conds(s.otherwise, out)
        elif t is P.While:
            out[id(s.condition)] = (s.condition, compile_cond(s.condition, _found))
            _body_conds(s.body, out)
        elif t is P.For:
            _body_conds(s.body, out)


# ---------------------------------------------------------------- the trigger


def _matcher(lit: Any) -> Callable[[Any], dict | None]:
    """``match(event_literal)``: the bindings of the trigger's literal with the event's (as :func:`.unify.unify`)."""
    general = lambda ev_lit: unify(lit, ev_lit, {})  # noqa: E731
    if type(lit) is not Struct:
        return general
    args = lit.args
    if not all(type(a) is Var for a in args) or len({id(a) for a in args}) != len(args):
        return general
    functor, neg, n = lit.functor, lit.neg, len(args)
    source = _source_var(lit.annots, args)
    if lit.annots and source is None:
        return general

    def match(ev_lit: Any) -> dict | None:
        if type(ev_lit) is not Struct or ev_lit.functor != functor or ev_lit.neg != neg or len(ev_lit.args) != n:
            return general(ev_lit)
        env = {}
        for v, a in zip(args, ev_lit.args):
            ta = type(a)
            if ta is Var or ta is Arith or ta is AnnotVar:  # what unify derefs or evaluates: the general way
                return general(ev_lit)
            env[v] = a
        return env

    if source is None:
        return match

    def match_source(ev_lit: Any) -> dict | None:
        # +!g(X)[source(A)]: A takes the argument of the event's first source(...), as unify_annots' first match
        if type(ev_lit) is not Struct or ev_lit.functor != functor or ev_lit.neg != neg or len(ev_lit.args) != n \
                or type(ev_lit.annots) is not tuple:
            return general(ev_lit)
        env = {}
        for v, a in zip(args, ev_lit.args):
            ta = type(a)
            if ta is Var or ta is Arith or ta is AnnotVar:  # what unify derefs or evaluates: the general way
                return general(ev_lit)
            env[v] = a
        for g in ev_lit.annots:
            if type(g) is not Struct:  # (a variable there would unify with source(A) first)
                return general(ev_lit)
            if g.functor == "source" and len(g.args) == 1 and not g.neg:
                s = g.args[0]
                ts = type(s)
                if ts is Var or ts is Arith or ts is AnnotVar:
                    return general(ev_lit)
                env[source] = s
                return env
        return None  # no source(...) among the event's annotations: the trigger's is not a subset of them

    return match_source


def _source_var(annots: Any, args: tuple) -> Var | None:
    """The variable A of a trigger's annotations that are exactly ``[source(A)]`` (A not among ``args``), or None."""
    if type(annots) is not tuple or len(annots) != 1:
        return None
    a = annots[0]
    if type(a) is not Struct or a.functor != "source" or len(a.args) != 1 or a.neg or a.annots:
        return None
    v = a.args[0]
    if type(v) is not Var or any(v is x for x in args):
        return None
    return v


# ---------------------------------------------------------------- conditions


def compile_cond(cond: Any, k: Cont) -> Cont:
    """``f(agent, env)``: ``k`` applied to the first solution of ``cond`` for which it gives one (None: none)."""
    t = type(cond)
    if t is Struct:
        return _literal(cond, k)
    if t is Formula:
        op, a = cond.op, cond.args
        if op == "&":
            return compile_cond(a[0], compile_cond(a[1], k))
        if op == "|":
            left, right = compile_cond(a[0], k), compile_cond(a[1], k)

            def either(agent: Any, env: dict) -> Any:
                r = left(agent, env)
                return r if r is not None else right(agent, env)
            return either
        if op == "not":
            inner = compile_cond(a[0], _found)

            def negation(agent: Any, env: dict) -> Any:
                return None if inner(agent, env) is not None else k(agent, env)
            return negation
        if op == "=":
            x, y = a
            if type(x) is Var and type(y) is Arith:
                return _assign(x, y, k)

            def equals(agent: Any, env: dict) -> Any:
                e = unify(x, y, env)
                return None if e is None else k(agent, e)
            return equals
        if op in _RELATIONS:
            return _relation(op, a[0], a[1], k)
    return _general(cond, k)


def _assign(x: Var, y: Arith, k: Cont) -> Cont:
    """``X = Y + 1``: with X free, X takes the value (what :func:`.unify.unify` does then); else a unification."""
    def assign(agent: Any, env: dict) -> Any:
        if x in env:
            e = unify(x, y, env)
            return None if e is None else k(agent, e)
        value = resolve(y, env)
        if type(value) is Var and x.name == "_" and value.name == "_":
            return k(agent, env)
        e = dict(env)
        e[x] = value
        return k(agent, e)
    return assign


def _general(cond: Any, k: Cont) -> Cont:
    """The general solver's solutions of ``cond``, each tried with ``k``."""
    def general(agent: Any, env: dict) -> Any:
        for e in solve(agent, cond, env):
            r = k(agent, e)
            if r is not None:
                return r
        return None
    return general


def _literal(cond: Struct, k: Cont) -> Cont:
    f = cond.functor
    if f[0] == "." or cond.annots or (not cond.args and not cond.neg and f in ("true", "false")):
        return _general(cond, k)  # an internal action; annotations (a subset: unify_annots); true/false
    key = cond.key
    args = cond.args
    general = _general(cond, k)

    def query(agent: Any, env: dict) -> Any:
        if agent.rules.get(key):  # beliefs, then the rules' answers: the general way
            return general(agent, env)
        for bel in agent.bb.candidates(key):
            e = env
            for p, b in zip(args, bel.args):
                if type(p) is Var and p not in e:
                    tb = type(b)
                    if tb is Var or tb is Arith or tb is AnnotVar:
                        e = unify(p, b, e)
                    else:  # a free variable takes the belief's (ground) argument, in a copy of the bindings
                        if e is env:
                            e = dict(env)
                        e[p] = b
                        continue
                else:
                    e = unify(p, b, e)
                if e is None:
                    break
            else:
                r = k(agent, e)
                if r is not None:
                    return r
        return None
    return query


_RELATIONS = {"==", "\\==", "<", "<=", ">", ">="}


def _value(t: Any, env: dict) -> Any:
    """:func:`.terms.resolve`, with a variable bound to a number or an atom taken without a walk."""
    if type(t) is Var:
        v = env.get(t)
        if v is not None and type(v) in _NUMBERS:
            return v
    elif type(t) in _NUMBERS:
        return t
    return resolve(t, env)


def _relation(op: str, left: Any, right: Any, k: Cont) -> Cont:
    if op == "==" or op == "\\==":
        same = op == "=="

        def identical(agent: Any, env: dict) -> Any:
            x, y = _value(left, env), _value(right, env)
            if bool(x == y and _same_annots(x, y)) is same:
                return k(agent, env)
            return None
        return identical
    holds = {"<": lambda c: c < 0, "<=": lambda c: c <= 0, ">": lambda c: c > 0, ">=": lambda c: c >= 0}[op]

    def relation(agent: Any, env: dict) -> Any:
        x, y = _value(left, env), _value(right, env)
        if type(x) in _NUMBERS and type(y) in _NUMBERS:
            c = -1 if x < y else (1 if x > y else 0)
        else:
            c = compare(x, y)
        return k(agent, env) if holds(c) else None
    return relation
