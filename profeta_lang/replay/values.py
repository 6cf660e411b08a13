"""The values of a recording's lines, checked as they are decoded (:mod:`.recording` reads the lines).

A recording comes from outside (another machine, a crashed run, a hand
edit): every value is checked where it is decoded, so that replaying never
meets a value it cannot use; :class:`_Bad` says what is wrong in plain
words, and the reader adds ``file:line``.
"""

from __future__ import annotations

import json
import math
from typing import Any

from ..core.ir import BeliefKind
from ..core.messages import Message, MessageError

#: How deep argument values may nest (lists or tuples inside lists or tuples).
MAX_DEPTH = 64

_SCALARS = (str, int, float, bool, type(None))
_BELIEF_KINDS = {k.value: k for k in BeliefKind}


class _Bad(Exception):
    """A value that does not belong in a recording (the loader adds ``file:line``)."""


def _what(value: Any) -> str:
    """A JSON value in plain words, short whatever its size (for messages)."""
    if value is None:
        return "null"
    if value is True or value is False:
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        text = repr(value)
        return f"the number {text if len(text) <= 24 else text[:20] + '...'}"
    if isinstance(value, str):
        return "the string " + json.dumps(value if len(value) <= 30 else value[:30] + "...")
    return "a list" if isinstance(value, list) else "an object"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _decode(value: Any, depth: int = 0) -> Any:
    """A recorded argument as the engine takes it; :class:`_Bad` when it is not one."""
    if isinstance(value, _SCALARS):
        return value
    if depth >= MAX_DEPTH:
        raise _Bad(f"an argument nests lists or tuples more than {MAX_DEPTH} deep")
    if type(value) is list:
        return [_decode(v, depth + 1) for v in value]
    if type(value) is dict and len(value) == 1 and type(value.get("tuple")) is list:
        return tuple(_decode(v, depth + 1) for v in value["tuple"])
    raise _Bad('an argument must be a string, number, boolean, null, list or {"tuple": [...]}, '
               f"not {_what(value)}")


def _args(value: Any) -> tuple:
    if type(value) is not list:
        raise _Bad(f'"args" must be a list of arguments, not {_what(value)}')
    return tuple(v if isinstance(v, _SCALARS) else _decode(v, 1) for v in value)


def _name(value: Any, key: str = "name") -> str:
    if type(value) is not str or not value:
        raise _Bad(f'"{key}" must be a name (a non-empty string), not {_what(value)}')
    return value


def _belief_kind(value: Any) -> BeliefKind:
    kind = _BELIEF_KINDS.get(value) if type(value) is str else None
    if kind is None:
        raise _Bad(f'a belief kind must be one of {", ".join(map(json.dumps, _BELIEF_KINDS))}, not {_what(value)}')
    return kind


def _read_changes(value: Any) -> list[tuple]:
    """A sensor's ``changes``: ``[[sign, name, args, kind], ...]``."""
    if type(value) is not list:
        raise _Bad(f'"changes" must be a list, not {_what(value)}')
    out = []
    for item in value:
        if type(item) is not list or len(item) != 4:
            raise _Bad(f'each of "changes" must be a list [sign, name, args, kind], not {_what(item)}'
                       + (f" of {len(item)}" if type(item) is list else ""))
        sign, name, args, kind = item
        if sign != "+" and sign != "-":
            raise _Bad(f'a change\'s sign must be "+" or "-", not {_what(sign)}')
        out.append((sign, _name(name), _args(args), _belief_kind(kind)))
    return out


def _message(value: Any) -> Message:
    """A recorded message (R23), checked as a transport checks one."""
    try:
        return Message.from_json(value)
    except MessageError as exc:
        raise _Bad(f"not a message: {exc}") from None


def _time(value: Any, after: float) -> float:
    if type(value) not in (int, float) or not math.isfinite(value):
        raise _Bad(f'"t" must be a time in seconds (a finite number), not {_what(value)}')
    if value < after:
        raise _Bad(f"the time goes back: {value!r} after {after!r}")
    return float(value)


def _cycle_number(value: Any, key: str, least: int = 1) -> int:
    if type(value) is not int or value < least:
        raise _Bad(f'"{key}" must be a cycle number (a whole number from {least} on), not {_what(value)}')
    return value
