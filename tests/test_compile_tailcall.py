"""A plan that achieves its own goal last (codegen.tailcall.write_tail_self, docs/compile.md "Tail calls").

Its ``run`` is a loop: when the goal step chooses the same plan again, the
intention is reused and the body's next round runs in the same call. Each
test runs a program unobserved (the loop) and observed (every step through
the engine's named methods, ``_choose``) and asks for the same outcome; none
of them measures time.
"""

from __future__ import annotations

from profeta_lang import Action, Belief, Goal, SingletonBelief, defining
from profeta_lang.core.clock import VirtualClock
from profeta_lang.core.ir import BeliefKind
from profeta_lang.core.kb import KnowledgeBase
from profeta_lang.engine import Engine, RunResult, codegen

LOG: list = []


class rec(Action):
    def execute(self):
        LOG.append(tuple(self._args) if len(self._args) != 1 else self._args[0])


class snap(Action):
    """Records the bindings and the depth of IS its intention runs with."""

    def execute(self):
        head = self._engine.intentions()[-1]
        LOG.append((dict(head.bindings), len(self._engine.intentions())))


class stop_at(Action):
    def execute(self):
        if self._args[0] == self._args[1]:
            self._engine.halt()


class reset(Action):
    """At ``args[0] == 3``: a new KB, of ``c(5)`` and ``s(3)``: its buckets are other objects."""

    def execute(self):
        if self._args[0] == 3:
            kb = KnowledgeBase()
            kb.add("c", (5,))
            kb.add("s", (3,), BeliefKind.SINGLETON)
            self._engine.kb = kb


class g(Goal):
    pass


class other(Goal):
    pass


class c(Belief):
    pass


class item(Belief):
    pass


class s(SingletonBelief):
    pass


def _run(define, observed: bool, *, setup=None, **options):
    LOG.clear()
    reports: list = []
    eng = Engine(VirtualClock(), reporter=reports.append, **options)
    if observed:
        eng.add_observer(lambda event: None)
    with defining(eng):
        define(eng)
    if setup is not None:
        setup(eng)
    outcome = eng.run(stop_when_idle=True)
    return list(LOG), [d.message for d in reports], outcome, eng


def _both(define, **kw):
    unobserved = _run(define, False, **kw)
    observed = _run(define, True, **kw)
    assert unobserved[:3] == observed[:3]
    return unobserved


def test_r07_a_tail_call_to_its_own_plan_is_a_loop_of_one_call_at_constant_depth():
    def define(eng):
        g("N") / (lambda: N < 600) >> [snap(), "M = N + 1", g("M")]  # noqa: F821
        g("N") >> [rec("N")]
        eng.achieve(g(0))

    log, reports, outcome, eng = _both(define)
    assert log[-1] == 600 and reports == [] and outcome is RunResult.IDLE
    assert {depth for _b, depth in log[:-1]} == {1}
    plan = eng._library.compiled()[0]
    assert "while True:" in codegen.plan_source(plan.plan).text()


def test_r07_only_a_plan_achieving_its_own_goal_last_is_a_loop():
    def source(plan_text):
        eng = Engine(VirtualClock())
        with defining(eng):
            plan_text()
        return codegen.plan_source(eng._library.plans[0]).text()

    assert "while True:" not in source(lambda: g("N") >> [other("N"), rec("N")])
    assert "while True:" not in source(lambda: g("N") >> [other("N")])
    assert "while True:" not in source(lambda: g("N") >> [g("N", 1)])  # another arity: another goal
    assert "while True:" in source(lambda: g("N") >> [rec("N"), g("N")])


def test_r13_the_bindings_of_each_round_are_those_of_a_fresh_choice():
    def define(eng):
        g("N") / (c("K") & (lambda: N < 4)) >> [snap(), "M = N + K", snap(), g("M")]  # noqa: F821
        g("N") >> [rec("N")]
        eng.achieve(g(0))
        eng.assert_belief(c(1))

    log = _both(define)[0]
    assert log[:4] == [({"N": 0, "K": 1}, 1), ({"N": 0, "K": 1, "M": 1}, 1),
                       ({"N": 1, "K": 1}, 1), ({"N": 1, "K": 1, "M": 2}, 1)]
    assert list(log[2][0]) == ["N", "K"]  # in binding order, as applies makes them


