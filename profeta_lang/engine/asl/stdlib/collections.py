"""Jason's mutable collections held in variables: ``.set.*``, ``.queue.*``, ``.map.*`` and their terms.

Each follows its ``jason/stdlib/{set,queue,map}/<name>.java`` and the term
class behind it (those are in :mod:`.collection_terms`):

* a **set** (:class:`AslSet`, Jason's ``SetTermImpl``) is a ``TreeSet``: one
  term per place in Jason's standard order (:func:`.order.sort_key`, so ``1``
  and ``1.0`` are one), iterated in that order, printed ``{a,b}``; two sets
  are equal (``==``, ``=``) when they hold the same terms;
* a **queue** (:class:`AslQueue`, an ``ArrayDeque`` or, made with
  ``.queue.create(Q, priority)``, a ``PriorityBlockingQueue``) prints as Java
  prints a collection, ``[a, b]``; the priority one keeps Java's binary heap,
  so its printing, ``.queue.to_list`` and ties come out in Java's order;
* a **map** (:class:`AslMap`, ``MapTermImpl``) is a ``TreeMap`` keyed in the
  standard order, printed ``{k->v,...}``.

They are mutable and shared, as in Jason (their ``clone`` is ``this``): a set
put in a belief and changed afterwards is changed in the belief too; only the
``copy`` actions make another one. A queue or a map equals only itself (Java's
``ArrayDeque`` has no ``equals``; ``MapTermImpl.equals`` tests for a set and so
never holds for another map). ``.length``, ``.empty``, ``.member`` (not for a
map) and ``.type`` (``set``, ``map``, ``queue``) take them.

The Java actions check nothing: a first argument that is neither the
collection nor a variable, or too few arguments, is a Java exception there,
which fails the plan with ``error(unknown)``; an action that answers false
(``.queue.head`` of an empty queue, ``.map.get`` of a missing key, a
``create`` of a bound variable) fails it with ``error(ia_failed)``. Both are
so here (:func:`_unknown`).
"""

from __future__ import annotations

from typing import Any, Callable, Iterator

from ..terms import Partial, Var, to_text
from .collection_terms import AslMap, AslQueue, AslSet
from .order import sort_key
from .registry import AslActionError, each, internal, one, resolved

__all__ = ["AslSet", "AslQueue", "AslMap"]


# ---------------------------------------------------------------- what the actions share


def _unknown(name: str, why: str) -> AslActionError:
    """What Jason's unchecked actions end in: a Java exception, ``error(unknown)`` (the agent names the action)."""
    return AslActionError(why, "unknown")


def _args(name: str, args: tuple, env: dict, n: int) -> tuple:
    """The resolved arguments, at least ``n`` of them (Jason: an index out of bounds)."""
    a = resolved(args, env)
    if len(a) < n:
        raise _unknown(name, f"index {len(a)} out of bounds for length {len(a)}")
    return a


def _made(name: str, kind: type, a: tuple, env: dict) -> tuple:
    """``getSet``/``getMap``: the collection in the first argument, or a new one bound to it (a variable)."""
    c = a[0]
    if type(c) is kind:
        return c, env
    if type(c) is Var:
        c = kind()
        return c, one(a[0], c, env)[0]
    raise _unknown(name, f"{to_text(c)} is not a {'set' if kind is AslSet else 'map'}")


def _queue(name: str, a: tuple) -> AslQueue:
    """``getQueue``: the queue in the first argument (nothing is made here)."""
    if type(a[0]) is not AslQueue:
        raise _unknown(name, f"{to_text(a[0])} is not a queue")
    return a[0]


def _collection(name: str, t: Any) -> tuple:
    """An argument Java casts to a ``Collection``: a list (its known items) or a set."""
    if type(t) is tuple:
        return t
    if type(t) is Partial:
        return t.items
    if type(t) is AslSet:
        return t.terms()
    raise _unknown(name, f"{to_text(t)} cannot be cast to a collection")


def _create(name: str, make: Callable, doc: str) -> None:
    def action(args: tuple, env: dict, ctx: Any) -> tuple:
        a = _args(name, args, env, 1)
        return one(a[0], make(a), env) if type(a[0]) is Var else ()

    action.__doc__ = doc
    internal(name)(action)


# ---------------------------------------------------------------- sets


