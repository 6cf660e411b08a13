"""Guards (R03) and statements (R13) run through their fast form give what the general form gives.

The fast form of an expression is the same expression compiled as
``lambda X, Y: <expr>`` (pyexec._fast_form). These tests pin where it is used
and that every case it must not change still behaves as R03 and R13 say.
"""

from __future__ import annotations

from profeta_lang import Action, Belief, Engine, VirtualClock, defining
from profeta_lang.engine.pyexec import (
    guard_fast_form,
    guard_from_lambda,
    guard_from_source,
    statement_from_source,
    statement_runner,
)
from profeta_lang.pfa import load_program


class b(Belief):
    pass


class c(Belief):
    pass


LIMIT = 3  # variable-named, never bound by a plan: read from the module
TABLE: dict = {}
CALLS: list = []


class log(Action):
    def execute(self):
        LOG.append(self.args[0] if len(self.args) == 1 else self.args)


LOG: list = []


def run(engine):
    engine.run(stop_when_idle=True)


def _engine(diags=None):
    return Engine(VirtualClock(), reporter=(diags.append if diags is not None else (lambda d: None)))


def setup_function():
    LOG.clear()
    CALLS.clear()


def test_r03_simple_guards_get_a_fast_form_in_both_front_ends():
    dsl = guard_from_lambda(lambda: X < Y)  # noqa: F821
    pfa = guard_from_source("X < Y", {"__builtins__": __builtins__})
    for guard in (dsl, pfa):
        fn, params, shadows = guard_fast_form(guard.evaluate)
        assert params == ("X", "Y") and shadows == ()
        assert fn(1, 2) is True and guard.evaluate({"X": 1, "Y": 2}) is True


def test_r03_guards_that_bind_names_keep_the_general_form():
    assert guard_fast_form(guard_from_lambda(lambda: any(V > X for V in [1, 2])).evaluate) is None  # noqa: F821
    assert guard_fast_form(guard_from_source("(Z := X) > 1", {}).evaluate) is None
    assert guard_fast_form(guard_from_source("(lambda X: X)(Y) > 1", {}).evaluate) is None


def test_r03_fast_guard_reads_an_unbound_variable_name_from_the_module():
    engine = _engine()
    with defining(engine):
        +b("X") / (lambda: X < LIMIT) >> [log("small")]  # noqa: F821
        +b("X") >> [log("large")]
    engine.assert_belief(b(1))
    engine.assert_belief(b(5))
    run(engine)
    assert LOG == ["small", "large"]


def test_r03_two_lambdas_on_one_line_each_keep_their_own_meaning():
    engine = _engine()
    with defining(engine):
        +b("X") / (c("X") & (lambda: X > 1) & (lambda: X < 5)) >> [log("X")]  # noqa: F821
    for v in (0, 3, 9):
        engine.assert_belief(c(v))
        engine.assert_belief(b(v))
    run(engine)
    assert LOG == [3]
    low, high = engine.plans[0].context[1:]
    assert guard_fast_form(low.evaluate)[0](9) is True and guard_fast_form(high.evaluate)[0](9) is False


def test_r03_comprehension_guard_sees_the_bindings():
    engine = _engine()
    with defining(engine):
        +b("X") / (c("Y") & (lambda: all(V < Y for V in range(X)))) >> [log("X")]  # noqa: F821
    engine.assert_belief(c(3))
    engine.assert_belief(b(3))
    engine.assert_belief(b(4))
    run(engine)
    assert LOG == [3]


def test_r12_key_error_inside_a_fast_guard_is_the_guard_raising_once():
    def lookup(key):
        CALLS.append(key)
        return TABLE[key]

    diags: list = []
    engine = _engine(diags)
    with defining(engine):
        +b("X") / (lambda: lookup(X) > 0) >> [log("guarded")]  # noqa: F821
        +b("X") >> [log("fallback")]
    engine.assert_belief(b(7))
    run(engine)
    assert LOG == ["fallback"]
    assert CALLS == [7]  # not run a second time through the general form
    assert any("guard raised KeyError" in d.message for d in diags)


def test_r13_single_assignment_runs_through_its_fast_form():
    stmt = statement_from_source("Y = X * 2")
    run_it = statement_runner(stmt, {})
    assert run_it.__name__ == "run_assignment"
    assert run_it({"X": 4}) == {"X": 4, "Y": 8}


def test_r13_fast_statement_with_an_unbound_name_falls_back():
    ns = {"OFFSET": 10}
    run_it = statement_runner(statement_from_source("Y = X + OFFSET"), ns)
    assert run_it({"X": 1}) == {"X": 1, "Y": 11}
    # Bound, the variable wins over the module's name, as in the general form.
    assert run_it({"X": 1, "OFFSET": 0}) == {"X": 1, "OFFSET": 0, "Y": 1}


def test_r13_other_statements_keep_the_general_form():
    for source in ("Y = X; Z = 1", "A, B = X, X", "Y += 1", "tmp = X", "Y = [V for V in X]"):
        assert statement_runner(statement_from_source(source), {}).__name__ == "run", source


