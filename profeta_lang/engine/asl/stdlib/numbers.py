"""Jason's number actions: ``.random .set_random_seed .range``.

``.random`` and ``.set_random_seed`` use the agent's generator,
``ctx.random`` (a :class:`~.jrandom.JavaRandom` gives Java's very numbers
for a seed); ``math.random`` in :mod:`.functions` draws from it too.
"""

from __future__ import annotations

from typing import Any, Iterator

from ..terms import Var, to_text
from ..unify import unify
from .registry import internal, items_of, one, resolved, rng, wrong
from .types import is_list

__all__: list[str] = []


def _is_num(t: Any) -> bool:
    return type(t) is int or type(t) is float


@internal(".random", arity=(1, 3))
def random_(args: tuple, env: dict, ctx: Any) -> Any:
    """``.random(X)``: X is a number in [0, 1). ``.random(X, N)``: backtracks over N of them (0: for ever).

    ``.random(L, X)``: X is an item of the list L picked at random (fails for
    []); ``.random(L, X, N)``: N picks, backtracking (0: for ever).
    """
    a = resolved(args, env)
    r = rng(ctx)
    if is_list(a[0]):
        if type(a[1]) is not Var:
            raise wrong(".random", "second argument must be a variable.")
        if len(a) == 3 and not _is_num(a[2]):
            raise wrong(".random", "third argument must be a number.")
        items = items_of(a[0])
        if not items:
            return ()
        count = 1 if len(a) == 2 else int(a[2])
        return _draws(a[1], lambda: r.choice(items), count, env)  # (JavaRandom: items.get(nextInt(size)))
    if type(a[0]) is not Var:
        raise wrong(".random", "first argument must be a variable.")
    if len(a) == 2 and not _is_num(a[1]):
        raise wrong(".random", "second argument must be a number.")
    if len(a) == 1:
        return one(a[0], r.random(), env)
    return _draws(a[0], r.random, int(a[1]), env)


def _draws(x: Var, draw: Any, count: int, env: dict) -> Iterator[dict]:
    """``count`` solutions (0: without end), each binding ``x`` to a new draw (drawn only when asked for)."""
    n = 0
    while n < count or count == 0:
        n += 1
        e = unify(x, draw(), env)
        if e is not None:
            yield e


@internal(".set_random_seed", arity=1)
def set_random_seed(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.set_random_seed(N)``: the agent's generator starts again from seed N (``.random``, ``math.random``)."""
    (seed,) = resolved(args, env)
    if not _is_num(seed):
        raise wrong(".set_random_seed", f"the seed '{to_text(seed)}' is not a number")
    rng(ctx).seed(int(seed))
    return (env,)


@internal(".range", arity=(3, 4))
def range_(args: tuple, env: dict, ctx: Any) -> Any:
    """``.range(X, Start, End[, Step])``: Start <= X <= End; with X unbound, backtracks from Start by Step (1) to End."""
    a = resolved(args, env)
    for k, which in ((1, "second"), (2, "third"), (3, "fourth")):
        if k < len(a) and not _is_num(a[k]):
            raise wrong(".range", f"{which} parameter ('{to_text(a[k])}') must be a number!")
    start, end = int(a[1]), int(a[2])
    step = int(a[3]) if len(a) == 4 else 1
    if type(a[0]) is not Var:
        if not _is_num(a[0]):
            raise wrong(".range", f"first parameter ('{to_text(a[0])}') must be a number or a variable!")
        return (env,) if start <= int(a[0]) <= end else ()  # (Jason ignores the step here)
    return _steps(a[0], start, end, step, env)


def _steps(x: Var, start: int, end: int, step: int, env: dict) -> Iterator[dict]:
    v = start
    while (v <= end) if step > 0 else (v >= end):
        yield unify(x, v, env)
        v += step
