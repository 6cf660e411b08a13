"""A Jason plan's body steps made once into Python closures, for the common shapes of step.

What :mod:`.steps` does for any step, done here for one step of one plan,
decided when the plan is first taken: ``X = Y + 1`` with X free binds X to
the sum; ``-+b(X)`` and ``!g(X)`` with arguments bound to numbers or strings
build their literal without :func:`.terms.resolve`, :func:`.intentions.fresh`
and :func:`.intentions.with_source`. Anything else at run time (a variable
bound to a structure, X already bound, a non-number) goes the general way,
through the step's own method (``agent.run_step``).

The intended means keep their program steps (``im.todo``): what reads them
(failure annotations, ``.intention``, tail calls, the tracer) sees no
difference. ``im.fast`` maps ``id(step)`` to ``(step, closure, lone)``; the agent
runs the closure instead of the step's method (``lone``: what
:mod:`.lone` needs to run it inline, or None). ``tests/test_asl_fast.py``
runs programs both ways.
"""

from __future__ import annotations

import operator
from typing import Any, Callable

from . import program as P
from .intentions import SELF_ONLY, SRC_SELF, Event
from .terms import Arith, Formula, Struct, Var, interned

__all__ = ["body_steps", "simple_sum", "ACHIEVE", "INCREMENT", "REPLACE"]

#: The kinds of step after which :func:`.lone.run_lone` is worth calling (a count's), a closure's ``lone`` (the
#: third of its ``im.fast`` entry); it runs the last two inline. ``(INCREMENT, X, A, n)`` is ``X = A + n``;
#: ``(REPLACE, X, functor, neg, key, minus key, plus key)`` is ``-+b(X)``; ``(ACHIEVE, goal, key)`` is ``!g`` with
#: no arguments (the goal's literal made once, its event's key).
INCREMENT = "X = A + n"
REPLACE = "-+b(X)"
ACHIEVE = "!g"

Run = Callable[[Any, Any, Any], Any]  # (agent, intention, intended means) -> False when the intention waits
_PLAIN = (int, float, str)

#: An Event (a Struct) made as ``_new(Event)`` with each of its slots set after: Event(...) without the call of
#: its __init__, in the closures that run once a count of a loop (tests/test_asl_fast.py checks the slots).
_new = object.__new__


def body_steps(body: tuple) -> dict[int, tuple]:
    """``id(step) -> (step, closure, lone)`` for the steps of ``body`` (and of its ``if``/``while``/``for``) that have one.

    A closure whose shortcut does not apply runs the step the general way (``agent.run_step``).
    """
    out: dict[int, tuple] = {}
    _collect(body, out)
    return out


def _collect(body: tuple, out: dict) -> None:
    for s in body:
        t = type(s)
        fn = None
        if t is P.Check:
            fn = _check(s)
        elif t is P.Replace:
            fn = _replace(s)
        elif t is P.Achieve:
            fn = _achieve(s)
        elif t is P.AddBelief:
            fn = _add(s)
        elif t is P.DelBelief:
            fn = _delete(s)
        elif t is P.If:
            for _cond, branch in s.branches:
                _collect(branch, out)
            _collect(s.otherwise, out)
        elif t is P.While or t is P.For:
            _collect(s.body, out)
        if fn is not None:
            out[id(s)] = (s, fn, getattr(fn, "lone", None))


def _simple_args(lit: Any) -> bool:
    """A literal ``f(A, ...)`` without annotations whose arguments are variables, numbers, strings or ``A op B``."""
    return type(lit) is Struct and not lit.annots and all(_simple(a) or simple_sum(a) for a in lit.args)


def _simple(a: Any) -> bool:
    return type(a) is Var or type(a) in _PLAIN


def simple_sum(a: Any) -> bool:
    """``A op B`` (``+ - *``), A and B variables or numbers: what a fast ``X = A op B`` and a generated
    comparison (plan_code.py) evaluate."""
    return (type(a) is Arith and a.op in _OPS and len(a.args) == 2
            and all(type(t) is Var or type(t) in (int, float) for t in a.args))


_OPS = ("+", "-", "*")
_FUNCTIONS = {"+": operator.add, "-": operator.sub, "*": operator.mul}


def _number(t: Any, env: dict) -> Any:
    """The number ``t`` is (a variable bound to one), or None."""
    if type(t) is Var:
        t = env.get(t)
    tt = type(t)
    return t if tt is int or tt is float else None


def _apply(op: str, a: Any, b: Any) -> Any:
    """What :func:`.arith.evaluate` gives for two numbers (Python's own sum, difference, product)."""
    return a + b if op == "+" else (a - b if op == "-" else a * b)


