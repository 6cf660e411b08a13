"""Where guards, conditions and strings end (pfa/scanner.py): programs the old regexes refused now run,
and nesting too deep for Python gives a diagnostic, never a traceback."""

from __future__ import annotations

from pathlib import Path

import pytest

from profeta_lang.cli import EXIT_LOAD, EXIT_OK, main
from profeta_lang.core.errors import Severity
from profeta_lang.pfa import compile_text
from profeta_lang.pfa.syntax.scanner import MAX_NESTING, scan


def _run(tmp_path: Path, text: str, capsys) -> tuple[int, str, str]:
    path = tmp_path / "prog.pfa"
    path.write_text(text, encoding="utf-8")
    status = main(["run", "--max-cycles", "200", str(path)])
    out = capsys.readouterr()
    return status, out.out, out.err


def _errors(text: str) -> list:
    return [d for d in compile_text(text, "t.pfa").diagnostics if d.severity is Severity.ERROR]


def test_a_guard_nested_deep_runs(tmp_path, capsys):
    deep = "(" * 30 + "X" + ")" * 30
    text = f'belief b/1\n+b("X") / (lambda: {deep} > 1 and [[[[[[[[X]]]]]]]][0][0][0][0][0][0][0][0] == 2) >> [ show_line("big"), halt() ]\n'
    text += '+b("X") >> [ show_line("small"), halt() ]\nbelieve b(2)\n'
    assert _run(tmp_path, text, capsys)[:2] == (EXIT_OK, "big\n")


def test_if_conditions_with_colons_choose_their_branch(tmp_path, capsys):
    text = (
        "goal g/0\n"
        "def grp(a):\n"
        "    if a[0:1] == [2]:\n"
        '        g() >> [ show_line("slice"), halt() ]\n'
        "    elif {1: 2}.get(a[0]) == 2 and (lambda x: x)(1):\n"
        '        g() >> [ show_line("dict"), halt() ]\n'
        "    else:\n"
        '        g() >> [ show_line("else"), halt() ]\n'
        "grp([1])\n"
        "achieve g()\n"
    )
    assert _run(tmp_path, text, capsys)[:2] == (EXIT_OK, "dict\n")


def test_a_triple_quoted_statement_ending_in_an_escaped_quote(tmp_path, capsys):
    text = 'goal g/0\ng() >> [ """W = "a\\"""", show_line("W"), halt() ]\nachieve g()\n'
    assert text.splitlines()[1] == 'g() >> [ """W = "a\\"""", show_line("W"), halt() ]'
    assert _run(tmp_path, text, capsys)[:2] == (EXIT_OK, "a\n")


@pytest.mark.parametrize(
    "value",
    ["[" * 500 + "1" + "]" * 500, "(" * 500 + "1" + ",)" * 500],
    ids=["lists", "tuples"],
)
def test_nesting_500_deep_is_a_diagnostic(value):
    text = f"goal g/0\ng() >> [ show_line({value}) ]\nachieve g()\n"
    (error,) = _errors(text)
    assert error.message == f"brackets nested more than {MAX_NESTING} deep"
    # The body's `[` and show_line's `(` count: the bracket past the limit is value bracket MAX_NESTING - 1.
    assert (error.span.line, error.span.column) == (2, 20 + MAX_NESTING - 2)


def test_nesting_up_to_the_limit_runs(tmp_path, capsys):
    depth = MAX_NESTING - 2  # the body's `[` and show_line's `(` are two more
    value = "[" * depth + "1" + "]" * depth
    status, out, _ = _run(tmp_path, f"goal g/0\ng() >> [ show_line({value}), halt() ]\nachieve g()\n", capsys)
    assert status == EXIT_OK and out.strip() == value


@pytest.mark.parametrize("terms", [500, 2000])
def test_long_guards_and_statements_run(tmp_path, capsys, terms):
    expr = "+".join(["1"] * terms)
    text = f'goal g/0\ng() / (lambda: {expr} > 0) >> [ "Y = {expr}", show_line("Y"), halt() ]\nachieve g()\n'
    assert _run(tmp_path, text, capsys)[:2] == (EXIT_OK, f"{terms}\n")


def test_an_expression_too_deep_for_python_is_a_diagnostic(tmp_path, capsys):
    expr = "+".join(["1"] * 20000)
    text = f'goal g/0\ng() / (lambda: {expr}) >> [ "Y = {expr}", show_line("Y") ]\nachieve g()\n'
    status, _, err = _run(tmp_path, text, capsys)
    assert status == EXIT_LOAD and "Traceback" not in err
    assert "prog.pfa:2:16: error: this guard nests too deeply for Python to compile" in err
    assert "error: this Python statement nests too deeply for Python to compile" in err


def test_scan_finds_guard_and_condition_extents():
    text = 'g() / (lambda: f(")", [1, (2)]) > 0) >> []\nif x[1:2] == {"a": 1}:  # c\n'
    found = scan(text)
    ((start, end),) = found.guards.items()
    assert text[start:end] == '(lambda: f(")", [1, (2)]) > 0)'
    ((start, end),) = found.conditions.items()
    assert text[start:end].strip() == 'x[1:2] == {"a": 1}'
    assert not found.problems
