"""The intentions that wait for an event (``.wait({+b(X)})``), found by the event instead of by a scan.

A wait's pattern is filed under its trigger's key (``+``, belief, ``b``, arity)
and, when its first argument is known when the wait begins (``+ping(3)``), that
argument too: an event then looks at the waits that may unify with it, not at
every waiting intention. The waits found are given back in the order they
began, as a scan of the agent's waiting intentions would give them.
"""

from __future__ import annotations

import itertools
from typing import Any

from .terms import Struct, Var, resolve

__all__ = ["EventWaits"]

_ANY = object()  # the key part of a first argument not known when the wait began


def _indexable(t: Any) -> bool:
    return type(t) in (int, float, str) or (type(t) is Struct and not t.args and not t.annots)


class EventWaits:
    """The waits for events of one agent, by key; stale entries (woken, dropped, timed out) are skipped and swept."""

    __slots__ = ("_buckets", "_seq", "_size")

    def __init__(self) -> None:
        self._buckets: dict[tuple, list[tuple[int, Any, Any]]] = {}
        self._seq = itertools.count()
        self._size = 0

    def __bool__(self) -> bool:
        return bool(self._buckets)

    def add(self, it: Any, sus: Any, env: dict, live: int) -> None:
        """File ``it``'s wait ``sus`` (its pattern under ``env``); ``live`` is how many intentions wait now."""
        op, kind, lit = sus.pattern
        if type(lit) is Struct:
            first = _ANY
            if lit.args:
                a0 = resolve(lit.args[0], env)
                if _indexable(a0):
                    first = a0
            key: tuple = (op, kind, lit.functor, len(lit.args), lit.neg, first)
        else:
            key = (op, kind)
        self._buckets.setdefault(key, []).append((next(self._seq), it, sus))
        self._size += 1
        if self._size > 2 * live + 64:  # waits ended by other means than their event: swept now and then
            self._sweep()

    def candidates(self, op: str, kind: str, lit: Any) -> list[tuple[Any, Any]]:
        """The waits whose pattern may unify with the event's literal, in the order they began."""
        buckets = self._buckets
        found: list[list] = []
        if type(lit) is Struct:
            base = (op, kind, lit.functor, len(lit.args), lit.neg)
            a0 = lit.args[0] if lit.args else _ANY
            if type(a0) is Var:  # (an event with an unbound first argument: any first argument may do)
                found.extend(b for k, b in buckets.items() if k[:5] == base)
            else:
                for key in ((*base, a0), (*base, _ANY)) if _indexable(a0) else ((*base, _ANY),):
                    b = buckets.get(key)
                    if b:
                        found.append(b)
        b = buckets.get((op, kind))
        if b:
            found.append(b)
        if not found:
            return []
        entries = found[0] if len(found) == 1 else sorted(e for b in found for e in b)
        return [(it, sus) for _, it, sus in entries if it.waiting is sus]

    def _sweep(self) -> None:
        live: dict[tuple, list] = {}
        for key, bucket in self._buckets.items():
            kept = [e for e in bucket if e[1].waiting is e[2]]
            if kept:
                live[key] = kept
        self._buckets = live
        self._size = sum(len(b) for b in live.values())