def _values(args: tuple, env: dict) -> tuple | None:
    """The arguments' values when each is a number or a string (a variable bound to one, a sum); else None."""
    out = []
    for a in args:
        ta = type(a)
        if ta is Var:
            a = env.get(a)
            ta = type(a)
            if ta is not int and ta is not float and ta is not str:
                return None
        elif ta is Arith:
            x, y = _number(a.args[0], env), _number(a.args[1], env)
            if x is None or y is None:
                return None
            a = _apply(a.op, x, y)
        out.append(a)
    return tuple(out)


def _check(s: P.Check) -> Run | None:
    """``X = A op B`` (``+ - *``, A and B variables or numbers), X free: X takes the number, as unify would give it."""
    f = s.formula
    if type(f) is not Formula or f.op != "=" or type(f.args[0]) is not Var or type(f.args[1]) is not Arith:
        return None
    x, y = f.args
    if not simple_sum(y):
        return None
    a, b = y.args
    op = y.op
    a_var, b_var = type(a) is Var, type(b) is Var
    fn = _FUNCTIONS[op]  # (_apply's operation, chosen once)
    if op == "+" and a_var and not b_var:  # X = A + 1, the usual count: one operand to look up and check

        def increment(agent: Any, it: Any, im: Any) -> Any:
            env = im.env
            if x not in env:
                va = env.get(a)
                ta = type(va)
                if ta is int or ta is float:
                    e = dict(env)
                    e[x] = va + b  # (b a number of the plan's text: what fn(va, b) gives)
                    im.env = e
                    return None
            return agent.run_step(it, im, s)
        increment.lone = (INCREMENT, x, a, b)  # (a count's step: see INCREMENT)
        return increment

    def assign(agent: Any, it: Any, im: Any) -> Any:
        env = im.env
        if x not in env:
            va = env.get(a) if a_var else a  # (_number, inline: this runs once a step)
            vb = env.get(b) if b_var else b
            ta, tb = type(va), type(vb)
            if (ta is int or ta is float) and (tb is int or tb is float):
                e = dict(env)
                e[x] = fn(va, vb)
                im.env = e
                return None
        return agent.run_step(it, im, s)
    return assign


def _replace(s: P.Replace) -> Run | None:
    """``-+b(A, ...)``: one belief of b's loses ``source(self)``, ``b(values)[source(self)]`` is added."""
    lit = s.literal
    if not _simple_args(lit):
        return None
    functor, args, neg, key = lit.functor, lit.args, lit.neg, interned(lit.key)
    minus, plus = interned(("-", "belief") + key), interned(("+", "belief") + key)  # (the events' keys in the plans' index)
    one = len(args) == 1 and type(args[0]) is Var and args[0]

    def replace(agent: Any, it: Any, im: Any) -> Any:
        if one:  # -+b(X), X bound to a number or a string: its value without _values
            v = im.env.get(one)
            tv = type(v)
            vals = (v,) if tv is int or tv is float or tv is str else None
        else:
            vals = _values(args, im.env)
        if vals is None:
            return agent.run_step(it, im, s)
        lit = _new(Struct)  # (Struct(functor, vals, SELF_ONLY, neg) without the call, see _new)
        lit.functor = functor
        lit.args = vals
        lit.annots = SELF_ONLY
        lit.neg = neg
        lit._hash = None
        if agent.tracer is None and not agent.waiting:  # nobody but a plan sees an event: both changes at once
            bucket = agent.bb._by_key.get(key)
            if bucket is not None and len(front := bucket.front) == 1 and not bucket.back:
                for removed in front.values():  # (bb.replace_first's usual case, inline: the one belief b(...)[self])
                    break
                annots = removed.annots
                if type(annots) is tuple and len(annots) == 1 and (annots[0] is SRC_SELF or annots[0] == SRC_SELF):
                    del front[removed.args]
                    front[vals] = added = lit  # (the bucket was left empty: lit is new, first of its key)
                else:
                    removed, added = agent.bb.replace_first(key, lit, SRC_SELF)
            else:
                removed, added = agent.bb.replace_first(key, lit, SRC_SELF)
            if removed is not None:
                plans = agent._candidates.get(minus)  # (_plans, inline)
                if plans is None:
                    plans = agent.candidates("-", "belief", removed)
                if plans:
                    agent._post("-", "belief", removed, None)
            if added is None:
                return None
            lone = agent._lone  # (due, heap, system) while hot.run_cycles runs this agent alone, else None
            if (lone is not None and not agent.events and not lone[0] and not lone[1] and not (sy := lone[2])._timers
                    and not sy._stopped and not agent.mailbox and not agent._meta_events and agent._atomic is None
                    and not agent._sleep_plans and not agent.stopped):
                plans = agent._candidates.get(plus)
                if plans is None:
                    plans = agent.candidates("+", "belief", added)
                if not plans:  # no plan takes +b: taken at once, not next cycle (hot.AT_ONCE says why that is the same)
                    return None
            ev = _new(Event)  # (what add_belief's _post does then; Event.__init__ without its call, see _new)
            ev.op = "+"
            ev.kind = "belief"
            ev.literal = added
            ev.intention = it
            ev.key = plus
            agent.events.append(ev)
        else:
            removed = agent.bb.remove_source_first(key, SRC_SELF)  # (what Steps._remove_own does for a Struct)
            if removed is not None:
                agent._post("-", "belief", removed, None)
            added = agent.bb.add(lit)
            if added is None:
                return None
            agent._post("+", "belief", added, it)
        im.todo.append(s)
        return False
    if one:
        replace.lone = (REPLACE, one, functor, neg, key, minus, plus)  # (what lone.run_lone does inline)
    return replace


