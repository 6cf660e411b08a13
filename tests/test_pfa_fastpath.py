"""The parser's fast path for one-line plans (pfa/syntax/fastpath.py) changes nothing but speed.

Every file is parsed twice, with and without the fast path, and the two
syntax trees must be equal field by field, spans included; files with
errors must give the same diagnostics.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from profeta_lang.pfa.syntax import lalr, parser
from profeta_lang.pfa.syntax.fastpath import plan_lines

ROOT = Path(__file__).resolve().parent.parent
FILES = sorted(p for p in ROOT.rglob("*.pfa") if ".git" not in p.parts)


def _same(a: object, b: object, where: str = "file") -> None:
    assert type(a) is type(b), f"{where}: {type(a).__name__} != {type(b).__name__}"
    if dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            _same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b), f"{where}: {len(a)} items != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{where}[{i}]")
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


def _both(text: str, path: str = "t.pfa") -> tuple:
    fast = parser.parse(text, path)
    parser._FAST_PATH = False
    try:
        slow = parser.parse(text, path)
    finally:
        parser._FAST_PATH = True
    return fast, slow


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_fast_path_gives_the_same_tree(path: Path) -> None:
    (fast, fast_diags), (slow, slow_diags) = _both(path.read_text(encoding="utf-8"), str(path))
    assert fast_diags == slow_diags
    _same(fast, slow)


LINES = [
    'g("X") / (level("X", "L") & limit("M") & (lambda: L < M)) >> [ "Y = X + 1", h("Y") ]',
    "+ping(3) >> [ +level(3, 0), h(3) ]   # a comment",
    "-b(_, -2.5, [1, [2]], (), (1,), (1, 2,), True) >> [ a(), ]",
    "g() / ((p(1) & q(2)) & (lambda: [x for x in (1, 2) if x])) >> body",
    "g('single', \"esc\\\\n\", 1e3, 0.5j, 1_000) >> []",
    "h(x) >> [ -b(1), +c(-1), 'S = 1', show_line(\"a\", b) ]",
    "goal g/1, h/0, k",
    "belief   level/2,limit/1   # two",
    "action a/1.5",
    "reactor ping/01",
    # guards: the tokens are cut up to each guard's head (a head in a string or a comment is none)
    'g("X") / ((lambda: X > 1)  &  (lambda:X<9) & b("X")) >> [ h("X") ]',
    'g() / (lambda: "(lambda: 1)" != 1) >> [ show_line("(lambda: 2)") ]',
    "g() >> [ show_line('(lambda: 3)') ]",
    'g() >> [ a() ]   # (lambda: 4)',
    'g() / b(1)  \t  >> [ a() ]  ',
    'g() / (lambda x: x) >> [ a() ]',
    'g() / (lambda: (1, ")")) >> [ a() ]',
    # not, | and rules (R26, R27): left to Lark, the same tree either way
    'g("X") / b("X") & not c("X") >> [ h("X") ]',
    'g("X") / (b("X") | not (c("X") & d("X"))) >> [ h("X") ]',
    'g("X") / b("X") | c("X") >> [ h("X") ]',
    'rule r("A") :- b("A") & not c("A") | d("A")',
    'g() / not(b(1)) >> []',
]

BROKEN = [
    "g() >> [ a() b() ]",
    "g() >> [ a(), ]]",
    "g(,) >> []",
    "g() / x >> []",
    "g((1)) >> []",
    "g(012) >> []",
    "stage(\"s\") >> []",
    "g() >> [ 1 ]",
    'g("\\q") >> []',
    "goal g/1,",
    "goal",
    "goal g/",
    "goal g/x",
    "belief b/1 c/2",
    "goal belief/1",
    "singleton s(1)",
]


@pytest.mark.parametrize("line", LINES + BROKEN)
def test_fast_path_on_single_lines(line: str) -> None:
    for text in (line + "\n", "goal g/0\n" + line + "\n" + "achieve g()\n", "def grp(x):\n    g() >> []\n" + line + "\n"):
        (fast, fast_diags), (slow, slow_diags) = _both(text)
        assert fast_diags == slow_diags
        _same(fast, slow)


def test_fast_path_leaves_lines_in_an_indented_context_to_lark() -> None:
    lines = ["g() >> []", "    h() >> []", ""]
    assert plan_lines(lines, lalr._TRANSFORMER) == {}
    lines = ["x = [", "g() >> []", "]", ""]
    assert plan_lines(lines, lalr._TRANSFORMER) == {}
    lines = ['s = """', "g() >> []", '"""', ""]
    assert plan_lines(lines, lalr._TRANSFORMER) == {}


def test_fast_path_leaves_not_or_and_rules_to_lark() -> None:
    lines = [
        'g("X") / b("X") & not c("X") >> [ h("X") ]',
        'g("X") / b("X") | c("X") >> [ h("X") ]',
        'g() / not(b(1)) >> []',
        'rule r("A") :- b("A") >> []',
        'g("X") / b("X") & c("X") >> [ h("X") ]',
        "",
    ]
    assert sorted(plan_lines(lines, lalr._TRANSFORMER)) == [5]


def test_fast_path_takes_declarations() -> None:
    lines = ["belief level/2, limit/1", "goal g/1", "accept tell b/1", "", "goal h/0,", ""]
    assert sorted(plan_lines(lines, lalr._TRANSFORMER)) == [1, 2]


def test_fast_path_takes_plans_with_guards_and_leaves_deep_values_to_lark() -> None:
    deep = "(" * 40 + "X" + ")" * 40
    lines = [
        'g("X") / (b("X") & (lambda: X > 1)) >> [ h("X") ]',
        f'g("X") / (lambda: {deep} > [[[[[[[[1]]]]]]]][0][0]) >> [ h("X") ]',
        "g() >> [ h(" + "[" * 60 + "1" + "]" * 60 + ") ]",
        "",
    ]
    assert sorted(plan_lines(lines, lalr._TRANSFORMER)) == [1, 2]


def test_fast_path_gives_the_same_tree_on_the_w7_program() -> None:
    from bench.workloads.w7_compile import program_text

    text = program_text(200)
    (fast, fast_diags), (slow, slow_diags) = _both(text)
    assert fast_diags == slow_diags == []
    _same(fast, slow)
    lines = text.split("\n")
    taken = plan_lines(lines, lalr._TRANSFORMER)
    assert len(taken) == sum(1 for line in lines if ">>" in line or line.startswith(("goal ", "belief ", "reactor ")))
