"""What the plan compiler writes out inline (docs/compile.md, "Inline forms").

Pure guards and ``Var = <expr>`` statements written as Python over the
generated code's locals, a singleton's replacement done in the generated
code, and the goal dispatch of an unobserved engine: each must behave as
the general path it replaces (the rules, the reports, the KB), which is
what these tests compare; none of them measures time.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from profeta_lang import Action, Belief, Goal, Reactor, SingletonBelief, defining
from profeta_lang.core.clock import VirtualClock
from profeta_lang.core.ir import BeliefKind
from profeta_lang.core.kb import KnowledgeBase
from profeta_lang.engine import Engine, RunResult, codegen
from profeta_lang.engine.pyexec import (
    guard_from_source,
    pure_expression,
    statement_from_source,
    statement_parts,
)
from profeta_lang.pfa import load_program

LOG: list = []


class mark(Action):
    def execute(self):
        LOG.append(tuple(self._args) if len(self._args) != 1 else self._args[0])


class level(Belief):
    pass


class reading(SingletonBelief):
    pass


class seen(Reactor):
    pass


class go(Goal):
    pass


class step_to(Goal):
    pass


def _engine(reports: list | None = None, observed: bool = False) -> Engine:
    LOG.clear()
    eng = Engine(VirtualClock(), reporter=(reports.append if reports is not None else (lambda d: None)))
    if observed:
        eng.add_observer(lambda event: None)
    return eng


def _run(eng: Engine) -> None:
    assert eng.run(stop_when_idle=True) is RunResult.IDLE


def _shown(eng: Engine) -> str:
    return "\n".join(codegen.plan_source(p).text() for p in eng.plans)


# ---------------------------------------------------------------- which expressions are pure


@pytest.mark.parametrize("text, pure", [
    ("X < Y", True),
    ("X + 1 >= Y * 2 and not Z", True),
    ("-X if X < 0 else (X, 'a')", True),
    ("X in [1, 2, 3]", True),
    ("len(X) > 1", False),  # a call
    ("X.size > 1", False),  # an attribute
    ("X[0] > 1", False),  # a subscript
    ("X > LIMIT", False),  # a module constant (a shadow, read as a global)
    ("X > n", False),  # a global of the module
])
def test_only_operators_over_variables_and_literals_are_written_inline(text, pure):
    guard = guard_from_source(text, {"LIMIT": 3, "n": 4})
    fn = guard.evaluate.make_fast()[0]
    assert (pure_expression(fn) is not None) is pure


# ---------------------------------------------------------------- guards (R03, R12)


PFA = """\
belief level/1
goal go/0