def _set_update(name: str, n: int, change: Callable, doc: str) -> None:
    def action(args: tuple, env: dict, ctx: Any) -> tuple:
        a = _args(name, args, env, n)
        s, env = _made(name, AslSet, a, env)
        return change(name, s, a, env)

    action.__doc__ = doc
    internal(name)(action)


def _set_add(name: str, s: AslSet, a: tuple, env: dict) -> tuple:
    s.add(a[1])
    return (env,)


def _set_add_all(name: str, s: AslSet, a: tuple, env: dict) -> tuple:
    for t in _collection(name, a[1]):
        s.add(t)
    return (env,)


def _set_remove(name: str, s: AslSet, a: tuple, env: dict) -> tuple:
    s.remove(a[1])
    return (env,)


def _set_clear(name: str, s: AslSet, a: tuple, env: dict) -> tuple:
    s.clear()
    return (env,)


def _set_intersection(name: str, s: AslSet, a: tuple, env: dict) -> tuple:
    s.keep_only({sort_key(t) for t in _collection(name, a[1])})
    return (env,)


def _set_difference(name: str, s: AslSet, a: tuple, env: dict) -> tuple:
    for t in _collection(name, a[1]):
        s.remove(t)
    return (env,)


def _set_copy(name: str, s: AslSet, a: tuple, env: dict) -> Any:
    return one(AslSet(s.terms()), a[1], env)


def _set_to_list(name: str, s: AslSet, a: tuple, env: dict) -> Any:
    return one(a[1], s.terms(), env)


def _new_set(a: tuple) -> AslSet:
    return AslSet()


_create(".set.create", _new_set, "``.set.create(S)``: S (a free variable) is a new empty set; fails when S has a value.")
_set_update(".set.add", 2, _set_add, "``.set.add(S, T)``: T is in the set S (S free: a new set bound to it).")
_set_update(".set.add_all", 2, _set_add_all, "``.set.add_all(S, L)``: the items of the list (or set) L are in S.")
_set_update(".set.remove", 2, _set_remove, "``.set.remove(S, T)``: T is no longer in the set S.")
_set_update(".set.clear", 1, _set_clear, "``.set.clear(S)``: the set S is empty.")
_set_update(".set.union", 2, _set_add_all, "``.set.union(S, L)``: S gets the items of the list (or set) L.")
_set_update(".set.intersection", 2, _set_intersection,
            "``.set.intersection(S, L)``: S keeps only the items also in the list (or set) L.")
_set_update(".set.difference", 2, _set_difference,
            "``.set.difference(S, L)``: S loses the items of the list (or set) L.")
_set_update(".set.copy", 2, _set_copy, "``.set.copy(S, C)``: C is a new set with the items of S.")
_set_update(".set.to_list", 2, _set_to_list, "``.set.to_list(S, L)``: L is the list of S's items, in order.")


# ---------------------------------------------------------------- queues


def _new_queue(a: tuple) -> AslQueue:
    # Jason compares the second argument's text with "priority": the atom, not the string
    return AslQueue(priority=len(a) == 2 and to_text(a[1]) == "priority")


_create(".queue.create", _new_queue, (
    "``.queue.create(Q)``: Q is a new first-in-first-out queue; ``.queue.create(Q, priority)``: "
    "one that hands out its least term (standard order) first. Fails when Q has a value."))


def _queue_action(name: str, n: int, doc: str) -> Callable:
    def register(fn: Callable) -> Callable:
        def action(args: tuple, env: dict, ctx: Any) -> Any:
            a = _args(name, args, env, n)
            return fn(name, _queue(name, a), a, env)

        action.__doc__ = doc
        internal(name)(action)
        return fn

    return register


@_queue_action(".queue.add", 2, "``.queue.add(Q, T)``: T is added to the queue Q.")
def _queue_add(name: str, q: AslQueue, a: tuple, env: dict) -> tuple:
    q.offer(a[1])
    return (env,)


@_queue_action(".queue.add_all", 2, "``.queue.add_all(Q, L)``: the items of the list L are added to Q, in order.")
def _queue_add_all(name: str, q: AslQueue, a: tuple, env: dict) -> tuple:
    items = a[1]
    if type(items) is Partial:
        items = items.items
    if type(items) is not tuple:  # Jason casts to a list: a set does not do
        raise _unknown(name, f"{to_text(a[1])} cannot be cast to a list")
    for t in items:
        q.offer(t)
    return (env,)


