"""Runs of fast-path plans share one Lark placeholder (parser._plan_runs); the tree stays Lark's.

Each text is parsed with and without the fast path, and the two syntax trees
must be equal field by field, spans included (as in test_pfa_fastpath).
"""

from __future__ import annotations

import pytest
from test_pfa_fastpath import (  # the same comparison, with and without the fast path
    _both,
    _same,
)

from profeta_lang.pfa.syntax import parser

TEXTS = [
    # one run, blank lines and comments (one indented) inside it
    'goal g/1\ng("X") >> [ h("X") ]\n\n# between\n    # indented comment\ng(1) >> []\n+b(2) >> [ -b(2) ]\nachieve g(0)\n',
    # runs split by a declaration, a stage and a group
    'goal g/1\ng(1) >> []\ng(2) >> []\nbelief b/1\ng(3) >> []\nstage("s")\ng(4) >> []\n'
    "def grp(x):\n    g(x) >> []\ng(5) >> []\ngrp(6)\n",
    # a plan Lark must read (a keyword in it) in the middle of a run
    'goal g/1\ng(1) >> []\ng(2) / (lambda: True if 1 else 0) >> []\ng(3) >> []\n',
    # an if block ended by a run
    'goal g/1\nif True:\n    g(0) >> []\ng(1) >> []\ng(2) >> []\n',
    # an error after a run: every diagnostic is Lark's
    'goal g/1\ng(1) >> []\ng(2) >> []\ng(3) >> [ a() b() ]\ng(4) >> []\n',
]


@pytest.mark.parametrize("text", TEXTS)
def test_runs_of_fast_path_plans_give_lark_s_tree(text: str) -> None:
    (fast, fast_diags), (slow, slow_diags) = _both(text)
    assert fast_diags == slow_diags
    _same(fast, slow)


def test_a_run_is_cut_by_code_and_not_by_comments() -> None:
    lines = ["g(1) >> []", "", "# c", "g(2) >> []", "belief b/1", "g(3) >> []", ""]
    plans = {1: "p1", 4: "p4", 6: "p6"}
    assert parser._plan_runs(lines, plans) == {1: [1, 4], 6: [6]}
