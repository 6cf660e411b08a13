"""Unit tests of terms and matching, the knowledge base, the IR and the DSL's plan building."""

from __future__ import annotations

import threading
import time
import tracemalloc

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from profeta_lang import (
    PROFETA,
    Action,
    AsyncAction,
    Belief,
    Engine,
    Goal,
    PlanCollector,
    Reactor,
    RealClock,
    RunResult,
    SingletonBelief,
    VirtualClock,
    defining,
    halt,
    set_stage,
    show_line,
    stage,
)
from profeta_lang.core import ir
from profeta_lang.core.ir import BeliefKind, TriggerKind
from profeta_lang.core.kb import AddResult, KnowledgeBase
from profeta_lang.core.terms import ANON, Var, freeze, is_var_name, match_args, to_term

# ---------------------------------------------------------------- terms


@pytest.mark.parametrize(
    "text, is_var",
    [("X", True), ("Pose2", True), ("My_Var", True), ("_", False), ("x", False), ("Hello world", False),
     ("dep1", False), ("X-1", False), ("", False), (1, False)],
)
def test_variable_names(text, is_var):
    assert is_var_name(text) is is_var


def test_to_term():
    assert to_term("X") == Var("X")
    assert to_term("_") is ANON
    assert to_term("pallet-type-a") == "pallet-type-a"
    assert to_term(3.5) == 3.5


def test_match_binds_and_checks_repeated_variables():
    X, Y = Var("X"), Var("Y")
    assert match_args((X, Y), (1, 2), {}) == {"X": 1, "Y": 2}
    assert match_args((X, X), (1, 1), {}) == {"X": 1}
    assert match_args((X, X), (1, 2), {}) is None
    assert match_args((X, ANON, 3), (1, "any", 3), {}) == {"X": 1}
    assert match_args((X,), (5,), {"X": 5}) == {"X": 5}
    assert match_args((X,), (6,), {"X": 5}) is None
    assert match_args((1,), (1, 2), {}) is None


def test_match_never_mutates_bindings():
    start = {"Z": 0}
    out = match_args((Var("X"),), (1,), start)
    assert start == {"Z": 0} and out == {"Z": 0, "X": 1}


def test_match_uses_python_equality_and_survives_odd_eq():
    class Weird:
        def __eq__(self, other):
            raise ValueError("no")

    assert match_args((1.0,), (1,), {}) == {}
    assert match_args((Weird(),), (1,), {}) is None


def test_freeze_keeps_unhashables_apart():
    assert freeze([1, 2]) != freeze((1, 2))
    assert freeze([1, [2]]) == freeze([1, [2]])
    assert hash(freeze({"a": [1]})) == hash(freeze({"a": [1]}))


# ---------------------------------------------------------------- KB


def test_kb_add_present_remove():
    kb = KnowledgeBase()
    assert kb.add("b", (1,)) is AddResult.ADDED
    assert kb.add("b", (1,)) is AddResult.PRESENT
    assert kb.contains("b", (1,))
    assert not kb.contains("b", (1, 2))
    assert kb.remove("b", (1,))
    assert not kb.remove("b", (1,))
    assert len(kb) == 0


def test_kb_singleton_replaced_in_place():
    kb = KnowledgeBase()
    assert kb.add("pose", (0, 0, 0), BeliefKind.SINGLETON) is AddResult.ADDED
    assert kb.add("pose", (1, 0, 0), BeliefKind.SINGLETON) is AddResult.REPLACED
    assert kb.add("pose", (1, 0, 0), BeliefKind.SINGLETON) is AddResult.PRESENT
    assert kb.singleton("pose") == (1, 0, 0)
    assert [str(f) for f in kb] == ["pose(1, 0, 0)"]
    assert kb.remove("pose", (1, 0, 0))
    assert kb.singleton("pose") is None


def test_kb_matches_oldest_first_and_unhashable_values():
    kb = KnowledgeBase()
    for v in (3, 1, 2):
        kb.add("b", (v,))
    kb.add("b", ([1, 2],))
    assert list(kb.candidates("b", 1)) == [(3,), (1,), (2,), ([1, 2],)]
    assert kb.contains("b", ([1, 2],))
    assert [str(f) for f in kb.query(ir.Atom("b", (Var("X"),)))] == ["b(3)", "b(1)", "b(2)", "b([1, 2])"]


