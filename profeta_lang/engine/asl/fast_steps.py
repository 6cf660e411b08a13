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
difference. ``im.fast`` maps ``id(step)`` to ``(step, closure)``; the agent
runs the closure instead of the step's method. ``tests/test_asl_fast.py``
runs programs both ways.
"""

from __future__ import annotations

from typing import Any, Callable

from . import program as P
from .intentions import SRC_SELF
from .terms import Arith, Formula, Struct, Var

__all__ = ["body_steps"]

Run = Callable[[Any, Any, Any], Any]  # (agent, intention, intended means) -> False when the intention waits
_PLAIN = (int, float, str)


def body_steps(body: tuple) -> dict[int, tuple]:
    """``id(step) -> (step, closure)`` for the steps of ``body`` (and of its ``if``/``while``/``for``) that have one.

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
        elif t is P.If:
            for _cond, branch in s.branches:
                _collect(branch, out)
            _collect(s.otherwise, out)
        elif t is P.While or t is P.For:
            _collect(s.body, out)
        if fn is not None:
            out[id(s)] = (s, fn)


def _simple_args(lit: Any) -> bool:
    """A literal ``f(A, ...)`` without annotations whose arguments are variables, numbers or strings."""
    return (type(lit) is Struct and not lit.annots and bool(lit.args)
            and all(type(a) is Var or type(a) in _PLAIN for a in lit.args))


def _values(args: tuple, env: dict) -> tuple | None:
    """The arguments' values when each is a number or a string (a variable bound to one); else None."""
    out = []
    for a in args:
        if type(a) is Var:
            a = env.get(a)
            ta = type(a)
            if ta is not int and ta is not float and ta is not str:
                return None
        out.append(a)
    return tuple(out)


def _check(s: P.Check) -> Run | None:
    """``X = A op B`` (``+ - *``, A and B variables or numbers), X free: X takes the number, as unify would give it."""
    f = s.formula
    if type(f) is not Formula or f.op != "=" or type(f.args[0]) is not Var or type(f.args[1]) is not Arith:
        return None
    x, y = f.args
    if y.op not in ("+", "-", "*") or len(y.args) != 2:
        return None
    a, b = y.args
    if not all(type(t) is Var or type(t) in (int, float) for t in (a, b)):
        return None
    op = y.op

    def assign(agent: Any, it: Any, im: Any) -> Any:
        env = im.env
        if x not in env:
            va = env.get(a) if type(a) is Var else a
            vb = env.get(b) if type(b) is Var else b
            ta, tb = type(va), type(vb)
            if (ta is int or ta is float) and (tb is int or tb is float):  # (arith.evaluate's own sums)
                e = dict(env)
                e[x] = va + vb if op == "+" else (va - vb if op == "-" else va * vb)
                im.env = e
                return None
        return agent.run_step(it, im, s)
    return assign


def _replace(s: P.Replace) -> Run | None:
    """``-+b(A, ...)``: one belief of b's loses ``source(self)``, ``b(values)[source(self)]`` is added."""
    lit = s.literal
    if not _simple_args(lit):
        return None
    functor, args, neg, key = lit.functor, lit.args, lit.neg, lit.key

    def replace(agent: Any, it: Any, im: Any) -> Any:
        vals = _values(args, im.env)
        if vals is None:
            return agent.run_step(it, im, s)
        removed = agent.bb.remove_source_first(key, SRC_SELF)  # (what Steps._remove_own does for a Struct)
        if removed is not None:
            agent._post("-", "belief", removed, None)
        if agent.add_belief(Struct(functor, vals, (SRC_SELF,), neg), it):
            im.todo.append(s)
            return False
        return None
    return replace


def _achieve(s: P.Achieve) -> Run | None:
    """``!g(A, ...)`` (not ``!!``): the goal ``g(values)[source(self)]``, nothing to rename."""
    lit = s.literal
    if s.new or not _simple_args(lit):
        return None
    functor, args, neg = lit.functor, lit.args, lit.neg

    def achieve(agent: Any, it: Any, im: Any) -> Any:
        vals = _values(args, im.env)
        if vals is None:
            return agent.run_step(it, im, s)
        im.todo.append(s)
        agent.post_goal(Struct(functor, vals, (SRC_SELF,), neg), it)
        return False
    return achieve
