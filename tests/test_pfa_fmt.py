"""`profeta fmt`: canonical layout, idempotent, never changes the IR."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from profeta_lang.pfa import compile_text
from profeta_lang.pfa.syntax.fmt import format_text

DATA = Path(__file__).parent / "data" / "pfa"
sys.path.insert(0, str(DATA / "paper"))

SAMPLES = sorted((DATA / "paper").glob("*.pfa")) + sorted((DATA / "examples").glob("*.pfa"))


def _ir(text: str, path: Path):
    result = compile_text(text, str(path))
    assert result.program is not None, [d.headline() for d in result.diagnostics]
    # Setup items may hold classes made per compilation: compare them as text.
    return result.program.plans, [_setup_key(s) for s in result.program.setup]


def _setup_key(item):
    atom = getattr(item, "atom", None)
    if atom is not None:
        return (type(item).__name__, str(atom), getattr(item, "kind", None))
    return (type(item).__name__, item.name, tuple(getattr(a, "__name__", a) for a in item.args))


@pytest.mark.parametrize("path", SAMPLES, ids=lambda p: p.name)
def test_fmt_round_trip(path):
    text = path.read_text(encoding="utf-8")
    once, diags = format_text(text, str(path))
    assert once is not None, diags
    twice, _ = format_text(once, str(path))
    assert twice == once, "formatting twice changes the text"
    assert _ir(once, path) == _ir(text, path), "formatting changed the program"


def test_fmt_canonical_spacing():
    text = 'goal g/1\ng( "X" )/(lambda:X>1)>>[show_line( "X" ),+b(1,),halt( )]\nbelief   b / 1\n\n\n\n# end\n'
    out, _ = format_text(text)
    assert out == 'goal g/1\ng("X") / (lambda:X>1) >> [ show_line("X"), +b(1), halt() ]\nbelief b/1\n\n# end\n'


def test_fmt_keeps_comments_and_breaks_long_plans():
    items = ", ".join(f'show_line("item number {i}")' for i in range(6))
    text = f"goal g/0  # the goal\n# a plan\ng() >> [ {items} ]\n"
    out, _ = format_text(text)
    lines = out.splitlines()
    assert lines[0] == "goal g/0  # the goal"
    assert lines[1] == "# a plan"
    assert lines[2] == "g() >> ["
    assert lines[3] == '    show_line("item number 0"),'
    assert lines[-1] == "]"
    assert format_text(out)[0] == out


def test_fmt_refuses_broken_files():
    out, diags = format_text("goal g/0\ng() >> [ show_line(1)\n")
    assert out is None and diags


def test_fmt_keeps_the_comma_of_a_one_element_tuple():
    text = "goal g/1\ng(1,) >> [ show_line(1, (2,), [3,], ()) ]\n"
    out, _ = format_text(text)
    assert out == "goal g/1\ng(1) >> [ show_line(1, (2,), [ 3 ], ()) ]\n"
    assert _ir(out, DATA / "t.pfa")[0] == _ir(text, DATA / "t.pfa")[0]


def test_fmt_keeps_the_blank_line_after_a_header_comment():
    text = "# header\n# more\n\ngoal g/0\n\n\n# about g\ng() >> []\n"
    assert format_text(text)[0] == "# header\n# more\n\ngoal g/0\n\n# about g\ng() >> []\n"


def test_fmt_spaces_every_list_like_a_body():
    text = "goal g/0\ndef grp(a):\n    g() >> a\ngrp([show_line([1,[2]]),halt()])\nbelieve b([ ])\nbelief b/1\n"
    out, _ = format_text(text)
    assert out.splitlines()[3] == "grp([ show_line([ 1, [ 2 ] ]), halt() ])"
    assert out.splitlines()[4] == "believe b([])"


def test_fmt_wraps_a_long_context_before_each_ampersand():
    names = "belief first_long_belief/2, second_long_belief/2, third_one/1\n"
    grouped = '+first_long_belief("X", "Y") / (second_long_belief("X", "Z") & third_one("Z") & (lambda: X > Y + Z)) >> [ show_line("X") ]\n'
    bare = grouped.replace("/ (second", "/ second").replace("Z)) >>", "Z) >>")
    out, _ = format_text(names + grouped + bare)
    assert out.splitlines()[1:] == [
        '+first_long_belief("X", "Y") / (second_long_belief("X", "Z")',
        '        & third_one("Z")',
        '        & (lambda: X > Y + Z)) >> [',
        '    show_line("X")',
        "]",
        '+first_long_belief("X", "Y") / second_long_belief("X", "Z") \\',
        '        & third_one("Z") \\',
        '        & (lambda: X > Y + Z) >> [',
        '    show_line("X")',
        "]",
    ]
    assert format_text(out)[0] == out
    path = DATA / "t.pfa"
    assert _ir(out + "believe third_one(1)\n", path) == _ir(names + grouped + bare + "believe third_one(1)\n", path)


def test_fmt_keeps_python_it_cannot_see_into():
    text = (
        "belief b/1\n"
        "+b(\"X\") / (lambda: ((((((((X)))))))) > {1: 2}[1]) >> [ \"\"\"W = \"a\\\"\"\"\", show_line(\"W\") ]\n"
        "def grp(a):\n"
        "    if a[0:1] == [1] and {1: 2}.get(1):  # colons\n"
        "        +b(\"X\") >> []\n"
        "grp([ 1 ])\n"
    )
    out, diags = format_text(text)
    assert diags == [] and out == text


def test_fmt_a_long_one_line_body():
    body = ", ".join(f"show_line({i})" for i in range(16000))
    out, _ = format_text(f"goal g/0\ng() >> [ {body} ]\nachieve g()\n")
    lines = out.splitlines()
    assert lines[1] == "g() >> [" and lines[2] == "    show_line(0)," and lines[-3] == "    show_line(15999)"
    assert len(lines) == 16000 + 4


def test_fmt_drops_a_byte_order_mark():
    assert format_text("\ufeffgoal g/0\n") == ("goal g/0\n", [])


PROGRAMS = sorted((Path(__file__).parent.parent / "programs").glob("*.pfa"))


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: p.name)
def test_the_projects_programs_are_in_canonical_layout(path):
    text = path.read_text(encoding="utf-8")
    assert format_text(text, str(path))[0] == text, f"run `profeta fmt {path}`"


def test_fmt_lays_out_not_or_and_rules_and_keeps_the_program():
    text = (
        'belief edge/2,reserved/1, at/1\nreactor go/0\n'
        'rule   reachable("A","B"):-edge("A","B")\n'
        'rule reachable("A", "B") :-edge("A","C")&reachable("C","B")\n'
        '+go()/at("X")&not reserved("X")&(edge("X","_")|not(at("X")|at(1)))>>[show_line("X")]\n'
        'believe go()\n'
    )
    out, _ = format_text(text)
    assert out.splitlines()[2:5] == [
        'rule reachable("A", "B") :- edge("A", "B")',
        'rule reachable("A", "B") :- edge("A", "C") & reachable("C", "B")',
        '+go() / at("X") & not reserved("X") & (edge("X", "_") | not (at("X") | at(1))) >> [ show_line("X") ]',
    ]
    assert format_text(out)[0] == out
    path = DATA / "examples" / "fmt.pfa"
    before, after = compile_text(text, str(path)).program, compile_text(out, str(path)).program
    assert after.plans == before.plans and after.rules == before.rules and len(after.rules) == 2


def test_fmt_wraps_a_long_rule_and_a_long_context_before_each_and_and_or():
    name = "reachable_through_the_aisles_of_the_warehouse"
    text = (
        f"belief edge/2, blocked/1\nreactor go/0\n"
        f'rule {name}("A", "B") :- edge("A", "C") & not blocked("C") & {name}("C", "B") | edge("A", "B")\n'
        f'+go() / {name}("a", "X") & not blocked("X") | {name}("X", "a") & edge("a", "X") >> [ show_line("X") ]\n'
    )
    out, _ = format_text(text)
    lines = out.splitlines()
    assert lines[2:6] == [
        f'rule {name}("A", "B") :- edge("A", "C") \\',
        '        & not blocked("C") \\',
        f'        & {name}("C", "B") \\',
        '        | edge("A", "B")',
    ]
    assert lines[6:9] == [f'+go() / {name}("a", "X") \\', '        & not blocked("X") \\', f'        | {name}("X", "a") \\']
    assert format_text(out)[0] == out
    path = DATA / "examples" / "fmt.pfa"
    before, after = compile_text(text, str(path)).program, compile_text(out, str(path)).program
    assert after.plans == before.plans and after.rules == before.rules


def test_fmt_writes_name_slash_n_in_accept_lines_as_declarations_do():
    src = ('goal g/0\nbelief fetched/2\n'
           'accept tell fetched / 2, untell fetched/2 from "r2"\naccept achieve g / 0\n'
           'g() / fetched("A", "B") >> [ show_line("A") ]\n')
    out, diags = format_text(src)
    assert diags == []
    assert out == ('goal g/0\nbelief fetched/2\n'
                   'accept tell fetched/2, untell fetched/2 from "r2"\naccept achieve g/0\n'
                   'g() / fetched("A", "B") >> [ show_line("A") ]\n')
    assert format_text(out)[0] == out