def _plans(agent: Any, key: tuple, lit: Struct) -> tuple:
    """The candidate plans of an event of ``key`` (``agent.candidates``, its cache read without the call)."""
    plans = agent._candidates.get(key)
    return plans if plans is not None else agent.candidates(key[0], key[1], lit)


def _achieve(s: P.Achieve) -> Run | None:
    """``!g(A, ...)`` (not ``!!``): the goal ``g(values)[source(self)]``, nothing to rename."""
    lit = s.literal
    if s.new or not _simple_args(lit):
        return None
    if not lit.args:
        goal = Struct(lit.functor, (), SELF_ONLY, lit.neg)
        gkey = interned(("+", "achieve", lit.functor, 0, lit.neg))

        def achieve0(agent: Any, it: Any, im: Any) -> Any:
            im.todo.append(s)
            if agent.waiting or agent._meta_plans:  # (one literal for every post: a Struct is never changed in place)
                agent.post_goal(goal, it)
            else:  # (what post_goal does then)
                ev = _new(Event)
                ev.op = "+"
                ev.kind = "achieve"
                ev.literal = goal
                ev.intention = it
                ev.key = gkey
                agent.events.append(ev)
            return False
        achieve0.lone = (ACHIEVE, goal, gkey)  # (what lone.run_lone does inline)
        return achieve0
    functor, args, neg = lit.functor, lit.args, lit.neg
    gkey = interned(("+", "achieve", functor, len(args), neg))

    def achieve(agent: Any, it: Any, im: Any) -> Any:
        vals = _values(args, im.env)
        if vals is None:
            return agent.run_step(it, im, s)
        im.todo.append(s)
        if agent.waiting or agent._meta_plans:
            agent.post_goal(Struct(functor, vals, SELF_ONLY, neg), it)
        else:  # (what post_goal does then)
            agent.events.append(Event("+", "achieve", Struct(functor, vals, SELF_ONLY, neg), it, gkey))
        return False
    return achieve


def _add(s: P.AddBelief) -> Run | None:
    """``+b(A, ...)``, ``++b(...)``: ``b(values)[source(self)]`` added, its event for this intention (or a new one)."""
    lit = s.literal
    if not _simple_args(lit):
        return None
    functor, args, neg = lit.functor, lit.args, lit.neg
    new_focus, at_start = s.new_focus, s.where == "start"

    def add(agent: Any, it: Any, im: Any) -> Any:
        vals = _values(args, im.env)
        if vals is None:
            return agent.run_step(it, im, s)
        if new_focus:
            agent.add_belief(Struct(functor, vals, SELF_ONLY, neg), None, at_start=True)
            return None
        if agent.add_belief(Struct(functor, vals, SELF_ONLY, neg), it, at_start=at_start):
            im.todo.append(s)
            return False
        return None
    return add


def _delete(s: P.DelBelief) -> Run | None:
    """``-b(A, ...)``, ``--b(...)`` with its arguments known: ``b(values)[source(self)]`` removed."""
    lit = s.literal
    if not _simple_args(lit):
        return None
    functor, args, neg, new_focus, key = lit.functor, lit.args, lit.neg, s.new_focus, interned(lit.key)

    def delete(agent: Any, it: Any, im: Any) -> Any:
        env = im.env
        vals = _values(args, env)
        if vals is None:
            return agent.run_step(it, im, s)
        removed = agent.bb.remove_only(key, vals, SRC_SELF)  # b(values)[source(self)], the usual belief
        if removed is not None:  # (what del_belief does then: nothing bound, the event for this intention)
            agent._post("-", "belief", removed, None if new_focus else it)
            if new_focus:
                return None
            im.todo.append(s)
            return False
        e = agent.del_belief(Struct(functor, vals, SELF_ONLY, neg), env, None if new_focus else it)
        if e is not None:
            im.env = e
            if new_focus:
                return None
            im.todo.append(s)
            return False
        return None
    return delete
