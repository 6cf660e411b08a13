"""Terms, variables and one-way matching (docs/semantics.md, "Terms").

Any Python value is a term. A *variable* is written, in both front ends, as a
string that looks like a Python identifier starting with an uppercase letter
(the paper's ``"X"``); ``"_"`` is the anonymous variable. Inside the IR a
variable is a :class:`Var`, so that a constant that merely *looks* like a
variable (a value that came from a binding, R14) can never be mistaken for
one again.

Matching is one-way: a pattern (constants and variables) against a ground
tuple of values, with Python ``==`` on constants; a variable that occurs
twice must match equal values.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Iterable

__all__ = [
    "Var",
    "ANON",
    "is_var_name",
    "to_term",
    "is_ground",
    "match_args",
    "freeze",
    "format_term",
]

_VAR_RE = re.compile(r"[A-Z][A-Za-z0-9_]*\Z")


def is_var_name(text: Any) -> bool:
    """True when ``text`` is a string written like a variable (``"X"``, ``"Pose2"``)."""
    return type(text) is str and _VAR_RE.match(text) is not None


@dataclass(frozen=True, slots=True)
class Var:
    """A logic variable in a pattern. ``Var("_")`` is the anonymous variable."""

    name: str

    @property
    def anonymous(self) -> bool:
        """True for ``_``, which matches anything and binds nothing."""
        return self.name == "_"

    def __repr__(self) -> str:
        return self.name


ANON = Var("_")


def to_term(value: Any) -> Any:
    """Turn a front-end value into an IR term: variable-like strings become :class:`Var`."""
    if type(value) is str and (value == "_" or _VAR_RE.match(value)):
        return ANON if value == "_" else Var(value)
    return value


def is_ground(args: Iterable[Any]) -> bool:
    """True when no argument is a variable."""
    return not any(type(a) is Var for a in args)


def match_args(pattern: tuple, values: tuple, bindings: dict[str, Any]) -> dict[str, Any] | None:
    """Match ``pattern`` against ground ``values`` under ``bindings``.

    Returns the extended bindings (a new dict when anything was bound, else
    the same dict), or None when the match fails. ``bindings`` is never
    modified, so a caller can backtrack by simply keeping its old dict.
    """
    if len(pattern) != len(values):
        return None
    out = bindings
    for p, v in zip(pattern, values):
        if type(p) is Var:
            if p.name == "_":
                continue
            bound = out.get(p.name, _UNBOUND)
            if bound is _UNBOUND:
                if out is bindings:
                    out = dict(bindings)
                out[p.name] = v
            elif not _equal(bound, v):
                return None
        elif not _equal(p, v):
            return None
    return out


class _Unbound:
    __slots__ = ()

    def __repr__(self) -> str:
        return "<unbound>"


_UNBOUND = _Unbound()


def _equal(a: Any, b: Any) -> bool:
    # Python ``==`` decides, but a comparison that raises or returns a
    # non-bool (a numpy array, say) must not crash matching.
    try:
        return bool(a == b)
    except Exception:
        return False


def freeze(value: Any) -> Any:
    """A hashable stand-in for ``value`` with the same equality, used as an index key.

    Hashable values are returned as they are; lists, dicts and sets become
    tagged tuples so that ``[1, 2]`` and ``(1, 2)`` stay different keys.
    """
    try:
        hash(value)
        return value
    except TypeError:
        pass
    if isinstance(value, list):
        return ("<list>", tuple(freeze(v) for v in value))
    if isinstance(value, dict):
        return ("<dict>", frozenset((freeze(k), freeze(v)) for k, v in value.items()))
    if isinstance(value, (set, bytearray)):
        return ("<" + type(value).__name__ + ">", frozenset(freeze(v) for v in value))
    # Last resort: identity. Two distinct unhashable objects that compare
    # equal are then two beliefs; documented in docs as a limit.
    return ("<id>", id(value))


def freeze_args(args: tuple) -> tuple:
    """``freeze`` applied to a tuple of arguments, cheap when all are hashable."""
    try:
        hash(args)
        return args
    except TypeError:
        return tuple(freeze(a) for a in args)


def format_term(value: Any) -> str:
    """Render a term the way the languages write it: strings quoted, variables bare-quoted."""
    if type(value) is Var:
        return f'"{value.name}"'
    if type(value) is str:
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(value)
