"""Plans compiled to Python (profeta_lang.engine.codegen, docs/compile.md).

What the generated code must keep: the rules (the compiled context against
a reference reading of R02/R03; bodies through the rule tests and here),
the cache (one code object per plan shape), where failures are reported
(the user's line, never the generated code), and ``profeta compile --show``.
"""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from profeta_lang import Action, Goal, Reactor, defining
from profeta_lang.cli import EXIT_LOAD, EXIT_OK, main
from profeta_lang.core import faults, ir
from profeta_lang.core.clock import VirtualClock
from profeta_lang.core.kb import KnowledgeBase
from profeta_lang.core.terms import Var, match_args
from profeta_lang.engine import Engine, RunResult, codegen
from profeta_lang.engine.pyexec import guard_from_source
from profeta_lang.pfa import load_program

PROGRAM = """\
belief level/2, limit/1
goal fill/1

fill("X") / (level("X", "L") & limit("M") & (lambda: L < M)) >> [ "N = L + 1", -level("X", "L"), +level("X", "N"), fill("X") ]
fill("X") >> [ show_line("full:", "X") ]

believe limit(3)
believe level("tank", 0)
achieve fill("tank")
"""


def _write(tmp_path: Path, text: str, name: str = "prog.pfa") -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


# ---------------------------------------------------------------- profeta compile --show


def test_compile_show_prints_readable_code_pointing_back_at_each_plan_and_step(tmp_path, capsys):
    path = _write(tmp_path, PROGRAM)
    assert main(["compile", "--show", path]) == EXIT_OK
    out = capsys.readouterr().out
    assert f"# {path}:4:1  fill(\"X\") / level(\"X\", \"L\")" in out  # the plan, where it is written
    assert f"# step 1: \"N = L + 1\"  ({path}:4:" in out  # each step, with its position
    assert f"# step 4: fill(\"X\")  ({path}:4:" in out
    assert "# context: (lambda: L < M)" in out
    assert out.count("def make(C):") == 2 and out.count("def applies(kb, args):") == 2
    assert "stack.pop()  # R07" in out  # the tail call
    assert out.rstrip().endswith("2 plans compiled to Python, 2 distinct modules")
    compile(out, "<shown>", "exec")  # what is shown is Python


def test_compile_without_show_says_what_it_compiled(tmp_path, capsys):
    assert main(["compile", _write(tmp_path, PROGRAM)]) == EXIT_OK
    assert capsys.readouterr().out == "# 2 plans compiled to Python, 2 distinct modules\n"


def test_compile_reports_mistakes_as_check_does_without_a_traceback(tmp_path, capsys):
    path = _write(tmp_path, 'goal g/0\ng() >> [ "X = ", nop() ]\n')
    assert main(["compile", "--show", path]) == EXIT_LOAD
    err = capsys.readouterr().err
    assert f"{path}:2:" in err and "syntax error" in err and "^" in err
    assert "Traceback" not in err
    assert main(["compile", str(tmp_path / "missing.pfa")]) == EXIT_LOAD
    assert "no such file" in capsys.readouterr().err


# ---------------------------------------------------------------- the cache


def test_plans_of_one_shape_share_one_compiled_module(tmp_path):
    path = _write(tmp_path, PROGRAM)
    first = load_program(path, PROGRAM)
    a = Engine(VirtualClock(), reporter=lambda d: None)
    a.load(first)
    before = codegen.cache_info()
    again = load_program(path, PROGRAM)  # new IR objects, the same content
    b = Engine(VirtualClock(), reporter=lambda d: None)
    b.load(again)
    after = codegen.cache_info()
    assert after["misses"] == before["misses"]  # nothing compiled again
    assert after["hits"] == before["hits"] + len(again.plans)
    for pa, pb in zip(a._library.compiled(), b._library.compiled()):
        assert pa.run.__code__ is pb.run.__code__ and pa.applies.__code__ is pb.applies.__code__
    # Engines loading the very same plans share even the functions (W2: thousands of agents).
    c = Engine(VirtualClock(), reporter=lambda d: None)
    c.load(first)
    assert [p.run for p in c._library.compiled()] == [p.run for p in a._library.compiled()]
    # ... but each has its own action instances (an engine sets their arguments).
    assert a._library.compiled()[1].steps[0][4] is not c._library.compiled()[1].steps[0][4]


def test_the_compiled_program_runs_as_written(tmp_path, capsys):
    path = _write(tmp_path, PROGRAM)
    eng = Engine(VirtualClock(), reporter=lambda d: None)
    eng.load(load_program(path, PROGRAM))
    assert eng.run(stop_when_idle=True) is RunResult.IDLE
    assert capsys.readouterr().out == "full: tank\n"
    assert sorted(f.args for f in eng.kb if f.name == "level") == [("tank", 3)]


# ---------------------------------------------------------------- the context against the rules

_names = st.sampled_from(["p", "q"])
_terms = st.one_of(st.sampled_from([Var("X"), Var("Y"), Var("Z"), Var("_")]), st.integers(0, 2))
_queries = st.builds(lambda n, args: ir.BeliefQuery(ir.Atom(n, tuple(args))), _names, st.lists(_terms, min_size=1, max_size=2))
_guard_texts = st.sampled_from(["X < 2", "X == Y", "Z != 1", "X + Y > 1", "True"])
_items = st.one_of(_queries, _queries, _guard_texts)
_facts = st.lists(st.tuples(_names, st.lists(st.integers(0, 2), min_size=1, max_size=2).map(tuple)), max_size=8)


