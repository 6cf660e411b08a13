"""A Jason agent's belief base: ground literals with annotations, by functor, arity and ``~``.

Jason keeps one belief per literal and merges annotations: adding ``b[source(a)]``
when ``b[source(self)]`` is there gives ``b[source(self),source(a)]`` and
raises an event only because something was added. Removing ``b[source(a)]``
takes that annotation away; the belief goes when no ``source`` is left.
Beliefs of one key are kept in the order they were first added (Jason adds a
belief first, ``+>b`` last; initial beliefs keep their order).
"""

from __future__ import annotations

from typing import Iterator

from .terms import Struct, annot_list, interned
from .unify import unify, unify_annots

__all__ = ["BeliefBase"]


def _args_key(lit: Struct) -> tuple:
    return lit.args


class _Bucket:
    """The beliefs of one key in Jason's order: those added first (newest first), then those added last.

    Two dicts keyed by arguments, so that adding at either end, finding and
    removing are all one lookup.
    """

    __slots__ = ("front", "back")

    def __init__(self) -> None:
        self.front: dict[tuple, Struct] = {}  # iterated newest first
        self.back: dict[tuple, Struct] = {}

    def __len__(self) -> int:
        return len(self.front) + len(self.back)

    def values(self) -> list[Struct]:
        return [*reversed(self.front.values()), *self.back.values()]

    def get(self, args: tuple) -> Struct | None:
        lit = self.front.get(args)
        return lit if lit is not None else self.back.get(args)

    def replace(self, args: tuple, lit: Struct) -> None:
        """A belief already here with other annotations: kept at its place."""
        (self.front if args in self.front else self.back)[args] = lit

    def delete(self, args: tuple) -> None:
        if args in self.front:
            del self.front[args]
        else:
            del self.back[args]


class BeliefBase:
    """Beliefs by ``(functor, arity, neg)``; within a key, by their arguments (annotations merged)."""

    __slots__ = ("_by_key", "_size")

    def __init__(self) -> None:
        self._by_key: dict[tuple, _Bucket] = {}
        self._size = 0

    def __len__(self) -> int:
        return self._size

    def __iter__(self) -> Iterator[Struct]:
        for bucket in list(self._by_key.values()):
            yield from bucket.values()

    def candidates(self, key: tuple) -> list[Struct]:
        """The beliefs of ``key`` in Jason's order (a copy: a plan may change the base while a query runs)."""
        bucket = self._by_key.get(key)
        if bucket is None:
            return []
        front, back = bucket.front, bucket.back
        if not front:
            return list(back.values())
        return [*reversed(front.values()), *back.values()] if back else list(reversed(front.values()))

    def find(self, lit: Struct) -> Struct | None:
        """The belief with ``lit``'s functor, arguments and ``~`` (its annotations whatever they are)."""
        bucket = self._by_key.get(lit.key)
        if bucket is None:  # (an empty bucket has nothing to give either)
            return None
        return bucket.get(_args_key(lit))

    def add(self, lit: Struct, *, at_start: bool = True) -> Struct | None:
        """Add ``lit`` (first of its key, as Jason adds; ``at_start=False``: last); what was new (its new annotations), or None."""
        key = lit.key
        bucket = self._by_key.get(key)
        if bucket is None:
            bucket = self._by_key[interned(key)] = _Bucket()  # (the key the plans' code holds: terms.interned)
        args = lit.args
        old = bucket.front.get(args)  # (bucket.get, inline)
        if old is None:
            old = bucket.back.get(args)
        if old is None:
            (bucket.front if at_start else bucket.back)[args] = lit
            self._size += 1
            return lit
        have = annot_list(old.annots)
        new = tuple(a for a in annot_list(lit.annots) if a not in have)
        if not new:
            return None
        bucket.replace(args, Struct(old.functor, old.args, have + new, old.neg))
        return Struct(lit.functor, lit.args, new, lit.neg)

    def remove(self, lit: Struct) -> Struct | None:
        """Take ``lit``'s annotations from its belief (all of it when no ``source`` is left); the removed part, or None."""
        bucket = self._by_key.get(lit.key)
        if bucket is None:  # (an empty bucket has nothing to give either)
            return None
        args = _args_key(lit)
        old = bucket.get(args)
        if old is None:
            return None
        gone = annot_list(lit.annots)
        if not gone:
            bucket.delete(args)
            self._size -= 1
            return old
        have = annot_list(old.annots)
        if not all(a in have for a in gone):
            return None
        left = tuple(a for a in have if a not in gone)
        if not any(type(a) is Struct and a.functor == "source" for a in left):
            bucket.delete(args)
            self._size -= 1
        else:
            bucket.replace(args, Struct(old.functor, old.args, left, old.neg))
        return Struct(old.functor, old.args, gone, old.neg)

    def remove_only(self, key: tuple, args: tuple, src: Struct) -> Struct | None:
        """The belief of ``key`` with ``args`` whose one annotation is ``src`` removed: the removed part, as
        :meth:`remove` gives it for ``b(args)[src]``; None, changing nothing, for any other belief or none."""
        bucket = self._by_key.get(key)
        if bucket is None:
            return None
        front = bucket.front
        bel = front.get(args)
        if bel is None:
            bel = bucket.back.get(args)
            if bel is None:
                return None
            front = bucket.back
        annots = bel.annots
        if type(annots) is tuple and len(annots) == 1 and annots[0] == src:
            del front[args]
            self._size -= 1
            return bel  # (b(args)[src] itself: a term is never changed once made, and this one is all removed)
        return None

    def remove_source_first(self, key: tuple, src: Struct) -> Struct | None:
        """``-+b``'s removal: ``src`` taken from the first belief of ``key`` (Jason's order) that has it; the removed part.

        What :meth:`remove` does for each candidate in turn, with a belief whose
        only annotation is ``src`` (the usual ``b[source(self)]``) dropped at once.
        """
        bucket = self._by_key.get(key)
        if bucket is None:
            return None
        front = bucket.front
        if len(front) == 1 and not bucket.back:  # one belief (a -+b's usual case): no list of candidates
            for bel in front.values():
                annots = bel.annots
                if type(annots) is tuple and len(annots) == 1 and (annots[0] is src or annots[0] == src):
                    del front[bel.args]
                    self._size -= 1
                    return bel  # (b[src] itself: the removed part, a term never changed in place)
        for bel in self.candidates(key):
            annots = bel.annots
            if type(annots) is tuple and len(annots) == 1 and annots[0] == src:
                bucket.delete(bel.args)
                self._size -= 1
                return Struct(bel.functor, bel.args, (src,), bel.neg)
            if src in annot_list(annots):
                removed = self.remove(Struct(bel.functor, bel.args, (src,), bel.neg))
                if removed is not None:
                    return removed
        return None

    def replace_first(self, key: tuple, lit: Struct, src: Struct) -> tuple:
        """``-+b``: :meth:`remove_source_first` of ``key`` and ``src``, then :meth:`add` of ``lit``, in one call:
        ``(removed part or None, added part or None)``. (Its usual case, one belief ``b(...)[src]`` of the key
        replaced by ``lit``, changes the one entry without a lookup.)"""
        bucket = self._by_key.get(key)
        if bucket is not None:
            front = bucket.front
            if len(front) == 1 and not bucket.back:
                for bel in front.values():
                    annots = bel.annots
                    if type(annots) is tuple and len(annots) == 1 and (annots[0] is src or annots[0] == src):
                        del front[bel.args]
                        front[lit.args] = lit  # (the bucket was left empty: lit is new, first of its key)
                        return bel, lit
        return self.remove_source_first(key, src), self.add(lit)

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