@_queue_action(".queue.head", 2, "``.queue.head(Q, T)``: T is the first of Q (not taken out); fails when Q is empty.")
def _queue_head(name: str, q: AslQueue, a: tuple, env: dict) -> Any:
    return () if not len(q) else one(a[1], q.peek(), env)


@_queue_action(".queue.remove", 2, "``.queue.remove(Q, T)``: the first of Q is taken out and unified with T; "
                                   "fails when Q is empty.")
def _queue_remove(name: str, q: AslQueue, a: tuple, env: dict) -> Any:
    return () if not len(q) else one(a[1], q.poll(), env)


@_queue_action(".queue.clear", 1, "``.queue.clear(Q)``: the queue Q is empty.")
def _queue_clear(name: str, q: AslQueue, a: tuple, env: dict) -> tuple:
    q.clear()
    return (env,)


@_queue_action(".queue.copy", 2, "``.queue.copy(Q, C)``: C is a new queue (of Q's kind) with Q's items.")
def _queue_copy(name: str, q: AslQueue, a: tuple, env: dict) -> Any:
    c = AslQueue(q.priority)
    for t in q.terms():  # offered one by one, as Java's copy does
        c.offer(t)
    return one(a[1], c, env)


@_queue_action(".queue.to_list", 2, "``.queue.to_list(Q, L)``: L is the list of Q's items as Java iterates them "
                                    "(a priority queue: its heap, not sorted).")
def _queue_to_list(name: str, q: AslQueue, a: tuple, env: dict) -> Any:
    return one(a[1], q.terms(), env)


# ---------------------------------------------------------------- maps


def _new_map(a: tuple) -> AslMap:
    return AslMap()


_create(".map.create", _new_map, "``.map.create(M)``: M (a free variable) is a new empty map; fails when M has a value.")


def _map_action(name: str, n: int, doc: str) -> Callable:
    def register(fn: Callable) -> Callable:
        def action(args: tuple, env: dict, ctx: Any) -> Any:
            a = _args(name, args, env, n)
            m, env = _made(name, AslMap, a, env)
            return fn(m, a, env)

        action.__doc__ = doc
        internal(name)(action)
        return fn

    return register


@_map_action(".map.put", 3, "``.map.put(M, K, V)``: K maps to V in M (M free: a new map bound to it).")
def _map_put(m: AslMap, a: tuple, env: dict) -> tuple:
    m.put(a[1], a[2])
    return (env,)


@_map_action(".map.get", 3, "``.map.get(M, K, V)``: V is K's value in M; fails for a missing key, "
                            "unless a default is given: ``.map.get(M, K, V, Default)``.")
def _map_get(m: AslMap, a: tuple, env: dict) -> Any:
    v = m.get(a[1])
    if v is None:
        return one(a[2], a[3], env) if len(a) == 4 else ()
    return one(a[2], v, env)


@_map_action(".map.remove", 3, "``.map.remove(M, K, V)``: K is taken out of M, V its value; fails for a missing key.")
def _map_remove(m: AslMap, a: tuple, env: dict) -> Any:
    v = m.remove(a[1])
    return () if v is None else one(a[2], v, env)


@_map_action(".map.key", 2, "``.map.key(M, K)``: K unifies with a key of M; backtracks over them, in order.")
def _map_key(m: AslMap, a: tuple, env: dict) -> Iterator[dict]:
    return each(a[1], [k for k, _ in m.pairs()], env)


@_map_action(".map.value", 2, "``.map.value(M, V)``: V unifies with a value of M; backtracks over them, "
                              "in the keys' order.")
def _map_value(m: AslMap, a: tuple, env: dict) -> Iterator[dict]:
    return each(a[1], [v for _, v in m.pairs()], env)


@_map_action(".map.clear", 1, "``.map.clear(M)``: the map M is empty.")
def _map_clear(m: AslMap, a: tuple, env: dict) -> tuple:
    m.clear()
    return (env,)


@_map_action(".map.copy", 2, "``.map.copy(M, C)``: C is a new map with M's keys and values.")
def _map_copy(m: AslMap, a: tuple, env: dict) -> Any:
    return one(m.copy(), a[1], env)