def test_r13_pfa_statement_and_guard_run_through_their_fast_forms(tmp_path, capsys):
    source = (
        "belief b/1\n"
        "const LIMIT = 3\n"
        '+b("X") / (lambda: X < LIMIT) >> [ "Y = X * 10", show_line("Y") ]\n'
        '+b("X") >> [ "Y = X + LIMIT", show_line("Y") ]\n'
        "believe b(1)\n"
        "believe b(5)\n"
    )
    path = tmp_path / "fast.pfa"
    path.write_text(source)
    program = load_program(str(path))
    guard = program.plans[0].context[0]
    assert guard_fast_form(guard.evaluate)[1:] == (("X",), ("LIMIT",))
    engine = _engine()
    engine.load(program)
    run(engine)
    assert capsys.readouterr().out.split() == ["10", "8"]


def test_r03_r13_fast_forms_of_every_arity():
    engine = _engine()
    with defining(engine):
        +b("X", "Y", "Z") / (lambda: X < Y < Z) >> ["W = 7", "S = X + Y + Z + W", log("S")]  # noqa: F821
        +b("X", "Y", "Z") >> [log("unordered")]
    engine.assert_belief(b(1, 2, 3))
    engine.assert_belief(b(3, 2, 1))
    run(engine)
    assert LOG == [13, "unordered"]
    (guard,) = engine.plans[0].context
    assert guard_fast_form(guard.evaluate)[1] == ("X", "Y", "Z")


def test_r03_r13_constants_are_read_as_globals_unless_a_plan_binds_them():
    guard = guard_from_lambda(lambda: isinstance(X, ValueError) or X < LIMIT)  # noqa: F821
    assert guard_fast_form(guard.evaluate)[1:] == (("X",), ("ValueError", "LIMIT"))
    engine = _engine()
    with defining(engine):
        # LIMIT is bound by the trigger here: the binding wins over the module's 3.
        +b("LIMIT") / (lambda: LIMIT > 5) >> ["Y = LIMIT * 2", log("Y")]  # noqa: F821
        +b("X") / (lambda: X < LIMIT) >> ["Y = X + LIMIT", log("Y")]  # noqa: F821
    engine.assert_belief(b(7))
    engine.assert_belief(b(1))
    run(engine)
    assert LOG == [14, 4]


# ---------------------------------------------------------------- against the general form

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from profeta_lang.core import ir  # noqa: E402
from profeta_lang.core.terms import Var  # noqa: E402
from profeta_lang.engine.codegen import build  # noqa: E402

_atoms = st.sampled_from(["X", "Y", "Z", "LIMIT", "1", "2", "'a'", "None", "ValueError"])
_exprs = st.recursive(
    _atoms,
    lambda inner: st.one_of(
        st.tuples(inner, st.sampled_from(["+", "-", "*", "<", "==", "and", "or", "!="]), inner).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
        inner.map(lambda e: f"(not {e})"),
        inner.map(lambda e: f"len(str({e}))"),
        inner.map(lambda e: f"[{e} for V in range(2)]"),
    ),
    max_leaves=6,
)
_values = st.one_of(st.integers(-3, 3), st.sampled_from(["a", "", None]))


def _outcome(fn):
    try:
        return ("value", bool(fn()))
    except Exception as exc:  # the same exception type either way
        return ("raises", type(exc).__name__)


@settings(max_examples=300, deadline=None)
@given(_exprs, st.dictionaries(st.sampled_from(["X", "Y", "Z", "LIMIT"]), _values))
def test_r03_fast_guard_agrees_with_the_general_form(expr, bindings):
    namespace = {"LIMIT": 2}
    guard = guard_from_source(expr, namespace)
    names = sorted(bindings)  # the plan's trigger binds exactly these
    plan = ir.Plan(ir.Trigger(ir.TriggerKind.ACHIEVE, ir.Atom("g", tuple(Var(n) for n in names))), (guard,))
    applies, _ = build(plan)  # the compiled context
    general = _outcome(lambda: guard.evaluate(dict(bindings)))
    fast = _outcome(lambda: applies(None, tuple(bindings[n] for n in names)) is not None)
    assert fast == general, (expr, bindings)


@settings(max_examples=300, deadline=None)
@given(_exprs, st.dictionaries(st.sampled_from(["X", "Y", "Z", "LIMIT"]), _values))
def test_r13_fast_statement_agrees_with_the_general_form(expr, bindings):
    namespace = {"LIMIT": 2}
    stmt = statement_from_source(f"W = {expr}")
    general_run = statement_runner(stmt, namespace)
    from profeta_lang.engine import pyexec

    def general():
        scope = pyexec.scope_class(namespace)(dict(bindings))
        exec(stmt.code, scope)
        return scope["W"]

    def values(fn):
        try:
            return ("value", repr(fn()))
        except Exception as exc:
            return ("raises", type(exc).__name__)

    assert values(lambda: general_run(dict(bindings))["W"]) == values(general), (expr, bindings)
