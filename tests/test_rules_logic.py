"""R26 (`not` and `|` in contexts) and R27 (rules): their meaning, order and errors, in the Python DSL and the engine.

The `.pfa` front end's side (the same IR and trace, its checks, its tools) is tests/test_pfa_logic.py.
"""

from __future__ import annotations

import itertools
import sys

import pytest

from profeta_lang import (
    Action,
    Belief,
    Engine,
    Goal,
    PlanCollector,
    Reactor,
    Rule,
    VirtualClock,
    defining,
    rule,
)
from profeta_lang.core import ir
from profeta_lang.core.errors import SemanticError, Severity
from profeta_lang.core.terms import Var
from profeta_lang.engine import rules as engine_rules
from profeta_lang.engine.codegen.tailcall import tail_self_call


class edge(Belief):
    pass


class reserved(Belief):
    pass


class at(Belief):
    pass


class blocked(Belief):
    pass


class charging(Reactor):
    pass


class go(Reactor):
    pass


class b(Belief):
    pass


class c(Belief):
    pass


class d(Belief):
    pass


class reachable(Rule):
    pass


class loop(Rule):
    pass


class linked(Belief, Rule):
    """A belief whose queries are rule queries (a name both a belief and a rule, R27)."""


class main(Goal):
    pass


class count(Goal):
    pass


LOG: list = []


class log(Action):
    def execute(self):
        LOG.append(self.args[0] if len(self.args) == 1 else tuple(self.args))


def setup_function():
    LOG.clear()


def _engine(diags: list | None = None) -> Engine:
    return Engine(VirtualClock(), reporter=(diags.append if diags is not None else (lambda d: None)))


def _run(eng: Engine, cycles: int = 200) -> None:
    eng.run(max_cycles=cycles, stop_when_idle=True, wall_timeout=20)


def _trace(eng: Engine) -> list:
    out = []

    def observe(event):
        data = {k: str(v) if not hasattr(v, "message") else v.message for k, v in event.data.items() if k != "bindings"}
        out.append((event.kind.value, event.cycle, tuple(sorted(data.items()))))

    eng.add_observer(observe)
    return out


# ---------------------------------------------------------------- R26: not and |


def test_r26_not_holds_when_its_conjunction_has_no_solution_and_binds_nothing():
    eng = _engine()
    with defining(eng):
        +go() / (b("X") & ~reserved("X")) >> [log("X")]
    for x in ("p1", "p2", "p3"):
        eng.kb.add("b", (x,))
    eng.kb.add("reserved", ("p1",))
    eng.kb.add("reserved", ("p2",))
    eng.assert_belief(go())
    _run(eng)
    assert LOG == ["p3"]  # backtracked past the reserved ones, oldest first (R03)
    plan = eng.plans[0]
    assert plan.context[1] == ir.Not((ir.BeliefQuery(ir.Atom("reserved", (Var("X"),))),))
    assert engine_rules.surely_binds(plan.context[1:]) == []


def test_r26_not_of_a_conjunction_and_a_join_inside_it():
    eng = _engine()
    with defining(eng):
        # no edge from X to a blocked place: Y is the conjunction's own, a join inside the not
        +go() / (at("X") & ~(edge("X", "Y") & blocked("Y"))) >> [log("X")]
    for place in ("a", "b", "c"):
        eng.kb.add("at", (place,))
    eng.kb.add("edge", ("a", "x"))
    eng.kb.add("edge", ("b", "y"))
    eng.kb.add("blocked", ("x",))
    eng.assert_belief(go())
    _run(eng)
    assert LOG == ["b"]


def test_r26_or_tries_each_alternative_in_order_and_later_conditions_backtrack_into_it():
    eng = _engine()
    with defining(eng):
        # the first alternative's solutions first, then the second's; the guard after the | picks
        +go() / ((b("X") | c("X")) & (lambda: X > 2)) >> [log("X")]  # noqa: F821
        +go() >> [log("none")]
    for x in (1, 2):
        eng.kb.add("b", (x,))
    for x in (0, 5, 7):
        eng.kb.add("c", (x,))
    eng.assert_belief(go())
    _run(eng)
    assert LOG == [5]
    order = [s["X"] for s in engine_rules.solve(eng.kb, eng.plans[0].context[:1], {})]
    assert order == [1, 2, 0, 5, 7]