def test_kb_lookup_does_not_visit_other_names():
    kb = KnowledgeBase()
    for i in range(1000):
        kb.add("noise", (i,))
    kb.add("b", (1,))
    # candidates() is a view of one bucket: its size is that name's count only.
    assert len(kb.candidates("b", 1)) == 1
    assert len(kb.candidates("noise", 2)) == 0


_values = st.one_of(st.integers(-3, 3), st.sampled_from(["a", "b", "X"]), st.lists(st.integers(0, 2), max_size=2))
_ops = st.lists(
    st.tuples(
        st.sampled_from(["add", "remove"]),
        st.sampled_from(["p", "q", "s"]),
        st.lists(_values, max_size=2).map(tuple),
    ),
    max_size=60,
)


@settings(max_examples=300, deadline=None)
@given(_ops)
def test_kb_equals_simple_model(ops):
    """Random asserts and retracts leave the KB exactly equal to a list-based model."""
    kb = KnowledgeBase()
    model: list[tuple] = []  # (name, args) in insertion order
    for op, name, args in ops:
        kind = BeliefKind.SINGLETON if name == "s" else BeliefKind.BELIEF
        if op == "add":
            result = kb.add(name, args, kind)
            if (name, args) in model:
                assert result is AddResult.PRESENT
            elif kind is BeliefKind.SINGLETON and any(n == name for n, _ in model):
                assert result is AddResult.REPLACED
                model = [(n, a) for n, a in model if n != name] + [(name, args)]
            else:
                assert result is AddResult.ADDED
                model.append((name, args))
        else:
            removed = kb.remove(name, args)
            assert removed == ((name, args) in model)
            if removed:
                model.remove((name, args))
        assert len(kb) == len(model)
        for n in ("p", "q", "s"):
            for arity in range(3):
                assert list(kb.candidates(n, arity)) == [a for m, a in model if m == n and len(a) == arity]
        for n, a in model:
            assert kb.contains(n, a)


# ---------------------------------------------------------------- IR and DSL


class b(Belief):
    pass


class pose(SingletonBelief):
    pass


class bump(Reactor):
    pass


class g(Goal):
    pass


class act(Action):
    def execute(self):
        pass


def test_dsl_builds_expected_ir():
    col = PlanCollector()
    with defining(col):
        +b("X") / (pose("X", "_", 0) & (lambda: X > 1)) >> [act("X", 2), +bump(), -b("X"), g("X"), -g(1), set_stage("s"), "Y = X"]
        stage("s")
        -g("N") >> []
    p1, p2 = col.plans
    X = Var("X")
    assert p1.trigger == ir.Trigger(TriggerKind.ADD, ir.Atom("b", (X,)), BeliefKind.BELIEF)
    assert p1.context[0] == ir.BeliefQuery(ir.Atom("pose", (X, ANON, 0)))
    assert p1.context[1].source == "X > 1"
    assert p1.body[0] == ir.ActionCall(ir.Atom("act", (X, 2)), act)
    assert p1.body[1] == ir.AddBelief(ir.Atom("bump"), BeliefKind.REACTOR)
    assert p1.body[2] == ir.DelBelief(ir.Atom("b", (X,)), BeliefKind.BELIEF)
    assert p1.body[3] == ir.Achieve(ir.Atom("g", (X,)))
    assert p1.body[4] == ir.DropGoal(ir.Atom("g", (1,)))
    assert p1.body[5] == ir.SetStage("s")
    assert p1.body[6].source == "Y = X"
    assert p1.stage is None and p2.stage == "s"
    assert p2.trigger.kind is TriggerKind.FAIL
    assert p1.span.file == __file__ and p1.span.line > 0
    assert str(p1).startswith('+b("X") / pose("X", "_", 0) & (lambda: X > 1) >> [act("X", 2)')


def test_ir_equality_ignores_spans_and_is_frozen():
    a = ir.Atom("b", (1,), ir.Span("f.pfa", 1, 1))
    assert a == ir.Atom("b", (1,), ir.Span("g.py", 9, 9))
    with pytest.raises(AttributeError):
        a.name = "c"  # type: ignore[misc]


def test_same_plans_twice_give_equal_ir():
    def build():
        col = PlanCollector()
        with defining(col):
            +b("X") / (lambda: X > 1) >> [act("X")]
        return col.plans

    assert build() == build()


def test_dsl_errors_are_plain():
    col = PlanCollector()
    with defining(col):
        with pytest.raises(TypeError, match="needs '\\+' or '-'"):
            b("X") >> [act()]
        with pytest.raises(TypeError, match="plan body is a list"):
            +b("X") >> act()
        with pytest.raises(TypeError, match="must be called"):
            +b("X") >> [act]