go() / (level("X") & (lambda: X < 3)) >> [ show_line("small", "X") ]
go() / level("X") >> [ show_line("other", "X") ]
"""


def _pfa_engine(tmp_path: Path, facts: str, reports: list, observed: bool = False) -> Engine:
    path = tmp_path / "inline.pfa"
    path.write_text(PFA + facts, encoding="utf-8")
    eng = _engine(reports, observed)
    eng.load(load_program(str(path), path.read_text()))
    return eng


def test_an_inlined_guard_chooses_as_its_call_does(tmp_path, capsys):
    for observed in (False, True):
        eng = _pfa_engine(tmp_path, "believe level(2)\nachieve go()\n", [], observed)
        assert "True if v_X < c" in _shown(eng)  # written out, not called
        _run(eng)
        assert capsys.readouterr().out.split() == ["small", "2"]


def test_an_inlined_guard_that_raises_is_reported_at_its_own_line_and_the_next_plan_runs(tmp_path, capsys):
    for observed in (False, True):
        reports: list = []
        eng = _pfa_engine(tmp_path, 'believe level("two")\nachieve go()\n', reports, observed)
        _run(eng)
        assert capsys.readouterr().out.split() == ["other", "two"]
        (diag,) = reports
        assert diag.message.startswith("guard raised TypeError: '<' not supported") and "plan skipped" in diag.message
        assert diag.span is not None and diag.span.line == 4  # the plan
        # Where the guard's own code raised, in the file (as its call says it: the expression's line in
        # the snippet), never in the generated code.
        assert diag.origin is not None and diag.origin.file.endswith("inline.pfa")
        assert codegen.GENERATED_FILE not in str(diag.origin)


def test_a_dsl_lambda_guard_is_inlined_and_raises_as_the_lambda_would():
    for observed in (False, True):
        reports: list = []
        eng = _engine(reports, observed)
        with defining(eng):
            go() / (level("X") & (lambda: X > 1)) >> [mark("big", "X")]  # noqa: F821
            go() >> [mark("none")]
        eng.assert_belief(level("x"))
        eng.achieve(go())
        assert "True if v_X > c" in _shown(eng)
        _run(eng)
        assert LOG == ["none"]
        (diag,) = reports
        assert "guard raised TypeError" in diag.message
        assert diag.origin is not None and diag.origin.file == __file__


def test_a_guard_reading_an_unbound_variable_keeps_its_general_form(tmp_path):
    # Z is bound by no query: not a parameter the plan can pass, so nothing is inlined and
    # the general form reports the missing name, as it always did.
    reports: list = []
    eng = _engine(reports)
    with defining(eng):
        go() / (level("X") & (lambda: Z > X)) >> [mark("z")]  # noqa: F821
        go() >> [mark("none")]
    eng.assert_belief(level(1))
    eng.achieve(go())
    assert "g1 = True if" not in _shown(eng)
    _run(eng)
    assert LOG == ["none"]
    (diag,) = reports
    assert "guard raised NameError" in diag.message and "'Z'" in diag.message


# ---------------------------------------------------------------- statements (R12, R13, R14)


def test_an_inlined_statement_computes_and_a_raising_one_fails_at_its_own_line():
    for observed in (False, True):
        reports: list = []
        eng = _engine(reports, observed)
        with defining(eng):
            go() / level("X") >> ["N = X * 10 + 1", mark("N"), "Q = N // (X - X)", mark("Q")]
        eng.assert_belief(level(4))
        eng.achieve(go())
        shown = _shown(eng)
        assert "r = b['X'] * c" in shown and "r = b['N'] // (b['X'] - b['X'])" in shown
        _run(eng)
        assert LOG == [41]
        (diag,) = reports
        assert "ZeroDivisionError" in diag.message
        assert diag.origin is not None and diag.origin.file == __file__


def test_a_statement_over_a_variable_that_may_be_unbound_is_not_inlined():
    reports: list = []
    eng = _engine(reports)
    with defining(eng):
        go() / level("X") >> ["del X", "N = X + 1", mark("N")]
    eng.assert_belief(level(4))
    eng.achieve(go())
    assert "b['X'] + c" not in _shown(eng)
    _run(eng)
    assert LOG == []
    (diag,) = reports
    assert "NameError" in diag.message and "'X'" in diag.message


def test_an_inlined_statement_gives_what_its_runner_gives():
    stmt = statement_from_source("N = (X, -Y) if X > Y else [X, Y]")
    run, (target, (fn, params, _)), _ = statement_parts(stmt, {})
    assert target == "N" and pure_expression(fn) is not None
    for x, y in ((1, 2), (3, 1), ("a", "b")):
        eng = _engine()
        with defining(eng):
            go() / level("X", "Y") >> ["N = (X, -Y) if X > Y else [X, Y]" if x != "a" else "N = X + Y", mark("N")]
        eng.assert_belief(level(x, y))
        eng.achieve(go())
        _run(eng)
        assert LOG == [run({"X": x, "Y": y})["N"] if x != "a" else "ab"]


# ---------------------------------------------------------------- a singleton's update (R04)


class count_to(Goal):
    pass


def _singleton_program(eng: Engine, values: list) -> None:
    with defining(eng):
        +seen("V") >> [mark("seen", "V")]
        count_to("I") / (lambda: I < len(VALUES)) >> ["V = VALUES[I]", +reading("V"), "J = I + 1", count_to("J")]  # noqa: F821
        count_to("I") >> []
    VALUES[:] = values


VALUES: list = []


@pytest.mark.parametrize("observed", [False, True])
def test_a_singleton_assert_adds_then_replaces_without_an_event_and_keeps_the_kb_as_add_does(observed):
    values = [1, 2, 2, ("t", 3), [4], [4], 5, {"k": 6}]
    eng = _engine(observed=observed)
    with defining(eng):
        +reading("V") >> [mark("added", "V")]
    _singleton_program(eng, values)
    eng.achieve(count_to(0))
    _run(eng)
    reference = KnowledgeBase()
    for v in values:
        reference.add("reading", (v,), BeliefKind.SINGLETON)
    assert eng.kb.singleton("reading") == reference.singleton("reading") == ({"k": 6},)
    assert list(eng.kb.candidates("reading", 1)) == list(reference.candidates("reading", 1))
    assert len(eng.kb) == len(reference)
    assert LOG == [("added", 1)]  # only the first assert raised +reading (R04)


def test_a_singleton_of_another_arity_and_one_retracted_take_the_general_path():
    eng = _engine()
    with defining(eng):
        +reading("V") >> [mark("added", "V")]
        go() >> [+reading(1), +reading(2), -reading(2), +reading(3), +reading(3, 4), +reading(5)]
    eng.achieve(go())
    _run(eng)
    assert eng.kb.singleton("reading") == (5,)
    assert list(eng.kb.candidates("reading", 2)) == []
    assert LOG == [("added", 1), ("added", 3)]  # reading(3, 4) and reading(5) replaced the instance (R04)


# ---------------------------------------------------------------- a plain belief's retraction (R05)


def _retraction_run(observed: bool) -> tuple:
    """Retractions from plan bodies of every kind the inline form meets, or hands to the engine."""
    eng = _engine(observed=observed)
    with defining(eng):
        -level("X") >> [mark("-level", "X")]
        -reading("X") >> [mark("-reading", "X")]
        +level(8) >> [step_to(8), mark("never: cancelled by R09")]
        step_to("N") >> [-level("N"), mark("after -level", "N")]
        go() >> [
            -level(1),  # present: removed, -level(1) queued
            -level(1),  # absent now: nothing
            -level(42),  # never there
            +level(5), -level(5),  # its +b still queued: cancelled, no -b (R05)
            -level([7]),  # unhashable: the engine's path, the same outcome
            -reading(3),  # a singleton's instance
            +reading(4),  # asserted again after its retraction: a new instance
        ]
    eng.assert_belief(level(1))
    eng.assert_belief(level([7]))
    eng.assert_belief(reading(3))
    eng.achieve(go())
    _run(eng)
    eng.assert_belief(level(8))
    _run(eng)
    return list(LOG), sorted(str(f) for f in eng.kb), len(eng.kb), eng.kb.singleton("reading"), eng.cycle


def test_a_plain_retraction_inline_does_what_the_engine_does():
    unobserved = _retraction_run(observed=False)
    assert unobserved == _retraction_run(observed=True)
    log, kb, size, single, _ = unobserved
    assert log == [("-level", 1), ("-level", [7]), ("-reading", 3), ("after -level", 8), ("-level", 8)]
    assert kb == ["reading(4)"] and size == 1 and single == (4,)


def test_a_retraction_is_written_inline_with_the_engine_as_its_fallback():
    eng = _engine()
    with defining(eng):
        go() >> [-level(1)]
    shown = _shown(eng)
    assert "del bucket[a]" in shown and "eng._retract(" in shown


# ---------------------------------------------------------------- goal dispatch (R10)


def _dispatch_engine(reports: list, observed: bool) -> Engine:
    eng = _engine(reports, observed)
    with defining(eng):
        go() >> [step_to(1), step_to("x"), step_to(30), mark("after")]
        step_to("N") / (lambda: N.bit_length() > 3) >> [mark("wide", "N")]  # noqa: F821 - raises for "x"
        step_to("N") / (lambda: N == 1) >> [mark("one")]  # noqa: F821
    return eng


def test_goal_dispatch_observed_or_not_chooses_the_same_plans_and_reports_the_same():
    outcomes = []
    for observed in (False, True):
        reports: list = []
        eng = _dispatch_engine(reports, observed)
        eng.achieve(go())
        _run(eng)
        outcomes.append((list(LOG), [(d.severity, d.message, d.span, d.origin) for d in reports]))
    assert outcomes[0] == outcomes[1]
    log, said = outcomes[0]
    assert log == ["one", ("wide", 30), "after"]
    assert [m for _, m, _, _ in said] == [
        "guard raised AttributeError: 'str' object has no attribute 'bit_length'; plan skipped",
        'no applicable plan for goal step_to("x"); the plan goes on',
    ]


def test_goal_dispatch_gives_the_intention_its_goal_and_bindings():
    eng = _engine()
    got = []

    class look(Action):
        def execute(self):
            (top,) = [i for i in self._engine.intentions() if i.goal is not None and i.goal[0] == "step_to"]
            got.append((top.goal, dict(top.bindings), top.trigger, top.pc))

    with defining(eng):
        go() >> [step_to(7)]
        step_to("N") >> [look(), mark("N")]
    eng.achieve(go())
    _run(eng)
    assert got == [(("step_to", (7,)), {"N": 7}, None, 1)] and LOG == [7]


# ---------------------------------------------------------------- keys looked up by identity


def test_buckets_and_candidate_lists_are_stored_under_the_keys_compiled_plans_use():
    from profeta_lang.core.kb import bucket_key, canonical

    kb = KnowledgeBase()
    kb.add("level", (1,))
    kb.add("reading", ([1],), BeliefKind.SINGLETON)
    kb.add("reading", (1, 2), BeliefKind.SINGLETON)  # another arity: a bucket of its own
    assert all(key is bucket_key(*key) for key in kb._buckets)
    eng = _engine()
    with defining(eng):
        go() >> [step_to(1)]
        step_to("N") >> [mark("N")]
    eng.achieve(go())
    _run(eng)
    assert LOG == [1]
    assert all(key is canonical(key) for key in eng._library._merged)
    assert canonical(("a", 1)) is canonical(("a", 1)) and canonical(("a", 1)) == ("a", 1)


# ---------------------------------------------------------------- now(): the engine's time in .pfa


NOW_PROGRAM = """\
goal go/0, tick/0
option virtual_time = True