def _reference(plan: ir.Plan, facts: list, args: tuple):
    """R02, R03 read literally: match the trigger, then each item left to right, backtracking, oldest first."""
    start = match_args(plan.trigger.atom.args, args, {})
    if start is None:
        return None

    def solve(items: tuple, b: dict):
        if not items:
            return b
        item, rest = items[0], items[1:]
        if isinstance(item, ir.Guard):
            return solve(rest, b) if item.evaluate(b) else None
        for name, values in facts:
            if name == item.atom.name and len(values) == len(item.atom.args):
                extended = match_args(item.atom.args, values, b)
                if extended is not None:
                    found = solve(rest, extended)
                    if found is not None:
                        return found
        return None

    return solve(plan.context, start)


def _outcome(fn):
    try:
        value = fn()
    except Exception as exc:  # a guard that reads an unbound variable raises either way
        return ("raises", type(exc).__name__)
    return ("bindings", None if value is None else list(value.items()))  # the order too (traces show it)


@settings(max_examples=300, deadline=None)
@given(st.lists(_terms, max_size=2), st.lists(_items, max_size=3), _facts, st.lists(st.integers(0, 2), max_size=2))
def test_r02_r03_compiled_context_agrees_with_the_rules(trigger_args, items, facts, args):
    namespace: dict = {}
    context = tuple(guard_from_source(i, namespace) if isinstance(i, str) else i for i in items)
    plan = ir.Plan(ir.Trigger(ir.TriggerKind.ACHIEVE, ir.Atom("g", tuple(trigger_args))), context)
    applies, _ = codegen.build(plan)
    kb = KnowledgeBase()
    unique = []
    for name, values in facts:
        if (name, values) not in unique:  # asserting again changes nothing (R04)
            unique.append((name, values))
        kb.add(name, values)
    args = tuple(args)
    if len(args) != len(trigger_args):
        return  # the library only offers plans whose trigger has the event's arity
    assert _outcome(lambda: applies(kb, args)) == _outcome(lambda: _reference(plan, unique, args))


# ---------------------------------------------------------------- bodies


class mark(Action):
    def execute(self):
        LOG.append(self[0])


class boom(Action):
    def execute(self):
        raise ValueError("broken part")


class inner(Goal):
    pass


class outer(Goal):
    pass


class go(Reactor):
    pass


LOG: list = []


def test_a_body_resumes_after_the_goal_it_achieved_and_bindings_flow_through_statements():
    LOG.clear()
    eng = Engine(VirtualClock(), reporter=lambda d: None)
    with defining(eng):
        outer("N") >> [mark("N"), "M = N * 10", inner("M"), mark("M"), "del M", mark("done")]
        inner("K") >> [mark("K")]
    eng.achieve(outer(4))
    eng.run(stop_when_idle=True)
    assert LOG == [4, 40, 40, "done"]


def test_an_unbound_variable_after_a_statement_unbinds_it_is_a_failure_r14():
    LOG.clear()
    reports = []
    eng = Engine(VirtualClock(), reporter=reports.append)
    with defining(eng):
        +go() >> ["M = 1", "del M", mark("M")]
    eng.assert_belief(go())
    eng.run(stop_when_idle=True)
    assert LOG == []
    assert any('unbound variable "M"' in d.message for d in reports)


def test_a_failure_is_reported_at_the_users_line_not_in_the_generated_code():
    reports = []
    eng = Engine(VirtualClock(), reporter=reports.append)
    with defining(eng):
        +go() >> [boom()]
    eng.assert_belief(go())
    eng.run(stop_when_idle=True)
    (diag,) = reports
    assert "broken part" in diag.message
    assert diag.origin is not None and diag.origin.file == __file__  # boom.execute, above
    assert codegen.GENERATED_FILE not in str(diag.origin)


def test_the_generated_code_is_engine_bookkeeping_where_no_signal_raises_r21():
    import sys

    code = compile("frame = sys._getframe()", codegen.GENERATED_FILE, "exec")
    scope = {"sys": sys}
    exec(code, scope)
    assert not faults.interruptible(scope["frame"])


def test_shown_code_stays_python_with_multi_line_statements_and_odd_variable_names():
    eng = Engine(VirtualClock(), reporter=lambda d: None)
    with defining(eng):
        outer("N") >> ["""
M = N + 1
K = M * 2
""", mark("K")]
    compile(codegen.plan_source(eng.plans[0]).text(), "<shown>", "exec")
    # IR made by hand may name a variable with any string.
    odd = ir.Plan(ir.Trigger(ir.TriggerKind.ACHIEVE, ir.Atom("g", (Var("a b"),))),
                  (ir.BeliefQuery(ir.Atom("p", (Var("a b"), Var("c-d")))),))
    applies, _ = codegen.build(odd)
    kb = KnowledgeBase()
    kb.add("p", (1, 2))
    assert applies(kb, (1,)) == {"a b": 1, "c-d": 2} and applies(kb, (3,)) is None
