"""Work the front end does once per program rather than once per plan (W7): the results must be the same."""

from __future__ import annotations

import textwrap

from profeta_lang.core.entities import Goal, make_belief_class, make_goal_class
from profeta_lang.core.errors import Severity
from profeta_lang.core.ir import BeliefKind, Guard
from profeta_lang.engine.pyexec import _dedent
from profeta_lang.pfa import compile_text

GUARDED = """\
belief level/1
goal g/1
g("X") / (level("L") & (lambda: L < 3)) >> [ show_line("X") ]
g("X") / (level("L") & (lambda:   L < 3)) >> [ show_line("X", "L") ]
achieve g(1)
"""


def test_a_repeated_guard_is_compiled_once_and_each_plan_keeps_its_span() -> None:
    result = compile_text(GUARDED, "p.pfa")
    assert result.ok, result.diagnostics
    first, second = (p.context[1] for p in result.program.plans)
    assert isinstance(first, Guard) and isinstance(second, Guard)
    assert first.evaluate is second.evaluate  # the same text over the same namespace: the same code
    assert (first.span.line, second.span.line) == (3, 4)
    assert first.span.column != second.span.column  # the second's text starts further right
    assert first.evaluate({"L": 2}) is True and second.evaluate({"L": 5}) is False


def test_a_repeated_guard_is_warned_about_at_each_plan() -> None:
    text = GUARDED.replace("L < 3", 'L is "a"')
    warned = [d for d in compile_text(text, "p.pfa").diagnostics if d.code == "python"]
    assert [d.span.line for d in warned] == [3, 4]
    assert all(d.severity is Severity.WARNING and "Python warns about this guard" in d.message for d in warned)


def test_a_repeated_wrong_guard_is_an_error_at_each_plan() -> None:
    text = GUARDED.replace("L < 3", "L <")
    errors = [d for d in compile_text(text, "p.pfa").diagnostics if d.severity is Severity.ERROR]
    assert [d.span.line for d in errors] == [3, 4]


def test_guards_of_group_instances_see_their_own_parameters() -> None:
    text = textwrap.dedent(
        """\
        belief level/1
        goal g/1
        def limited(limit):
            g("X") / (level("L") & (lambda: L < limit)) >> [ show_line("X") ]
        limited(3)
        limited(5)
        achieve g(1)
        """
    )
    result = compile_text(text, "p.pfa")
    assert result.ok, result.diagnostics
    low, high = (p.context[1] for p in result.program.plans)
    assert low.evaluate({"L": 4}) is False and high.evaluate({"L": 4}) is True


def test_declared_classes_are_made_with_their_attributes() -> None:
    goal = make_goal_class("g", _pfa_made=True)
    belief = make_belief_class("b", BeliefKind.REACTOR, _pfa_made=True)
    assert issubclass(goal, Goal) and goal.name == "g" and goal._pfa_made is True
    assert belief.kind is BeliefKind.REACTOR and belief.name == "b" and belief._pfa_made is True
    assert "_pfa_made" not in vars(make_goal_class("h"))
    declared = compile_text(GUARDED, "p.pfa").entities["level"].cls
    assert declared._pfa_made is True and declared.__slots__ == ()


def test_one_line_snippets_are_dedented_as_textwrap_does() -> None:
    for text in ["", " ", "\t", "  x = 1", "x = 1  ", " \t y", "\f x", "  \r", "  a\n  b", "\n  a\n    b\n"]:
        assert _dedent(text) == textwrap.dedent(text).strip("\n"), repr(text)


def test_a_lowercase_pattern_string_gives_the_hint_for_an_unbound_variable() -> None:
    text = 'belief level/1\ngoal g/1\ng("x") / level("y") >> [ show_line("X"), +level("Z") ]\nachieve g(1)\n'
    unbound = [d for d in compile_text(text, "p.pfa").diagnostics if d.code == "unbound"]
    assert [d.message for d in unbound] == [
        'variable "X" is used here, but nothing before it binds it',
        'variable "Z" is used here, but nothing before it binds it',
    ]
    assert 'the trigger or context has "x", a constant' in unbound[0].hint
    assert unbound[1].hint.startswith('bind "Z" in the trigger or the context')


def test_an_action_of_no_declared_arity_is_warned_about_when_its_arity_changes(tmp_path) -> None:
    (tmp_path / "pfa_arity_helpers.py").write_text(
        "from profeta_lang import Action\n\nclass go(Action):\n    def execute(self):\n        pass\n"
    )
    main = tmp_path / "main.pfa"
    main.write_text('from pfa_arity_helpers import go\ngoal g/1\ng("X") >> [ go("X"), go(), go("X") ]\nachieve g(1)\n')
    from profeta_lang.pfa import compile_file

    arity = [d for d in compile_file(str(main)).diagnostics if d.code == "arity"]
    assert [(d.span.line, d.span.column, d.message.split(" here")[0]) for d in arity] == [
        (3, 22, "`go` is used with 0 arguments")
    ]
    assert arity[0].message.endswith("but with 1 at " + str(main) + ":3:13")
