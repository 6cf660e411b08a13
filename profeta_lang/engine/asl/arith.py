"""Jason's arithmetic: ``+ - * / div mod **`` as Java computes them on doubles, its functions, and how numbers print.

Part of :mod:`.terms` (which re-exports these names); it knows no term type,
so that the terms can use it without a circle.
"""

from __future__ import annotations

import math
from contextvars import ContextVar
from typing import Any

__all__ = ["ArithmeticError_", "evaluate", "FUNCTIONS", "FUNCTION_CONTEXT", "number_text"]


class ArithmeticError_(Exception):
    """An arithmetic expression that cannot be evaluated (an unbound variable, a non-number, a division by zero)."""


def _num(x: Any) -> int | float:
    if type(x) in (int, float):
        return x
    if type(x) is bool:
        return int(x)
    raise ArithmeticError_(f"{number_text(x) if type(x) in (int, float) else x!r} is not a number")


def _tidy(x: float) -> int | float:
    """Jason's doubles: an integral result is kept as an int, so ``4/2`` prints ``2``."""
    if type(x) is float and x.is_integer() and abs(x) < 2**53:
        return int(x)
    return x


_OPERATORS = frozenset(("+", "-", "*", "/", "div", "mod", "**"))

#: Jason's arithmetic functions by name (``math.abs``, ``math.max``, ``.length``): ``fn(args, ctx) -> number``,
#: ``args`` resolved terms, raising :class:`ArithmeticError_` on arguments it cannot take. The stdlib
#: (:mod:`.stdlib.functions`) fills it; :func:`evaluate` calls one for an ``op`` that is no operator.
FUNCTIONS: dict = {}

#: Who evaluates: the agent whose step it is (``math.random`` draws from its ``random``), set around its
#: reasoning step, or a round's schedule (an object with ``turn()``: the agent whose turn it is), set once
#: a round, not once a turn; outside a step, None. :func:`evaluate` gives a function the agent.
FUNCTION_CONTEXT: ContextVar = ContextVar("asl_function_context", default=None)


def function_agent() -> Any:
    """The agent a function evaluates for (``ctx`` of :data:`FUNCTIONS`), or None outside a step."""
    ctx = FUNCTION_CONTEXT.get()
    turn = getattr(ctx, "turn", None)
    return turn() if turn is not None else ctx


def evaluate(op: str, args: tuple) -> int | float:
    """The value of ``op`` applied to ``args`` (numbers), as Jason computes it; a function of :data:`FUNCTIONS` too."""
    if op == "neg":
        return -_num(args[0])
    if len(args) == 2 and op in _OPERATORS:
        a, b = _num(args[0]), _num(args[1])
        if op == "+":
            return a + b
        if op == "-":
            return a - b
        if op == "*":
            return a * b
        if op == "/":
            if b == 0:  # Java's doubles: Infinity, -Infinity, NaN
                return math.nan if a == 0 or a != a else math.copysign(math.inf, a) * (1 if math.copysign(1, b) > 0 else -1)
            return _tidy(a / b)
        if op == "div":
            if b == 0:
                raise ArithmeticError_("division by zero")
            return int(math.trunc(a / b)) if (type(a) is float or type(b) is float) else _int_div(a, b)
        if op == "mod":
            if b == 0:
                raise ArithmeticError_("division by zero")
            return _int_mod(int(a), int(b))
        if op == "**":
            return _tidy(float(a) ** b) if (b < 0 or type(a) is float or type(b) is float) else a ** b
    # Jason's functions compute doubles: an integral result becomes an int, as the operators' do.
    fn = FUNCTIONS.get(op)
    if fn is not None:
        return _tidy(fn(args, function_agent()))
    raise ArithmeticError_(f"unknown arithmetic operator {op}")


def _int_div(a: int, b: int) -> int:
    """Java's integer division: truncated towards zero."""
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b >= 0) else -q


def _int_mod(a: int, b: int) -> int:
    """Java's ``%``: the sign of the dividend."""
    return a - b * _int_div(a, b)


#: The largest integer a double holds exactly (2**53): up to it, Jason's numbers and Python's ints agree.
_EXACT = 2**53


def number_text(x: int | float) -> str:
    """Java's ``NumberTermImpl.toString``: integral values as longs, others as ``Double.toString``."""
    if type(x) is int:
        if -_EXACT <= x <= _EXACT:
            return str(x)
        # Jason's numbers are doubles: a larger integer (kept exact here) prints as its double would
        try:
            x = float(x)
        except OverflowError:
            return "Infinity" if x > 0 else "-Infinity"
    if x != x:
        return "NaN"
    if x in (math.inf, -math.inf):
        return "Infinity" if x > 0 else "-Infinity"
    r = round(x)
    if x == r and abs(x) < 2**63:
        return str(int(r))
    return _java_double(x)


def _java_double(x: float) -> str:
    """``Double.toString``: plain from 10^-3 up to 10^7, else ``d.dddE±n``, with the shortest digits."""
    if 1e-3 <= abs(x) < 1e7:
        return repr(x)  # (Python writes these plainly too, with at least one decimal)
    from decimal import Decimal  # (here: a number this large or small is rare, and decimal costs 0.4 MB)

    sign, digits, exp = Decimal(repr(x)).as_tuple()
    text = "".join(map(str, digits)).rstrip("0") or "0"
    power = len(digits) - 1 + exp
    return f"{'-' if sign else ''}{text[0]}.{text[1:] or '0'}E{power}"
