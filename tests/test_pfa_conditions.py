"""Deciding `if` conditions without running code: what is decided, and what is refused."""

from __future__ import annotations

import pytest

from profeta_lang.pfa.compile.conditions import Undecided, decide


class _Cls:
    pass


@pytest.mark.parametrize("source, scope, value", [
    ("N > 2 and 'a' in ('a', 'b')", {"N": 3}, True),
    ("not (N * 2 == 6)", {"N": 3}, False),
    ("cmd == other", {"cmd": _Cls, "other": _Cls}, True),
    ("x if N else y", {"N": 0, "x": 1, "y": 2}, 2),
    ("[1, 2] != (1, 2)", {}, True),
])
def test_decided(source, scope, value):
    assert decide(source, scope) == value


@pytest.mark.parametrize("source, scope", [
    ("__import__('os').system('true')", {}),
    ("open('/etc/passwd')", {}),
    ("N.real", {"N": 1}),
    ("'a' * 10**9", {}),
    ("'a' * BIG", {"BIG": 10**9}),
    ("unknown > 1", {}),
    ("obj == 1", {"obj": object()}),
    ("1 / 0", {}),
])
def test_undecided_when_it_would_run_code_or_cost_too_much(source, scope):
    with pytest.raises(Undecided):
        decide(source, scope)
