"""Jason's list actions (most take strings too): ``.length .member .concat .nth .sort .reverse .min .max``,
``.delete .union .intersection .difference .sublist .prefix .suffix .empty .shuffle``.

Each follows its ``jason/stdlib/<name>.java``: which arguments it checks (and
the ``wrong_arguments`` error when one is of the wrong kind), where it
backtracks (``.member``, ``.nth`` with the index unbound, ``.sublist``,
``.prefix``, ``.suffix``) and where it does not (``.concat`` only joins: it
never splits a list). A list with an unknown tail (``[a|T]``) counts as a
list of its known items, as Jason iterates it.
"""

from __future__ import annotations

from typing import Any, Callable, Iterator

from ..terms import Partial, Var, is_ground, to_text
from ..unify import unify
from .collection_terms import collection_items, collection_size
from .order import sort_key
from .registry import (
    AslActionError,
    each,
    internal,
    items_of,
    one,
    resolved,
    rng,
    wrong,
)
from .strings import java_replace_all, plain, plain_text
from .types import is_list

__all__ = ["size_of", "set_union", "set_intersection", "set_difference"]


def size_of(t: Any) -> int | None:
    """``length.getSize``: a list's number of items, a string's of characters, a set's, map's or queue's, else None."""
    if type(t) is tuple:
        return len(t)
    if type(t) is Partial:
        return len(t.items)
    if type(t) is str:
        return len(t)
    return collection_size(t)


