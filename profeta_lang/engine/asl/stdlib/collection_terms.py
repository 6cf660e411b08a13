"""The terms of Jason's collections: :class:`AslSet`, :class:`AslQueue`, :class:`AslMap` (see :mod:`.collections`).

How each keeps, prints, orders and compares its terms, as Jason's
``SetTermImpl`` (a ``TreeSet``), its queues (an ``ArrayDeque``, or a
``PriorityBlockingQueue`` whose binary heap is kept here as Java keeps it) and
``MapTermImpl`` (a ``TreeMap``) do. :func:`.order.sort_key` orders them by
their ``order_key``: after every structure, before the variables.
"""

from __future__ import annotations

from collections import deque
from typing import Any

from ..terms import to_text
from .order import compare, sort_key

__all__ = ["AslSet", "AslQueue", "AslMap", "collection_items", "collection_size"]

# After every structure and before variables in the standard order: Jason's set and map
# terms answer 1 against numbers, strings and literals and compare their texts otherwise.
_ORDER = 3.5


class AslSet:
    """Jason's set term: distinct terms kept in the standard order."""

    __slots__ = ("_items", "_sorted")

    def __init__(self, terms: Any = ()):
        self._items: dict = {}
        self._sorted: tuple | None = ()
        for t in terms:
            self.add(t)

    def add(self, t: Any) -> None:
        """``t`` in the set (a term equal to one there in the standard order leaves the old one)."""
        k = sort_key(t)
        if k not in self._items:
            self._items[k] = t
            self._sorted = None

    def remove(self, t: Any) -> None:
        if self._items.pop(sort_key(t), None) is not None:
            self._sorted = None

    def contains(self, t: Any) -> bool:
        return sort_key(t) in self._items

    def clear(self) -> None:
        self._items.clear()
        self._sorted = ()

    def keep_only(self, keys: set) -> None:
        for k in [k for k in self._items if k not in keys]:
            del self._items[k]
        self._sorted = None

    def terms(self) -> tuple:
        """The terms in the standard order."""
        if self._sorted is None:
            self._sorted = tuple(self._items[k] for k in sorted(self._items))
        return self._sorted

    def __len__(self) -> int:
        return len(self._items)

    def __eq__(self, other: object) -> bool:
        return self is other or (type(other) is AslSet and self._items.keys() == other._items.keys())

    def __hash__(self) -> int:
        return hash(AslSet)  # the contents change: a hash of them would not last

    def __str__(self) -> str:
        return "{" + ",".join(to_text(t) for t in self.terms()) + "}"

    __repr__ = __str__

    def order_key(self) -> tuple:
        return (_ORDER, str(self))


class AslQueue:
    """Jason's queue: first in first out, or (``priority``) Java's binary heap in the standard order."""

    __slots__ = ("priority", "_items")

    def __init__(self, priority: bool = False):
        self.priority = priority
        self._items: Any = [] if priority else deque()

    def offer(self, t: Any) -> None:
        if not self.priority:
            self._items.append(t)
            return
        heap = self._items  # PriorityBlockingQueue.siftUpComparable
        k = len(heap)
        heap.append(t)
        while k > 0:
            parent = (k - 1) >> 1
            if compare(t, heap[parent]) >= 0:
                break
            heap[k] = heap[parent]
            k = parent
        heap[k] = t

    def peek(self) -> Any:
        return self._items[0] if self._items else None

    def poll(self) -> Any:
        if not self._items:
            return None
        if not self.priority:
            return self._items.popleft()
        heap = self._items  # PriorityBlockingQueue.dequeue and siftDownComparable
        first, last = heap[0], heap.pop()
        n = len(heap)
        if n:
            k, half = 0, n >> 1
            while k < half:
                child = 2 * k + 1
                right = child + 1
                if right < n and compare(heap[child], heap[right]) > 0:
                    child = right
                if compare(last, heap[child]) <= 0:
                    break
                heap[k] = heap[child]
                k = child
            heap[k] = last
        return first

    def clear(self) -> None:
        self._items.clear()

    def terms(self) -> tuple:
        """The terms as Java iterates them: in order, or the heap's array."""
        return tuple(self._items)

    def contains(self, t: Any) -> bool:
        return any(t == x for x in self._items)

    def __len__(self) -> int:
        return len(self._items)

    # equal to itself only, as Java's queues
    __hash__ = object.__hash__

    def __eq__(self, other: object) -> bool:
        return self is other

    def __str__(self) -> str:
        return "[" + ", ".join(to_text(t) for t in self._items) + "]"

    __repr__ = __str__

    def order_key(self) -> tuple:
        return (_ORDER, str(self))


class AslMap:
    """Jason's map term: keys in the standard order, each with its value."""

    __slots__ = ("_items",)

    def __init__(self) -> None:
        self._items: dict = {}  # sort_key(key) -> (key, value)

    def put(self, k: Any, v: Any) -> None:
        key = sort_key(k)
        old = self._items.get(key)
        self._items[key] = (k if old is None else old[0], v)  # a TreeMap keeps the key it has

    def get(self, k: Any) -> Any:
        kv = self._items.get(sort_key(k))
        return None if kv is None else kv[1]

    def remove(self, k: Any) -> Any:
        kv = self._items.pop(sort_key(k), None)
        return None if kv is None else kv[1]

    def clear(self) -> None:
        self._items.clear()

    def pairs(self) -> list:
        return [self._items[k] for k in sorted(self._items)]

    def copy(self) -> "AslMap":
        out = AslMap()
        out._items = dict(self._items)
        return out

    def __len__(self) -> int:
        return len(self._items)

    # MapTermImpl.equals asks for a SetTerm: another map is never equal
    __hash__ = object.__hash__

    def __eq__(self, other: object) -> bool:
        return self is other

    def __str__(self) -> str:
        return "{" + ",".join(to_text(k) + "->" + to_text(v) for k, v in self.pairs()) + "}"

    __repr__ = __str__

    def order_key(self) -> tuple:
        return (_ORDER, str(self))


def collection_size(t: Any) -> int | None:
    """A set's, map's or queue's number of items (``length.getSize``), else None."""
    if type(t) in (AslSet, AslQueue, AslMap):
        return len(t)
    return None


def collection_items(t: Any) -> tuple | None:
    """The items ``.member`` goes through: a set's in order, a queue's as Java iterates; None for anything else."""
    if type(t) is AslSet or type(t) is AslQueue:
        return t.terms()
    return None
