"""Jason's arithmetic functions (``jason/functions``): ``math.abs(X)``, ``math.max(A, B)``, ``.length(L)``...,
and those a program defines by a rule (``register_function``, :func:`program_function`).

Each is ``fn(args, ctx) -> number`` in :data:`~..terms.FUNCTIONS`, which
:func:`~..terms.evaluate` calls while it resolves an expression: ``X =
math.sqrt(16) + 1`` binds X to 5. Jason computes doubles, with Java's
meaning where Python's differs (``math.round(2.5)`` is 3 and
``math.round(-2.5)`` is -2; ``math.sqrt(-1)`` is NaN, not an error;
``math.max`` of a list starts from the smallest positive double, so
``math.max([-1,-2])`` is ``4.9E-324``, as in Jason). An argument of the
wrong kind raises :class:`~..terms.ArithmeticError_` with Jason's message,
and the expression stays unevaluated. ``.count`` is the agent's (it queries
the belief base).
"""

from __future__ import annotations

import math
from typing import Any

from ..terms import ArithmeticError_, Struct, Var, resolve, to_text
from .lists import size_of
from .order import sort_key
from .registry import FUNCTIONS, function, items_of, rng
from .types import is_list

__all__ = ["program_function"]

_MIN_DOUBLE = 5e-324  # Java's Double.MIN_VALUE: the smallest positive double
_MAX_DOUBLE = 1.7976931348623157e308


def _number(name: str, t: Any) -> float:
    if type(t) is int or type(t) is float:
        return t
    raise ArithmeticError_(f"The argument '{to_text(t)}' is not numeric!")


def _numbers_of(name: str, t: Any) -> list:
    """A list's numbers (Jason skips the other items); anything but a list is an error."""
    if not is_list(t):
        raise ArithmeticError_(f"{name} is not implemented for type '{to_text(t)}'.")
    return [x for x in items_of(t) if type(x) is int or type(x) is float]


def _unary(name: str, fn: Any, doc: str) -> None:
    def evaluate(args: tuple, ctx: Any) -> float:
        return fn(_number(name, args[0]))

    evaluate.__doc__ = doc
    function(name, arity=1)(evaluate)


def _java_round(x: float) -> float:
    """Java's ``Math.round``: the nearest integer, halves towards positive infinity."""
    return float(math.floor(x + 0.5)) if math.isfinite(x) else x


def _finite(fn: Any) -> Any:
    """``fn`` (floor, ceil) with an infinity or NaN given back as it is, as Java's do (Python's raise)."""
    return lambda x: fn(x) if math.isfinite(x) else x


def _guarded(fn: Any) -> Any:
    """``fn`` with Java's answers where Python's ``math`` raises: NaN outside the domain, infinity at a pole."""

    def java(x: float) -> float:
        try:
            return fn(x)
        except ValueError:
            if fn is math.log and x == 0:
                return -math.inf
            return math.nan
        except OverflowError:
            return math.inf

    return java


for _name, _fn, _doc in (
    ("math.abs", abs, "math.abs(X): the absolute value of X"),
    ("math.sqrt", _guarded(math.sqrt), "math.sqrt(X): the square root of X (NaN for X < 0)"),
    ("math.round", _java_round, "math.round(X): X to the nearest integer (halves up, as Java's Math.round)"),
    ("math.floor", _finite(math.floor), "math.floor(X): the largest integer <= X"),
    ("math.ceil", _finite(math.ceil), "math.ceil(X): the smallest integer >= X"),
    ("math.log", _guarded(math.log), "math.log(X): the natural logarithm of X"),
    ("math.sin", _guarded(math.sin), "math.sin(X): the sine of X (radians)"),
    ("math.cos", _guarded(math.cos), "math.cos(X): the cosine of X (radians)"),
    ("math.tan", _guarded(math.tan), "math.tan(X): the tangent of X (radians)"),
    ("math.asin", _guarded(math.asin), "math.asin(X): the arc sine of X"),
    ("math.acos", _guarded(math.acos), "math.acos(X): the arc cosine of X"),
    ("math.atan", math.atan, "math.atan(X): the arc tangent of X"),
):
    _unary(_name, _fn, _doc)


@function("math.pi", arity=0)
def pi(args: tuple, ctx: Any) -> float:
    """math.pi: 3.141592653589793."""
    return math.pi


@function("math.e", arity=0)
def e(args: tuple, ctx: Any) -> float:
    """math.e: 2.718281828459045."""
    return math.e


@function("math.random", arity=(0, 1))
def random(args: tuple, ctx: Any) -> float:
    """math.random: a number in [0, 1); math.random(N): in [0, N). Drawn from the agent's generator."""
    r = rng(ctx).random()
    return r * args[0] if args and (type(args[0]) is int or type(args[0]) is float) else r