@internal(".length", arity=2)
def length(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.length(L, N)``: N is the number of items of the list L, or of characters of the string L."""
    t, n = resolved(args, env)
    size = size_of(t)
    return () if size is None else one(n, size, env)


@internal(".member", arity=2)
def member(args: tuple, env: dict, ctx: Any) -> Iterator[dict]:
    """``.member(X, L)``: X unifies with an item of L (a list, a set or a queue); backtracks over each one it unifies with.

    In a set or a queue, a ground X is looked up, as Jason does (not unified:
    ``.member(c, S)`` does not hold for ``c[x]`` in S).
    """
    x, lst = resolved(args, env)
    if is_list(lst):
        return each(x, iter(items_of(lst)), env)
    items = collection_items(lst)
    if items is None:
        raise wrong(".member", "second argument must be a list or a set")
    if is_ground(x):
        return (env,) if lst.contains(x) else ()
    return each(x, iter(items), env)


@internal(".concat", arity=(2, None))
def concat(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.concat(A, B, ..., R)``: R is the lists joined, or, when A is no list, the texts of all joined as a string."""
    a = resolved(args, env)
    *parts, result = a
    if is_list(parts[0]):
        if type(result) is not Var and not is_list(result):
            raise AslActionError(f"Last argument of concat '{to_text(result)}'is not a list nor a variable.")
        joined = list(items_of(parts[0]))
        for i, p in enumerate(parts[1:], 1):
            if not is_list(p):
                raise wrong(".concat", f"arg[{i}] is not a list")
            joined.extend(items_of(p))
        return one(tuple(joined), result, env)
    text = "".join(plain(p) for p in parts)
    if type(result) is not str and type(result) is not Var:
        result = to_text(result)  # Jason compares with the last argument's text: .concat("a","b",ab) holds
    return one(text, result, env)


@internal(".nth", arity=3)
def nth(args: tuple, env: dict, ctx: Any) -> Any:
    """``.nth(I, L, X)``: X is item I of L (from 0; L a list or a string); with I unbound, backtracks over each I."""
    i, lst, x = resolved(args, env)
    if type(i) not in (int, float, Var):
        raise wrong(".nth", f"the first argument should be numeric or a variable -- not '{to_text(i)}'.")
    if is_list(lst):
        items = items_of(lst)
    elif type(lst) is str:
        items = tuple(lst)
    else:
        raise wrong(".nth", f"the second argument should be a list or string and not '{to_text(lst)}'.")
    if type(i) is Var:
        return _indexed(i, items, x, env)
    index = int(i)
    if not 0 <= index < len(items):
        raise AslActionError(f"nth: index {index} is out of bounds ({len(items)})")
    return one(x, items[index], env)


def _indexed(i: Var, items: tuple, x: Any, env: dict) -> Iterator[dict]:
    for index, item in enumerate(items):
        e = unify(x, item, env)
        if e is not None:
            e = unify(i, index, e)
            if e is not None:
                yield e


@internal(".sort", arity=2)
def sort(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.sort(L, S)``: S is L in Jason's standard order of terms (stable, duplicates kept)."""
    lst, out = resolved(args, env)
    if not is_list(lst):
        raise wrong(".sort", "first argument must be a list")
    return one(tuple(sorted(items_of(lst), key=sort_key)), out, env)


@internal(".reverse", arity=2)
def reverse(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.reverse(L, R)``: R is the list (or the string) L backwards."""
    t, out = resolved(args, env)
    if is_list(t):
        if type(out) is not Var and not is_list(out):
            raise wrong(".reverse", f"last argument '{to_text(out)}' must be a list or a variable.")
        if type(t) is Partial:  # Jason keeps the tail at the end: [a,b|T] becomes [b,a|T]
            return one(Partial(t.items[::-1], t.tail), out, env)
        return one(t[::-1], out, env)
    if type(out) is not Var and type(out) is not str:
        raise wrong(".reverse", f"last argument '{to_text(out)}' must be a string or a variable.")
    if type(t) is not str:
        raise wrong(".reverse", f"first argument of .reverse '{to_text(t)}' must be a string or a list")
    return one(t[::-1], out, env)


def _extreme(name: str, pick: Callable) -> Callable:
    def action(args: tuple, env: dict, ctx: Any) -> Any:
        a = resolved(args, env)
        if is_list(a[0]):
            items = items_of(a[0])
            return one(a[1], pick(items, key=sort_key), env) if items else ()
        if len(a) == 2:
            raise wrong(name, "first argument must be a list when two arguments are used")
        return _extreme_of_query(name, pick, args, env, ctx)

    action.__doc__ = (f"``{name}(L, X)``: X is the {name[1:]}imum item of the list L in the standard order "
                      f"(the first of equal ones); fails for []. ``{name}(V, Query, X)``: over Query's answers.")
    return action


def _extreme_of_query(name: str, pick: Callable, args: tuple, env: dict, ctx: Any) -> tuple:
    # The query form needs the agent's belief base: only through ctx.solve(formula, env) -> Iterator[dict].
    solve = getattr(ctx, "solve", None)
    if solve is None:
        raise AslActionError(f"{name}(Var, Query, Result) needs the agent to answer the query")
    values = [resolved((args[0],), e)[0] for e in solve(args[1], env)]
    if not values:
        return ()  # Jason unifies the result with null, which nothing equals
    return one(args[2], pick(values, key=sort_key), env)


internal(".min", arity=(2, 3))(_extreme(".min", min))
internal(".max", arity=(2, 3))(_extreme(".max", max))


# ---------------------------------------------------------------- .delete


@internal(".delete", arity=(3, 4))
def delete(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.delete(X, L, R)``: R is L without the items that unify with X (one after the other: the first fixes X's bindings).

    ``.delete(I, L, R)`` with I a number deletes item I (``.delete(I, J, L, R)``
    items I to J-1); on strings, X is a regular expression whose every match
    goes, and I, J positions.
    """
    a = resolved(args, env)
    if type(a[0]) in (int, float):
        start = int(a[0])
        end, rest = start + 1, 1
        if len(a) == 4 and type(a[1]) in (int, float):
            end, rest = int(a[1]), 2
        target = a[rest]
        if type(target) is str:
            return one(a[rest + 1], _cut_string(target, start, end), env)
        if is_list(target):
            kept = tuple(t for k, t in enumerate(items_of(target)) if k < start or k >= end)
            return one(a[rest + 1], kept, env)
    if type(a[0]) is str:
        return one(a[2], java_replace_all(plain_text(a[1]), a[0], ""), env)
    if is_list(a[1]):
        return one(a[2], _without(a[0], items_of(a[1]), env), env)
    raise AslActionError("Incorrect use of the internal action '.delete' (see documentation).")


def _cut_string(s: str, start: int, end: int) -> str:
    """Jason's ``deleteFromString``: characters ``start`` to ``end - 1`` gone; out of bounds, ``s`` as it is."""
    if not (0 <= start <= len(s) and 0 <= end <= len(s)):
        return s
    return s[:start] + s[end:]


def _without(x: Any, items: tuple, env: dict) -> tuple:
    kept = []
    for t in items:
        e = unify(x, t, env)
        if e is None:
            kept.append(t)
        else:
            env = e  # as Jason: bindings made by a deleted item hold for the next ones
    return tuple(kept)


# ---------------------------------------------------------------- sets of terms


def _distinct_sorted(terms: Iterator) -> dict:
    """Jason's ``TreeSet``: one term per place in the standard order (the first one seen), keyed by it."""
    out: dict = {}
    for t in terms:
        out.setdefault(sort_key(t), t)
    return out


def set_union(a: tuple, b: tuple) -> tuple:
    """The sorted terms in ``a`` or ``b``, each once."""
    s = _distinct_sorted(iter(b + a))
    return tuple(s[k] for k in sorted(s))


def set_intersection(a: tuple, b: tuple) -> tuple:
    """The sorted terms of ``b`` also in ``a``, each once."""
    keep = {sort_key(t) for t in a}
    s = _distinct_sorted(t for t in b if sort_key(t) in keep)
    return tuple(s[k] for k in sorted(s))


def set_difference(a: tuple, b: tuple) -> tuple:
    """The sorted terms of ``a`` not in ``b``, each once."""
    drop = {sort_key(t) for t in b}
    s = _distinct_sorted(t for t in a if sort_key(t) not in drop)
    return tuple(s[k] for k in sorted(s))


def _set_action(name: str, op: Callable, what: str) -> Callable:
    def action(args: tuple, env: dict, ctx: Any) -> tuple:
        a, b, out = resolved(args, env)
        if not is_list(a):
            raise wrong(name, f"first argument '{to_text(a)}'is not a list.")
        if not is_list(b):
            raise wrong(name, f"second argument '{to_text(b)}'is not a list.")
        if type(out) is not Var and not is_list(out):
            raise wrong(name, f"last argument '{to_text(out)}'is not a list nor a variable.")
        return one(out, op(items_of(a), items_of(b)), env)

    action.__doc__ = f"``{name}(A, B, R)``: R is the terms {what} (A, B lists), in the standard order, each once."
    return action


internal(".union", arity=3)(_set_action(".union", set_union, "in A or B"))
internal(".intersection", arity=3)(_set_action(".intersection", set_intersection, "in both A and B"))
internal(".difference", arity=3)(_set_action(".difference", set_difference, "in A and not in B"))


# ---------------------------------------------------------------- sublists


@internal(".sublist", arity=2)
def sublist(args: tuple, env: dict, ctx: Any) -> Iterator[dict]:
    """``.sublist(S, L)``: S is a run of consecutive items of L; backtracks: longest first from each start, [] last."""
    s, lst = resolved(args, env)
    if not is_list(s) and type(s) is not Var:
        raise wrong(".sublist", "first argument must be a list or a variable")
    if not is_list(lst):
        raise wrong(".sublist", "second argument must be a list")
    items = items_of(lst)
    runs = (items[i:j] for i in range(len(items)) for j in range(len(items), i, -1))
    return each(s, _then_empty(runs, ()), env)


def _then_empty(candidates: Iterator, empty: Any) -> Iterator:
    yield from candidates
    yield empty


def _prefix_args(name: str, args: tuple, env: dict) -> tuple:
    s, whole = resolved(args, env)
    if not is_list(s) and type(s) is not Var and type(s) is not str:
        raise wrong(name, "first argument must be a list, string, or a variable")
    if not is_list(whole) and type(whole) is not str:
        raise wrong(name, "second argument must be either a list or a string")
    return s, whole


@internal(".prefix", arity=2)
def prefix(args: tuple, env: dict, ctx: Any) -> Iterator[dict]:
    """``.prefix(P, L)``: P is a start of the list (or string) L; backtracks from L itself down to the empty one."""
    p, whole = _prefix_args(".prefix", args, env)
    seq = items_of(whole) if is_list(whole) else whole
    empty = () if is_list(whole) else ""
    return each(p, _then_empty((seq[:n] for n in range(len(seq), 0, -1)), empty), env)


@internal(".suffix", arity=2)
def suffix(args: tuple, env: dict, ctx: Any) -> Iterator[dict]:
    """``.suffix(S, L)``: S is an end of the list (or string) L; backtracks from L itself down to the empty one."""
    s, whole = _prefix_args(".suffix", args, env)
    if type(whole) is Partial:  # Jason stops at the unknown tail: no empty suffix
        return each(s, (whole.items[n:] for n in range(len(whole.items))), env)
    empty = () if is_list(whole) else ""
    return each(s, _then_empty((whole[n:] for n in range(len(whole))), empty), env)


# ---------------------------------------------------------------- .empty, .shuffle


@internal(".empty", arity=1)
def empty(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.empty(L)``: L is the empty list or the empty string."""
    (t,) = resolved(args, env)
    return (env,) if size_of(t) == 0 else ()


@internal(".shuffle", arity=2)
def shuffle(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.shuffle(L, S)``: S is the list L in a random order (drawn from the agent's generator)."""
    lst, out = resolved(args, env)
    if not is_list(lst):
        raise wrong(".shuffle", "first argument must be a list")
    items = list(items_of(lst))
    rng(ctx).shuffle(items)
    return one(out, tuple(items), env)
