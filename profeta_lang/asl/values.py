"""Values the ``.asl`` builder reads from tokens (numbers, strings) and the small wrappers it passes between rules.

:data:`FUNCTIONS` is Jason's table of arithmetic functions
(``jason.functions``, registered in ``FunctionRegister``): a literal of one
of these names and arities, where a value goes, is computed (an
:class:`~profeta_lang.engine.asl.terms.Arith` whose ``op`` is the name), as
``X = math.abs(Y)`` or ``.length(L) > 2``; any other literal stays a literal.
"""

from __future__ import annotations

from typing import Any

__all__ = ["FUNCTIONS", "number", "string"]

#: name -> the arities it is a function with (`.count(b)` is one, `.count(b, N)` the internal action).
FUNCTIONS: dict[str, tuple[int, ...]] = {
    "math.abs": (1,), "math.average": (1,), ".count": (1,), ".length": (1,), "math.max": (1, 2),
    "math.min": (1, 2), "math.random": (0, 1), "math.round": (1,), "math.sqrt": (1,), "math.std_dev": (1,),
    "math.sum": (1,), "math.acos": (1,), "math.asin": (1,), "math.atan": (1,), "math.ceil": (1,),
    "math.cos": (1,), "math.e": (0,), "math.floor": (1,), "math.log": (1,), "math.mean": (1,),
    "math.median": (1,), "math.pi": (0,), "math.sin": (1,), "math.tan": (1,), "system.time": (0,),
}


def number(text: str) -> int | float:
    """A number token's value: an int when written without a point or exponent, else a float."""
    if "." in text or "e" in text or "E" in text:
        return float(text)
    return int(text)


def string(text: str) -> str:
    """A string token's value, unescaped as Jason does: only ``\\n`` and ``\\"`` (``\\t`` stays two characters)."""
    return text[1:-1].replace("\\n", "\n").replace('\\"', '"')


class _Wrap:
    """A rule's result that the enclosing rule tells apart by its class."""

    __slots__ = ("value",)

    def __init__(self, value: Any):
        self.value = value


class _Args(_Wrap):
    """``(a, b)`` after a functor."""


class _Annots(_Wrap):
    """``[a, b]`` after a functor or a variable."""


class _Tail(_Wrap):
    """``| T`` in a list."""


class _Context(_Wrap):
    """``: condition`` of a plan."""


class _Body(_Wrap):
    """``<- steps`` of a plan."""


class _GoalCondition:
    """``<: condition`` (Jason's goal condition, not supported yet)."""

    __slots__ = ("value", "span")

    def __init__(self, value: Any, span: Any):
        self.value = value
        self.span = span


class _Namespace:
    """``ns::`` before a literal: the prefix its functor gets."""

    __slots__ = ("prefix",)

    def __init__(self, prefix: str):
        self.prefix = prefix
