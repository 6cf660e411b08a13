"""A Jason agent's belief base: ground literals with annotations, by functor, arity and ``~``.

Jason keeps one belief per literal and merges annotations: adding ``b[source(a)]``
when ``b[source(self)]`` is there gives ``b[source(self),source(a)]`` and
raises an event only because something was added. Removing ``b[source(a)]``
takes that annotation away; the belief goes when no ``source`` is left.
Beliefs of one key are kept in the order they were first added (Jason adds a
belief first, ``+>b`` last; initial beliefs keep their order).
"""

from __future__ import annotations

from typing import Any, Iterator

from .terms import Struct, annot_list
from .unify import unify, unify_annots

__all__ = ["BeliefBase"]


def _args_key(lit: Struct) -> tuple:
    return lit.args


class BeliefBase:
    """Beliefs by ``(functor, arity, neg)``; within a key, by their arguments (annotations merged)."""

    __slots__ = ("_by_key", "_size")

    def __init__(self) -> None:
        self._by_key: dict[tuple, dict[tuple, Struct]] = {}
        self._size = 0

    def __len__(self) -> int:
        return self._size

    def __iter__(self) -> Iterator[Struct]:
        for bucket in list(self._by_key.values()):
            yield from list(bucket.values())

    def candidates(self, key: tuple) -> list[Struct]:
        """The beliefs of ``key``, oldest first (a copy: a plan may change the base while a query runs)."""
        bucket = self._by_key.get(key)
        return list(bucket.values()) if bucket else []

    def find(self, lit: Struct) -> Struct | None:
        """The belief with ``lit``'s functor, arguments and ``~`` (its annotations whatever they are)."""
        bucket = self._by_key.get(lit.key)
        if not bucket:
            return None
        return bucket.get(_args_key(lit))

    def add(self, lit: Struct, *, at_start: bool = True) -> Struct | None:
        """Add ``lit`` (first of its key, as Jason adds; ``at_start=False``: last); what was new (its new annotations), or None."""
        key = lit.key
        bucket = self._by_key.get(key)
        if bucket is None:
            bucket = self._by_key[key] = {}
        args = _args_key(lit)
        old = bucket.get(args)
        if old is None:
            if at_start:
                items = list(bucket.items())
                bucket.clear()
                bucket[args] = lit
                bucket.update(items)
            else:
                bucket[args] = lit
            self._size += 1
            return lit
        have = annot_list(old.annots)
        new = tuple(a for a in annot_list(lit.annots) if a not in have)
        if not new:
            return None
        bucket[args] = Struct(old.functor, old.args, have + new, old.neg)
        return Struct(lit.functor, lit.args, new, lit.neg)

    def remove(self, lit: Struct) -> Struct | None:
        """Take ``lit``'s annotations from its belief (all of it when no ``source`` is left); the removed part, or None."""
        bucket = self._by_key.get(lit.key)
        if not bucket:
            return None
        args = _args_key(lit)
        old = bucket.get(args)
        if old is None:
            return None
        gone = annot_list(lit.annots)
        if not gone:
            del bucket[args]
            self._size -= 1
            return old
        have = annot_list(old.annots)
        if not all(a in have for a in gone):
            return None
        left = tuple(a for a in have if a not in gone)
        if not any(type(a) is Struct and a.functor == "source" for a in left):
            del bucket[args]
            self._size -= 1
        else:
            bucket[args] = Struct(old.functor, old.args, left, old.neg)
        return Struct(old.functor, old.args, gone, old.neg)

    def query(self, pattern: Struct, env: dict) -> Iterator[dict]:
        """Each binding under which ``pattern`` (its annotations a subset) matches a belief, oldest first."""
        for bel in self.candidates(pattern.key):
            e = env
            ok = True
            for p, v in zip(pattern.args, bel.args):
                e = unify(p, v, e)
                if e is None:
                    ok = False
                    break
            if not ok:
                continue
            if pattern.annots:
                e = unify_annots(pattern.annots, bel.annots, e)
                if e is None:
                    continue
            yield e

    def clear(self) -> None:
        self._by_key.clear()
        self._size = 0

    def literals(self) -> list[Any]:
        """Every belief, key by key."""
        return list(self)