def test_r13_a_statement_run_over_the_module_gives_each_round_fresh_bindings():
    def define(eng):
        g("N") / (lambda: N < 3) >> ["M = N + 1\nZ = [M]", snap(), "del Z", g("M")]  # noqa: F821
        g("N") >> [rec("N")]
        eng.achieve(g(0))

    log = _both(define)[0]
    assert log == [({"N": 0, "M": 1, "Z": [1]}, 1), ({"N": 1, "M": 2, "Z": [2]}, 1),
                   ({"N": 2, "M": 3, "Z": [3]}, 1), 3]


def test_r07_the_intention_is_popped_before_a_guard_s_own_code_sees_is():
    depths: list = []

    def define(eng):
        def probe(n):
            depths.append(len(eng.intentions()))
            return n < 3

        g("N") / (lambda: probe(N)) >> ["M = N + 1", g("M")]  # noqa: F821
        g("N") >> [rec("N")]
        eng.achieve(g(0))

    _run(define, True)
    seen_observed = list(depths)
    depths.clear()
    assert _run(define, False)[0] == [3]
    assert depths == seen_observed and set(depths[1:]) == {0}


def test_r12_a_guard_that_raises_in_a_round_is_reported_and_the_next_plan_runs():
    def define(eng):
        g("N") / (c("K") & (lambda: N < K)) >> ["M = N + 1", g("M")]  # noqa: F821
        g("N") >> [rec("N")]
        eng.achieve(g(0))
        eng.assert_belief(c(2))
        eng.assert_belief(c("two"))  # an int < str raises: reported, the plan skipped

    log, reports, _outcome, _eng = _both(define)
    assert log == [2]  # at N = 2, K = 2 fails and K = "two" raises
    assert any("guard raised TypeError" in m for m in reports)


def test_r12_a_statement_that_fails_in_a_later_round_fails_the_goal_and_is_reported():
    def define(eng):
        g("N") >> [rec("N"), "M = N + 1", "Z = 1 // (3 - N)", g("M")]
        eng.achieve(g(0))

    log, reports, _outcome, _eng = _both(define)
    assert log == [0, 1, 2, 3]
    assert any("ZeroDivisionError" in m for m in reports)


def test_r16_halt_in_a_round_stops_at_once():
    def define(eng):
        g("N") >> [rec("N"), "M = N + 1", stop_at("M", 5), g("M")]
        eng.achieve(g(0))

    log, _reports, outcome, eng = _both(define)
    assert log == [0, 1, 2, 3, 4] and outcome is RunResult.HALTED
    assert eng.intentions() == []


def test_r18_the_engine_still_looks_up_between_rounds():
    def define(eng):
        g("N") >> ["M = N + 1", g("M")]
        eng.achieve(g(0))

    log, reports, _outcome, eng = _run(define, False, cycle_step_limit=3000)
    assert any("watchdog" in m for m in reports) and eng.intentions() == []


def test_r03_a_belief_with_unhashable_arguments_binds_them_as_asserted():
    def define(eng):
        g("N") / (item("L") & (lambda: N < 2)) >> [rec("L"), "M = N + 1", g("M")]  # noqa: F821
        g("N") / item("L") >> [rec("L")]
        eng.achieve(g(0))
        eng.assert_belief(item([1, 2]))

    log = _both(define)[0]
    assert log == [[1, 2], [1, 2], [1, 2]] and all(type(x) is list for x in log)


def test_r18_a_one_step_body_with_no_context_is_a_loop_too():
    for body in (lambda: g() >> [g()], lambda: g("N") >> [g("N")]):
        def define(eng, body=body):
            body()
            eng.achieve(g() if "N" not in str(eng._library.plans[0].trigger) else g(1))

        _log, reports, _outcome, eng = _run(define, False, cycle_step_limit=2000)
        assert any("watchdog" in m for m in reports) and eng.intentions() == []


def test_r03_buckets_looked_up_in_a_round_before_are_looked_up_again_after_user_code():
    def define(eng):
        g("N") / (c("K") & (lambda: N < K)) >> [reset("N"), "M = N + 1", g("M")]  # noqa: F821
        g("N") >> [rec("N")]
        eng.achieve(g(0))
        eng.assert_belief(c(100))

    assert _both(define)[0] == [5]


def test_r04_a_singleton_updated_in_a_round_is_the_one_the_context_reads_after_user_code():
    def define(eng):
        g() / (s("X") & c("K") & (lambda: X < K)) >> [reset("X"), "Y = X + 1", +s("Y"), g()]  # noqa: F821
        g() / s("X") >> [rec("X")]
        eng.achieve(g())
        eng.assert_belief(s(0))
        eng.assert_belief(c(100))

    log, reports, _outcome, _eng = _both(define, cycle_step_limit=100_000)
    assert log == [5] and reports == []
