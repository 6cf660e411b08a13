"""Tuples the hot path uses as dict keys, one object for each value.

A dict finds a key by identity before it compares: when the KB's buckets
(``(name, arity)``) and the plan library's candidate lists (``(sign, name,
arity, stage)``) are stored under the same tuple object the compiled plans
look them up with, a look-up skips comparing two tuples element by element.
Only a speed matter: equal tuples still find the same entry.
"""

from __future__ import annotations

__all__ = ["canonical"]

_KEYS: dict[tuple, tuple] = {}
_KEYS_MAX = 100_000


def canonical(key: tuple) -> tuple:
    """The one tuple equal to ``key`` handed out so far (``key`` itself the first time); ``key`` must be hashable."""
    found = _KEYS.get(key)
    if found is None:
        if len(_KEYS) >= _KEYS_MAX:
            _KEYS.clear()  # only the identity is lost: keys still compare equal
        found = _KEYS[key] = key
    return found