def test_plans_built_in_a_function_with_python_values():
    col = PlanCollector()

    def group(command, target, then):
        g(target) >> [command(target)]
        +bump() / pose(target, "_", "_") >> then

    with defining(col):
        group(act, "dock", [act("done")])
        group(act, "p", [])
    assert [str(p) for p in col.plans] == [
        'g("dock") >> [act("dock")]',
        '+bump() / pose("dock", "_", "_") >> [act("done")]',
        'g("p") >> [act("p")]',
        '+bump() / pose("p", "_", "_") >> []',
    ]


# ---------------------------------------------------------------- engines


def test_independent_engines_coexist(capsys):
    e1, e2 = Engine(VirtualClock()), Engine(VirtualClock())
    with defining(e1):
        +b("X") >> [show_line("one", "X")]
    with defining(e2):
        +b("X") >> [show_line("two", "X")]
    e1.assert_belief(b(1))
    e2.assert_belief(b(2))
    e1.run(stop_when_idle=True)
    e2.run(stop_when_idle=True)
    assert capsys.readouterr().out == "one 1\ntwo 2\n"
    assert [str(f) for f in e1.kb] == ["b(1)"] and [str(f) for f in e2.kb] == ["b(2)"]


def test_profeta_start_makes_fresh_default_engine():
    first = PROFETA.start(VirtualClock())
    +b("X") >> []
    assert len(first.plans) == 1
    second = PROFETA.start(VirtualClock())
    assert second is not first and len(second.plans) == 0 and PROFETA.engine is second


def test_async_action_runs_off_thread_plan_goes_on(capsys):
    release = threading.Event()
    events: list[str] = []

    class slow(AsyncAction):
        def execute(self):
            release.wait(5)
            events.append("slow done")

    class mark(Action):
        def execute(self):
            events.append("plan went on")
            release.set()

    eng = Engine(RealClock())
    with defining(eng):
        +b() >> [slow(), mark()]
    eng.assert_belief(b())
    assert eng.run(stop_when_idle=True, wall_timeout=10) is RunResult.IDLE
    assert events == ["plan went on", "slow done"]


def test_async_action_exception_reported(diags):
    class bad(AsyncAction):
        def execute(self):
            raise ValueError("motor driver offline")

    eng = Engine(RealClock(), reporter=diags)
    with defining(eng):
        +b() >> [bad()]
    eng.assert_belief(b())
    eng.run(stop_when_idle=True, wall_timeout=10)
    assert any("motor driver offline" in m for m in diags.messages())


def test_recursive_goal_memory_is_flat():
    """Counting through a tail-recursive goal allocates nothing that survives an iteration."""

    def peak(n: int) -> int:
        eng = Engine(VirtualClock())
        with defining(eng):
            g("N") / (lambda: N < n) >> ["M = N + 1", g("M")]
            g("N") >> [halt()]
        eng.achieve(g(0))
        tracemalloc.start()
        eng.run()
        _, top = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        return top

    small, large = peak(2_000), peak(40_000)
    assert large < small * 1.5 + 64_000


def test_failure_report_names_source_and_keeps_running(tmp_path):
    import subprocess
    import sys

    script = tmp_path / "robot.py"
    script.write_text(
        "from profeta_lang import *\n"
        "class go(Goal): pass\n"
        "class crash(Action):\n"
        "    def execute(self):\n"
        "        raise RuntimeError('wheel stuck')\n"
        "PROFETA.start()\n"
        "go() >> [crash()]\n"
        "PROFETA.achieve(go())\n"
        "PROFETA.run(max_cycles=5)\n"
        "show_line('still running')\n"
    )
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert f"{script}:7:1: error: action crash raised RuntimeError: wheel stuck" in out.stderr
    assert "go() >> [crash()]" in out.stderr and "^" in out.stderr
    # The Python line that raised, under the plan's position; no traceback without -v.
    assert f"raised at {script}:5" in out.stderr and "raise RuntimeError('wheel stuck')" in out.stderr
    assert "Traceback" not in out.stderr


