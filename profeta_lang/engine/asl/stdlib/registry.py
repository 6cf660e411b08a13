"""The registry the agent looks internal actions and arithmetic functions up in, and what they share.

An internal action is ``fn(args, env, ctx) -> Iterator[dict]``: ``args`` the
call's terms as written (not yet resolved), ``env`` the bindings, ``ctx`` the
agent; it yields one new bindings dict per solution (none: the action fails).
Jason resolves every argument before an action runs
(``DefaultInternalAction.prepareArguments``); :func:`resolved` does the same
here. An action raises :class:`AslActionError` for arguments it cannot take,
at the call, never while its solutions are iterated: the backtracking ones
check first and then hand back a generator.
"""

from __future__ import annotations

from typing import Any, Callable, Iterable, Iterator

from ..terms import FUNCTIONS, ArithmeticError_, Partial, resolve, to_text, variables
from ..unify import unify
from .jrandom import JavaRandom

__all__ = [
    "AslActionError", "InternalAction", "ArithFunction", "REGISTRY", "FUNCTIONS", "internal", "function",
    "resolved", "wrong", "one", "each", "items_of", "rng",
]


class AslActionError(Exception):
    """An internal action given arguments it cannot take: Jason's ``JasonException``.

    ``error`` names the failure as Jason's ``error(...)`` annotation does:
    ``wrong_arguments`` for a wrong number or kind of arguments, else
    ``internal_action`` (Jason's default for an action's own complaint).
    """

    def __init__(self, message: str, error: str = "internal_action"):
        super().__init__(message)
        self.message = message
        self.error = error


class InternalAction:
    """A registered internal action: its name (with the dot), its function and how many arguments it takes."""

    __slots__ = ("name", "fn", "min_args", "max_args", "doc")

    def __init__(self, name: str, fn: Callable, min_args: int, max_args: int | None):
        self.name = name
        self.fn = fn
        self.min_args = min_args
        self.max_args = max_args  # None: any number from min_args up
        self.doc = fn.__doc__ or ""  # what the REPL and the editor show

    def accepts(self, n: int) -> bool:
        """True when a call with ``n`` arguments is of the right size."""
        return n >= self.min_args and (self.max_args is None or n <= self.max_args)

    def __call__(self, args: tuple, env: dict, ctx: Any) -> Iterator[dict]:
        """The solutions of ``name(*args)`` under ``env``: one bindings dict each (raises :class:`AslActionError`)."""
        if not self.accepts(len(args)):
            raise AslActionError(_arity_message(self), "wrong_arguments")
        return iter(self.fn(args, env, ctx))

    def __repr__(self) -> str:
        return f"<internal action {self.name}>"


def _arity_message(ia: InternalAction) -> str:
    """Jason's words (``JasonException.createWrongArgumentNb``) for a call with too few or too many arguments."""
    lo, hi = ia.min_args, ia.max_args
    if lo == hi:
        expected = "One argument is expected." if lo == 1 else f"{lo} arguments are expected."
    else:
        expected = f"From {lo} to {hi if hi is not None else 'any number of'} arguments are expected."
    return (f"The internal action '{ia.name.lstrip('.')}' has not received the required number of "
            f"argument(s). {expected}")


class ArithFunction:
    """A registered arithmetic function: ``fn(args, ctx) -> number`` with its name and arities.

    Jason evaluates a function only when its arguments are ground
    (``ArithFunctionTerm.capply``): called with a variable it raises
    :class:`~..terms.ArithmeticError_`, and the expression stays as it is.
    """

    __slots__ = ("name", "fn", "arities", "doc", "ground")

    def __init__(self, name: str, fn: Callable, arities: tuple, ground: bool = True):
        self.name = name
        self.fn = fn
        self.arities = arities
        self.doc = fn.__doc__ or ""  # what the REPL and the editor show
        self.ground = ground  # False: it takes a query with variables (.count(b(_)))

    def accepts(self, n: int) -> bool:
        return n in self.arities

    def __call__(self, args: tuple, ctx: Any = None) -> int | float:
        if not self.accepts(len(args)):
            raise ArithmeticError_(f"{self.name} does not take {len(args)} argument(s)")
        if self.ground and variables(args):
            raise ArithmeticError_(f"{self.name}({','.join(to_text(a) for a in args)}) is not ground")
        return self.fn(args, ctx)

    def __repr__(self) -> str:
        return f"<function {self.name}>"


#: Internal actions by name, with the dot: ``REGISTRY[".length"](args, env, ctx)``.
REGISTRY: dict[str, InternalAction] = {}


def internal(name: str, arity: int | tuple = (0, None)) -> Callable:
    """Register the decorated ``fn(args, env, ctx)`` as the internal action ``name``.

    ``arity`` is a number, or ``(min, max)`` with ``max`` None for no limit
    (``.concat``). The function itself is returned unchanged.
    """
    lo, hi = (arity, arity) if isinstance(arity, int) else arity

    def register(fn: Callable) -> Callable:
        REGISTRY[name] = InternalAction(name, fn, lo, hi)
        return fn

    return register


def function(name: str, arity: int | tuple = 1, *, ground: bool = True) -> Callable:
    """Register the decorated ``fn(args, ctx) -> number`` as the arithmetic function ``name`` (in :data:`FUNCTIONS`).

    ``arity`` is a number or a tuple of the numbers of arguments it takes.
    """
    arities = (arity,) if isinstance(arity, int) else tuple(arity)

    def register(fn: Callable) -> Callable:
        FUNCTIONS[name] = ArithFunction(name, fn, arities, ground)
        return fn

    return register


# ---------------------------------------------------------------- what the actions share


def resolved(args: tuple, env: dict) -> tuple:
    """The arguments as Jason hands them to an action: bound variables replaced, arithmetic evaluated."""
    return tuple(resolve(a, env) for a in args)


def wrong(name: str, reason: str) -> AslActionError:
    """Jason's ``createWrongArgument``: the error for an argument of the wrong kind."""
    return AslActionError(f"Wrong argument for internal action '{name.lstrip('.')}': {reason}", "wrong_arguments")


def one(a: Any, b: Any, env: dict) -> Iterable[dict]:
    """The single solution ``a = b`` (as a one-item tuple), or none: the end of most actions."""
    e = unify(a, b, env)
    return () if e is None else (e,)


def each(x: Any, candidates: Iterable, env: dict) -> Iterator[dict]:
    """Each way ``x`` unifies with one of ``candidates``, in their order: what a backtracking action yields."""
    for c in candidates:
        e = unify(x, c, env)
        if e is not None:
            yield e


def items_of(t: Any) -> tuple:
    """A (resolved) list's items: a tuple's own, a partial list's known ones (Jason iterates no tail)."""
    return t.items if type(t) is Partial else t


def rng(ctx: Any) -> Any:
    """The agent's random generator (``ctx.random``); a shared one when there is none (a function outside a step)."""
    r = getattr(ctx, "random", None)
    return _SHARED if r is None else r


_SHARED = JavaRandom()