def test_r26_or_binds_what_every_alternative_binds():
    eng = _engine()
    with defining(eng):
        # Y: only the first alternative binds it, so the body does not see it (a body step with it would fail, R14)
        +go() / (b("X") & c("Y") | d("X")) >> [log("X"), "Seen = 'Y' in dir()", log("Seen")]
    eng.kb.add("d", (9,))
    eng.assert_belief(go())
    _run(eng)
    assert LOG == [9, False]
    item = eng.plans[0].context[0]
    assert type(item) is ir.Or and engine_rules.surely_binds((item,)) == ["X"]
    solutions = list(engine_rules.solve(eng.kb, (item,), {}))
    assert solutions == [{"X": 9}]
    eng.kb.add("b", (1,))
    eng.kb.add("c", (2,))
    assert list(engine_rules.solve(eng.kb, (item,), {})) == [{"X": 1}, {"X": 9}]  # Y stays inside its alternative


def test_r26_guards_mix_with_not_and_or_and_see_the_bindings():
    eng = _engine()
    with defining(eng):
        +go() / (b("X") & ~(c("Y") & (lambda: Y == X * 10)) & ((lambda: X > 1) | d("X"))) >> [log("X")]  # noqa: F821
    for x in (1, 2, 3):
        eng.kb.add("b", (x,))
    eng.kb.add("c", (20,))
    eng.kb.add("d", (1,))
    eng.assert_belief(go())
    _run(eng)
    assert LOG == [1]  # 1: no c(10), and d(1); 2: c(20) exists; 3 would come next
    LOG.clear()
    eng.kb.remove("d", (1,))
    eng.assert_belief(go())
    _run(eng)
    assert LOG == [3]


def test_r26_a_guard_that_raises_inside_not_makes_the_plan_inapplicable():
    diags: list = []
    eng = _engine(diags)
    with defining(eng):
        +go() / ~(b("_") & (lambda: 1 / 0)) >> [log("first")]  # (Python's ~ takes no lambda: negate inside it)
        +go() >> [log("second")]
    eng.kb.add("b", (1,))
    eng.assert_belief(go())
    _run(eng)
    assert LOG == ["second"]
    assert any("guard raised ZeroDivisionError" in d.message for d in diags)


def test_r26_a_tail_call_with_not_or_rule_queries_takes_the_general_path():
    eng = _engine()
    with defining(eng):
        count("N") / (~b("N") & ((lambda: N < 3000) | c("N"))) >> ["M = N + 1", count("M")]  # noqa: F821
        count("N") >> [log("N")]
    eng.kb.add("c", (3000,))
    eng.kb.add("b", (3001,))
    assert not tail_self_call(eng.plans[0])
    eng.achieve(count(0))
    _run(eng, 10)
    assert LOG == [3001]  # R07: in constant depth, through the engine's goal step


# ---------------------------------------------------------------- R27: rules


def _graph(eng: Engine, edges) -> None:
    for a, z in edges:
        eng.kb.add("edge", (a, z))


def _reachable_rules() -> None:
    rule(reachable("A", "B"), edge("A", "B"))
    rule(reachable("A", "B"), edge("A", "C") & reachable("C", "B"))


def test_r27_a_rule_query_yields_the_beliefs_first_then_each_rules_solutions_in_order():
    eng = _engine()
    with defining(eng):
        rule(linked("A", "B"), edge("A", "B"))
        rule(linked("A", "B"), edge("B", "A"))
        +go() / linked("x", "Y") >> [log("Y")]
    eng.kb.add("linked", ("x", "kb"))  # a belief of the rule's name (the class is both)
    _graph(eng, [("x", "fwd"), ("back", "x")])
    order = [s["Y"] for s in engine_rules.solve(eng.kb, eng.plans[0].context, {})]
    assert order == ["kb", "fwd", "back"]
    eng.assert_belief(go())
    _run(eng)
    assert LOG == ["kb"]
    assert [str(r) for r in eng.rules] == ['rule linked("A", "B") :- edge("A", "B")',
                                           'rule linked("A", "B") :- edge("B", "A")']