def _extreme(name: str, pick: Any, start: float) -> None:
    def evaluate(args: tuple, ctx: Any) -> float:
        if len(args) == 2 and type(args[0]) in (int, float) and type(args[1]) in (int, float):
            return pick(args[0], args[1])
        if is_list(args[0]):
            best = start
            for x in _numbers_of(name, args[0]):
                best = pick(best, x)
            return best
        raise ArithmeticError_(f"{name} is not implemented for type '{to_text(args[0])}'.")

    evaluate.__doc__ = f"{name}(A, B): the {pick.__name__} of two numbers; {name}(L): of the numbers in the list L."
    function(name, arity=(1, 2))(evaluate)


_extreme("math.max", max, _MIN_DOUBLE)
_extreme("math.min", min, _MAX_DOUBLE)


@function("math.sum", arity=1)
def sum_(args: tuple, ctx: Any) -> float:
    """math.sum(L): the sum of the numbers in the list L (other items left out)."""
    return float(sum(_numbers_of("math.sum", args[0])))


@function("math.average", arity=1)
def average(args: tuple, ctx: Any) -> float:
    """math.average(L): the mean of the numbers in L (NaN for none, as Jason's 0/0)."""
    xs = _numbers_of("math.average", args[0])
    return sum(xs) / len(xs) if xs else math.nan


@function("math.mean", arity=1)
def mean(args: tuple, ctx: Any) -> float:
    """math.mean(L): the mean of the numbers in L; an error for a list without numbers."""
    xs = _numbers_of("math.mean", args[0])
    if not xs:
        raise ArithmeticError_(f"math.mean could not define a median for the empty set '{to_text(args[0])}'.")
    return sum(xs) / len(xs)


@function("math.median", arity=1)
def median(args: tuple, ctx: Any) -> float:
    """math.median(L): the median of the list L of numbers (of the middle two, their mean)."""
    if not is_list(args[0]):
        raise ArithmeticError_(f"math.median is not implemented for type '{to_text(args[0])}'.")
    xs = items_of(args[0])
    if any(type(x) is not int and type(x) is not float for x in xs):
        raise ArithmeticError_(f"math.median needs '{to_text(args[0])}' made of numeric elements.")
    if not xs:
        raise ArithmeticError_(f"math.median could not define a median for the empty set '{to_text(args[0])}'.")
    xs = sorted(xs, key=sort_key)
    n = len(xs)
    return (xs[n // 2 - 1] + xs[n // 2]) / 2 if n % 2 == 0 else float(xs[n // 2])


@function("math.std_dev", arity=1)
def std_dev(args: tuple, ctx: Any) -> float:
    """math.std_dev(L): the sample standard deviation of the numbers in L."""
    xs = _numbers_of("math.std_dev", args[0])
    n = len(xs)
    if n < 2:
        return math.nan  # Java's 0/0 (n = 1) and sqrt of NaN (n = 0)
    m = sum(xs) / n
    return math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1))


@function(".length", arity=1)
def length(args: tuple, ctx: Any) -> float:
    """.length(L): the number of items of the list L, or of characters of the string L."""
    size = size_of(args[0])
    if size is None:
        raise ArithmeticError_(f"The argument '{to_text(args[0])}' is not a list or a string or a collection!")
    return size


# ---------------------------------------------------------------- functions a program defines by a rule


def program_function(name: str, arity: int) -> None:
    """Make ``name`` a function of ``arity`` arguments that each agent answers by its own rule.

    A program's ``{ register_function("search.h", 2, "h") }`` (Jason's
    ``RuleToFunction``) makes ``search.h(S, G)`` the R of the first answer
    to ``h(S, G, R)``. :data:`FUNCTIONS` is shared by every agent, so what is
    registered here only forwards to the evaluating agent's program
    (``ctx.program.functions``: name -> (arity, predicate)); a function of
    the library keeps its name.
    """
    known = FUNCTIONS.get(name)
    if known is None:
        function(name, arity)(_by_rule(name))
    elif getattr(known.fn, "by_rule", False) and arity not in known.arities:
        known.arities += (arity,)


def _by_rule(name: str) -> Any:
    def evaluate(args: tuple, ctx: Any) -> Any:
        own = getattr(getattr(ctx, "program", None), "functions", {}).get(name)
        if own is None or own[0] != len(args) or not hasattr(ctx, "solve"):
            raise ArithmeticError_(f"{name}/{len(args)} is no function of this agent")
        answer = Var("__RuleToFunctionResult")
        query = Struct(own[1], tuple(args) + (answer,))
        for env in ctx.solve(query, {}):
            value = resolve(answer, env)
            if type(value) is int or type(value) is float:
                return value
            raise ArithmeticError_(f"The result of {to_text(query)} (={to_text(value)}) is not numeric!")
        raise ArithmeticError_(f"No solution was found for rule {to_text(query)}")

    evaluate.__doc__ = f"{name}(...): the last argument of the first answer to the rule a program registered"
    evaluate.by_rule = True  # type: ignore[attr-defined]
    return evaluate
