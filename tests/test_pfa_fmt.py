"""`profeta fmt`: canonical layout, idempotent, never changes the IR."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from profeta_lang.pfa import compile_text
from profeta_lang.pfa.fmt import format_text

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
    assert out == "goal g/1\ng(1) >> [ show_line(1, (2,), [3], ()) ]\n"
    assert _ir(out, DATA / "t.pfa")[0] == _ir(text, DATA / "t.pfa")[0]