def test_r27_a_recursive_rule_backtracks_over_every_solution():
    eng = _engine()
    with defining(eng):
        _reachable_rules()
        +go() / (reachable("a", "Z") & (lambda: Z == "d")) >> [log("Z")]  # noqa: F821
    _graph(eng, [("a", "b"), ("b", "c"), ("a", "c"), ("c", "d")])
    solutions = [s["Z"] for s in engine_rules.solve(eng.kb, (ir.RuleQuery(ir.Atom("reachable", ("a", Var("Z")))),), {})]
    # depth first, program order: a's edges, then through b, then through c
    assert solutions == ["b", "c", "c", "d", "d"]
    eng.assert_belief(go())
    _run(eng)
    assert LOG == ["d"]


def test_r27_rule_queries_with_constants_repeated_variables_and_under_not():
    eng = _engine()
    with defining(eng):
        _reachable_rules()
        +go() / (at("X") & ~reachable("X", "X")) >> [log("X")]  # no cycle through X
    _graph(eng, [("a", "b"), ("b", "a"), ("c", "d")])
    for place in ("a", "c"):
        eng.kb.add("at", (place,))
    query = (ir.RuleQuery(ir.Atom("reachable", (Var("X"), Var("X")))),)
    # (the first two: depth first, the search goes round the cycle a-b for ever, as a Prolog query would)
    assert [s["X"] for s in itertools.islice(engine_rules.solve(eng.kb, query, {}), 2)] == ["a", "a"]
    assert engine_rules.holds(eng.kb, (ir.RuleQuery(ir.Atom("reachable", ("c", "d"))),), {})
    eng.assert_belief(go())
    _run(eng)
    assert LOG == ["c"]


def test_r27_rules_raise_no_events():
    eng = _engine()
    trace = _trace(eng)
    with defining(eng):
        _reachable_rules()
        +go() / reachable("a", "Z") >> [log("Z")]
    _graph(eng, [("a", "b")])
    before = len(eng.kb)
    eng.assert_belief(go())
    _run(eng)
    assert LOG == ["b"] and len(eng.kb) == before
    beliefs = [t for t in trace if t[0].startswith("belief")]
    assert [dict(t[2]).get("fact") for t in beliefs] == ["go()", "go()"]  # go() in, then out (R06): nothing else


def test_r27_a_rule_that_recurses_without_end_is_reported_at_the_rule_and_the_engine_goes_on(monkeypatch):
    monkeypatch.setattr(engine_rules, "MAX_RULE_DEPTH", 500)
    diags: list = []
    eng = _engine(diags)
    with defining(eng):
        rule(loop("A"), loop("A"))
        +go() / loop("X") >> [log("never")]
        +go() >> [log("next plan")]
    where = eng.rules[0].span
    eng.assert_belief(go())
    _run(eng)
    assert LOG == ["next plan"]
    [report] = [d for d in diags if d.severity is Severity.ERROR]
    assert report.message == "rule `loop/1` went 500 calls deep: it calls itself without end; plan skipped"
    assert report.span == where and report.span.file == __file__
    assert "base case" in report.hint and f"the plan at {eng.plans[0].span}" in report.hint


def test_r27_recursion_deeper_than_pythons_limit_is_no_recursion_error():
    eng = _engine()
    with defining(eng):
        _reachable_rules()
        +go() / reachable(0, 5000) >> [log("far")]
    _graph(eng, [(i, i + 1) for i in range(5000)])
    assert 5000 > sys.getrecursionlimit()
    eng.assert_belief(go())
    _run(eng)
    assert LOG == ["far"]


def test_r27_a_rules_head_takes_variables_each_bound_by_its_body():
    collector = PlanCollector()
    with defining(collector), pytest.raises(SemanticError, match=r'"a" in `reachable\("a", "B"\)` is a constant') as bad:
        rule(reachable("a", "B"), edge("a", "B"))
    assert bad.value.span.file == __file__
    with defining(collector), pytest.raises(SemanticError, match=r'the variable "B" of the rule\'s head'):
        rule(reachable("A", "B"), edge("A", "C") & ~blocked("B"))
    with defining(collector), pytest.raises(TypeError, match="Rule class"):
        rule(edge("A", "B"), edge("B", "A"))
    with pytest.raises(TypeError, match="rules are not asserted"):
        +reachable("a", "b")
    assert collector.rules == []