go() >> [ wait(1.5), "T = now()", show_line("at", "T"), tick(), wait(2), tick() ]
tick() / (lambda: now() >= 3) >> [ "L = now()", show_line("late", "L") ]
tick() >> [ "S = round(now() * 2)", show_line("early", "S") ]

achieve go()
"""


def test_now_is_the_engine_time_in_statements_and_guards(tmp_path, capsys):
    from profeta_lang.pfa import compile_file

    path = tmp_path / "clock.pfa"
    path.write_text(NOW_PROGRAM, encoding="utf-8")
    assert [d.message for d in compile_file(str(path), run_imports=False).diagnostics] == []  # check knows now()
    for observed in (False, True):
        eng = Engine(VirtualClock(), reporter=lambda d: pytest.fail(d.message))
        if observed:
            eng.add_observer(lambda ev: None)
        eng.load(load_program(str(path)))
        assert eng.run(stop_when_idle=True) is RunResult.IDLE
        assert capsys.readouterr().out == "at 1.5\nearly 3\nlate 3.5\n"


def test_now_outside_a_running_engine_says_so():
    from profeta_lang.engine.running import now

    with pytest.raises(RuntimeError, match="now\\(\\) is the time of the engine running"):
        now()


def test_a_program_that_declares_its_own_now_sees_its_own(tmp_path, capsys):
    path = tmp_path / "mine.pfa"
    path.write_text('belief now/1\ngoal g/0\ng() / (lambda: isinstance(now, type)) >> [ +now(3), show_line("mine") ]\n'
                    "achieve g()\n", encoding="utf-8")
    eng = Engine(VirtualClock(), reporter=lambda d: pytest.fail(d.message))
    eng.load(load_program(str(path)))
    eng.run(stop_when_idle=True)
    assert capsys.readouterr().out == "mine\n"


def test_now_given_as_an_argument_points_at_a_statement(tmp_path):
    from profeta_lang.pfa import compile_file

    path = tmp_path / "t.pfa"
    path.write_text('goal go/0\ngo() >> [ show_line("t =", now()) ]\nachieve go()\n', encoding="utf-8")
    [d] = compile_file(str(path), run_imports=False).diagnostics
    assert (d.message, d.span.line, d.span.column) == ("`now(...)` cannot be an argument here", 2, 28)
    assert d.hint == 'read the time in a statement first, `"T = now()"`, and give "T"'