def test_handled_failure_keeps_stderr_clean(tmp_path):
    import subprocess
    import sys

    script = tmp_path / "robot.py"
    script.write_text(
        "from profeta_lang import *\n"
        "class go(Goal): pass\n"
        "class crash(Action):\n"
        "    def execute(self):\n"
        "        raise RuntimeError('wheel stuck')\n"
        "PROFETA.start()\n"
        "go() >> [crash()]\n"
        "-go() >> [show_line('recovered'), halt()]\n"
        "PROFETA.achieve(go())\n"
        "PROFETA.run()\n"
    )
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0
    assert out.stdout == "recovered\n"
    assert out.stderr == ""


def test_plans_before_first_start_are_carried_over(tmp_path):
    import subprocess
    import sys

    script = tmp_path / "early.py"
    script.write_text(
        "from profeta_lang import *\n"
        "class b(Belief): pass\n"
        "+b('X') >> [show_line('got', 'X'), halt()]\n"
        "PROFETA.assert_belief(b(1))\n"
        "PROFETA.start()\n"
        "PROFETA.run()\n"
    )
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
    assert (out.returncode, out.stdout, out.stderr) == (0, "got 1\n", "")


# ---------------------------------------------------------------- the event queue


def test_events_lists_what_is_queued_without_cancelled_ones():
    engine = Engine(VirtualClock(), reporter=lambda d: None)
    with defining(engine):
        g() >> [+b(1), +b(2), -b(1)]
    engine.achieve(g())
    engine.run(max_cycles=1)
    # In that cycle -b(1) cancelled the waiting +b(1) (R05); +b(2) waits.
    events = engine.events()
    assert [str(e) for e in events] == ["+b(2)"]
    assert events[0].kind is TriggerKind.ADD and events[0].belief_kind is BeliefKind.BELIEF


def test_queued_events_are_left_alone_by_the_cyclic_gc():
    # W3 queues 100,000 events: as plain tuples of untracked values they
    # leave the GC's lists after a pass or two instead of being looked at by
    # every collection (bench/RESULTS.md, W3). The args tuple inside is
    # untracked by the first pass, the event by the next.
    import gc

    engine = Engine(VirtualClock(), reporter=lambda d: None)
    for i in range(3):
        engine.assert_belief(b(i))
    engine.run(max_cycles=1)  # input applied, +b(0) taken: +b(1) and +b(2) wait in EQ
    queued = list(engine._eq)
    assert len(queued) == 2
    gc.collect()
    gc.collect()
    assert not any(gc.is_tracked(item) for item in queued)


class sb(SingletonBelief):
    pass


class log_event(Action):
    def execute(self):
        self._engine.handled.append(self.args)


def _queue_model(ops: list) -> list:
    """R04/R05 by the letter: the events a body of ``ops`` leaves to be handled, in order."""
    kb: dict = {}  # (name, value) -> True; singletons: name -> value
    single: dict = {}
    queue: list = []  # [sign, name, value, cancelled]
    waiting: dict = {}
    for sign, name, value in ops:
        key = (name, value)
        if sign == "+":
            if name == "sb":
                if name in single:
                    if single[name] != value:
                        kb.pop((name, single[name]))
                        kb[key] = True
                        single[name] = value
                    continue
                single[name] = value
            elif key in kb:
                continue
            kb[key] = True
            event = ["+", name, value, False]
            queue.append(event)
            waiting[key] = event
        elif key in kb:
            del kb[key]
            if single.get(name) == value:
                del single[name]
            event = waiting.pop(key, None)
            if event is not None:
                event[3] = True
            else:
                queue.append(["-", name, value, False])
    return [(s, n, v) for s, n, v, cancelled in queue if not cancelled]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.sampled_from("+-"), st.sampled_from(["b", "sb"]), st.integers(0, 2)), max_size=14))
def test_r04_r05_queued_events_match_the_rules_model(ops):
    engine = Engine(VirtualClock(), reporter=lambda d: None)
    engine.handled = []
    atoms = {"b": b, "sb": sb}
    body = [(+atoms[n](v) if sign == "+" else -atoms[n](v)) for sign, n, v in ops]
    with defining(engine):
        g() >> body
        for sign in "+-":
            for name, cls in atoms.items():
                trigger = +cls("X") if sign == "+" else -cls("X")
                trigger >> [log_event(sign, name, "X")]
    engine.achieve(g())
    engine.run(max_cycles=1)  # the body runs: every event it raises waits
    assert [str(e) for e in engine.events()] == [f"{s}{n}({v})" for s, n, v in _queue_model(ops)]
    engine.run(stop_when_idle=True)
    assert engine.handled == _queue_model(ops)
