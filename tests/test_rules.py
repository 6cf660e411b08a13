"""One test (or more) per rule of docs/semantics.md, named after it."""

from __future__ import annotations

import threading
import time

from conftest import ScriptedSensor

from profeta_lang import (
    Action,
    AsyncSensor,
    Belief,
    Engine,
    Goal,
    Reactor,
    RealClock,
    RunResult,
    SingletonBelief,
    VirtualClock,
    defining,
    fail,
    halt,
    set_stage,
    show_line,
    stage,
    start,
    wait_seconds,
)
from profeta_lang.core.errors import Severity


class b(Belief):
    pass


class c(Belief):
    pass


class d(Belief):
    pass


class s(SingletonBelief):
    pass


class r(Reactor):
    pass


class g(Goal):
    pass


class h(Goal):
    pass


class k(Goal):
    pass


LOG: list = []


class log(Action):
    """Appends its arguments to LOG (as a tuple, or the single value)."""

    def execute(self):
        LOG.append(self.args[0] if len(self.args) == 1 else self.args)


class boom(Action):
    def execute(self):
        raise RuntimeError("boom")


def setup_function():
    LOG.clear()


def run(eng, cycles=50):
    return eng.run(max_cycles=cycles, stop_when_idle=True)


# ---------------------------------------------------------------- R01


def test_r01_cycle_polls_sensors_then_one_event_then_all_intentions(engine):
    order = []

    class probe(ScriptedSensor):
        def sense(self):
            order.append(("poll", engine.cycle))
            return super().sense()

    +b("X") >> [log("X")]
    engine.add_sensor(probe([[b(1), b(2), b(3)]]))
    engine.step()
    # One event per cycle: only b(1) handled in cycle 1, even though three were raised.
    assert LOG == [1]
    engine.step()
    assert LOG == [1, 2]
    engine.step()
    assert LOG == [1, 2, 3]
    assert order == [("poll", 1), ("poll", 2), ("poll", 3)]


def test_r01_sensors_polled_in_order_added(engine):
    seen = []

    class named(ScriptedSensor):
        def __init__(self, name):
            super().__init__([])
            self.name = name

        def sense(self):
            seen.append(self.name)

    for n in "abc":
        engine.add_sensor(named(n))
    engine.step()
    engine.step()
    assert seen == list("abcabc")


def test_r01_intentions_run_to_completion_within_the_cycle(engine):
    +b() >> [log(1), g(), log(3)]
    g() >> [log(2)]
    engine.assert_belief(b())
    engine.step()
    assert LOG == [1, 2, 3]
    assert engine.intentions() == []


# ---------------------------------------------------------------- R02


def test_r02_first_applicable_plan_in_program_order(engine):
    +b("X") / (lambda: X > 10) >> [log("big")]
    +b("X") >> [log("any")]
    +b("X") >> [log("never")]
    engine.assert_belief(b(5))
    engine.assert_belief(b(50))
    run(engine)
    assert LOG == ["any", "big"]


def test_r02_global_and_current_stage_plans_merge_in_program_order(engine):
    stage("one")
    +b("X") >> [log("stage one")]
    stage(None)
    +b("X") >> [log("global")]
    engine.assert_belief(b(1))
    run(engine)
    assert LOG == ["global"]  # stage "one" not entered: its plans are invisible
    LOG.clear()
    engine.set_stage("one")
    engine.retract_belief(b(1))
    engine.assert_belief(b(2))
    run(engine)
    assert LOG == ["stage one"]  # defined first, so chosen first


def test_r02_event_with_no_plan_is_dropped(engine, diags):
    +c() >> [log("c")]
    engine.assert_belief(b(1))
    engine.assert_belief(c())
    run(engine)
    assert LOG == ["c"]
    assert diags == []


# ---------------------------------------------------------------- R03


N_LIMIT = 3


def test_r03_context_backtracks_over_beliefs_oldest_first(engine):
    +b() / (c("X") & d("X")) >> [log("X")]
    for v in (1, 2, 3):
        engine.assert_belief(c(v))
    engine.assert_belief(d(3))
    engine.assert_belief(d(2))
    engine.assert_belief(b())
    run(engine)
    # c(1) has no d(1); c(2) matches d(2): the first solution in c's order wins.
    assert LOG == [2]


def test_r03_guard_sees_bindings_and_module_globals(engine):
    +b("C") / (lambda: C < N_LIMIT) >> [log("small")]
    +b("C") >> [log("large")]
    engine.assert_belief(b(1))
    engine.assert_belief(b(7))
    run(engine)
    assert LOG == ["small", "large"]


def test_r03_guard_first_in_conjunction_and_truthy_values(engine):
    +b("X") / ((lambda: [1]) & c("X")) >> [log("X")]
    engine.assert_belief(c(4))
    engine.assert_belief(b(4))
    run(engine)
    assert LOG == [4]


def test_r03_guard_is_retried_on_backtracking(engine):
    +b() / (c("X") & (lambda: X % 2 == 0)) >> [log("X")]
    for v in (1, 3, 4, 6):
        engine.assert_belief(c(v))
    engine.assert_belief(b())
    run(engine)
    assert LOG == [4]


def test_r03_repeated_variable_matches_equal_values(engine):
    +b("X", "X") >> [log("same")]
    +b("X", "Y") >> [log("diff")]
    engine.assert_belief(b(1, 2))
    engine.assert_belief(b(3, 3))
    run(engine)
    assert LOG == ["diff", "same"]


def test_r03_guard_that_raises_makes_plan_inapplicable(engine, diags):
    +b("X") / (lambda: 1 / X > 0) >> [log("guarded")]
    +b("X") >> [log("fallback")]
    engine.assert_belief(b(0))
    run(engine)
    assert LOG == ["fallback"]
    assert any("guard raised ZeroDivisionError" in m for m in diags.messages())


# ---------------------------------------------------------------- R04


def test_r04_assert_present_belief_changes_nothing(engine):
    +b("X") >> [log("X")]
    engine.assert_belief(b(1))
    run(engine)
    engine.assert_belief(b(1))
    run(engine)
    assert LOG == [1]
    assert len(engine.kb) == 1


def test_r04_singleton_replace_no_event(engine):
    +s("X") >> [log("X")]
    engine.assert_belief(s(1))
    run(engine)
    engine.assert_belief(s(2))
    engine.assert_belief(s(3))
    run(engine)
    assert LOG == [1]  # only the first assertion raises +s
    assert [str(f) for f in engine.kb] == ["s(3)"]


def test_r04_queued_event_keeps_values_after_replacement(engine):
    +s("X") >> [log("X")]
    engine.assert_belief(s(1))
    engine.assert_belief(s(2))  # replaces s(1) before +s(1) is taken
    run(engine)
    assert LOG == [1]
    assert [str(f) for f in engine.kb] == ["s(2)"]


def test_r04_singleton_after_retract_raises_event_again(engine):
    +s("X") >> [log("X")]
    engine.assert_belief(s(1))
    run(engine)
    engine.retract_belief(s(1))
    engine.assert_belief(s(5))
    run(engine)
    assert LOG == [1, 5]


# ---------------------------------------------------------------- R05


def test_r05_retract_removes_and_raises_minus_event(engine):
    -b("X") >> [log("gone", "X")]
    engine.assert_belief(b(1))
    run(engine)
    engine.retract_belief(b(1))
    run(engine)
    assert LOG == [("gone", 1)]
    assert len(engine.kb) == 0


def test_r05_retract_cancels_pending_assert_event(engine):
    +b("X") >> [log("added", "X")]
    -b("X") >> [log("removed", "X")]
    engine.assert_belief(b(1))
    engine.retract_belief(b(1))
    run(engine)
    assert LOG == []  # neither +b(1) nor -b(1) is ever handled
    assert len(engine.kb) == 0


def test_r05_singleton_asserted_again_keeps_its_earlier_event(engine):
    # +s(1) waits; s(1) is replaced by s(2) (no event, R04), s(2) retracted,
    # s(1) asserted again (a second +s(1)). The first +s(1) was never
    # cancelled (only a retract of s(1) would): both are handled.
    g() >> [+s(1), +s(2), -s(2), +s(1)]
    +s("X") >> [log("s", "X")]
    engine.achieve(g())
    run(engine)
    assert LOG == [("s", 1), ("s", 1)]


def test_r05_retract_cancels_the_latest_waiting_event_of_a_singleton(engine):
    g() >> [+s(1), +s(2), -s(2), +s(1), -s(1)]
    +s("X") >> [log("s", "X")]
    engine.achieve(g())
    run(engine)
    assert LOG == [("s", 1)]  # the second +s(1) is cancelled, the first stays
    assert [str(e) for e in engine.events()] == []


def test_r05_retract_absent_belief_does_nothing(engine):
    -b("X") >> [log("X")]
    engine.retract_belief(b(9))
    run(engine)
    assert LOG == []


# ---------------------------------------------------------------- R06


def test_r06_reactor_removed_silently_after_selection(engine):
    +r("X") / r("X") >> [log("seen itself")]  # context still sees the reactor
    -r("X") >> [log("never")]
    engine.assert_belief(r(1))
    run(engine)
    assert LOG == ["seen itself"]
    assert len(engine.kb) == 0


def test_r06_reactor_removed_even_when_no_plan_applies(engine):
    engine.assert_belief(r(1))
    run(engine)
    assert len(engine.kb) == 0


def test_r06_several_reactors_wait_while_events_queued(engine):
    +r("X") >> [log("X")]
    engine.assert_belief(r(1))
    engine.assert_belief(r(2))
    engine.step()  # inputs applied; +r(1) taken
    assert [str(f) for f in engine.kb] == ["r(2)"]
    engine.step()
    assert LOG == [1, 2]
    assert len(engine.kb) == 0


# ---------------------------------------------------------------- R07


def test_r07_tail_goal_does_not_grow_intentions(engine):
    depths = []

    class depth(Action):
        def execute(self):
            depths.append(len(self.engine.intentions()))

    g("N") / (lambda: N < 50) >> [depth(), "M = N + 1", g("M")]
    g("N") >> [log("N")]
    engine.achieve(g(0))
    run(engine)
    assert LOG == [50]
    assert set(depths) == {1}


def test_r07_empty_body_is_popped_with_nothing_run(engine):
    +b() >> []
    engine.assert_belief(b())
    run(engine)
    assert engine.intentions() == []


def test_r07_counting_recursion_constant_depth_large(engine):
    # 20,000 recursive goals would overflow any stack-based scheme.
    g("N") / (lambda: N < 20000) >> ["M = N + 1", g("M")]
    g("N") >> [log("N"), halt()]
    engine.achieve(g(0))
    assert engine.run() is RunResult.HALTED
    assert LOG == [20000]


# ---------------------------------------------------------------- R08


def test_r08_set_stage_asserts_start_and_hides_other_stages(engine):
    +b() >> [set_stage("one")]
    stage("one")
    +start() >> [log("one started"), set_stage("two")]
    +c() >> [log("c in one")]
    stage("two")
    +start() >> [log("two started")]
    engine.assert_belief(b())
    run(engine)
    assert LOG == ["one started", "two started"]
    assert engine.stage == "two"
    engine.assert_belief(c())
    run(engine)
    assert "c in one" not in LOG  # stage one's plans invisible in stage two
    assert len(engine.kb) == 2  # b(), c(); start() consumed


def test_r08_set_stage_with_variable_stage_name(engine):
    +b("S") >> [set_stage("S")]
    stage("dock")
    +start() >> [log("docked")]
    engine.assert_belief(b("dock"))
    run(engine)
    assert LOG == ["docked"]


# ---------------------------------------------------------------- R09


def test_r09_retract_in_body_cancels_intentions_of_that_belief(engine):
    # +b pushes goal h; h's plan retracts b: the +b intention is dropped,
    # the h intention (pushed by it) finishes.
    +b() >> [h(), log("after h: must not run")]
    h() >> [-b(), log("h goes on")]
    engine.assert_belief(b())
    run(engine)
    assert LOG == ["h goes on"]


def test_r09_retracting_own_trigger_runs_to_end(engine):
    +b() >> [-b(), log("still running")]
    engine.assert_belief(b())
    run(engine)
    assert LOG == ["still running"]


def test_r09_absent_belief_cancels_nothing(engine):
    +b() >> [h(), log("b goes on")]
    h() >> [-c(), log("h goes on")]
    engine.assert_belief(b())
    run(engine)
    assert LOG == ["h goes on", "b goes on"]


# ---------------------------------------------------------------- R10


def test_r10_goal_is_a_procedure_call(engine):
    +b() >> [log(1), g(), log(4)]
    g() >> [log(2), h()]
    h() >> [log(3)]
    engine.assert_belief(b())
    run(engine)
    assert LOG == [1, 2, 3, 4]


def test_r10_goal_without_plan_warns_and_goes_on(engine, diags):
    +b() >> [log(1), g(7), log(2)]
    engine.assert_belief(b())
    run(engine)
    assert LOG == [1, 2]
    (w,) = diags
    assert w.severity is Severity.WARNING
    assert "g(7)" in w.message
    assert w.span is not None and w.span.file == __file__


# ---------------------------------------------------------------- R11


def test_r11_drop_goal_pops_to_goal_and_runs_minus_goal_plan(engine):
    +b() >> [g(1), log("after g")]
    g("X") >> [h(), log("rest of g: dropped")]
    h() >> [-g(1), log("rest of h: dropped")]
    -g("X") >> [log("g abandoned", "X")]
    engine.assert_belief(b())
    run(engine)
    assert LOG == [("g abandoned", 1), "after g"]


def test_r11_drop_goal_not_being_achieved_pops_nothing(engine):
    +b() >> [-g(2), log("goes on")]
    -g("X") >> [log("handler", "X")]
    engine.assert_belief(b())
    run(engine)
    assert LOG == [("handler", 2), "goes on"]


# ---------------------------------------------------------------- R12


def test_r12_action_failure_fails_goal_and_caller_goes_on(engine, diags):
    +b() >> [g(), log("caller goes on")]
    g() >> [log("g starts"), boom(), log("never")]
    -g() >> [log("recovering")]
    engine.assert_belief(b())
    run(engine)
    assert LOG == ["g starts", "recovering", "caller goes on"]
    (f,) = [d for d in diags if d.severity is Severity.ERROR]
    assert "action boom raised RuntimeError: boom" in f.message
    assert f.span is not None and f.span.file == __file__


def test_r12_failure_in_tail_position_still_fails_goal(engine):
    +b() >> [g(), log("after")]
    g() >> [boom()]  # popped by R07 before it runs
    -g() >> [log("handled")]
    engine.assert_belief(b())
    run(engine)
    assert LOG == ["handled", "after"]


def test_r12_unhandled_failure_propagates_to_next_goal(engine):
    +b() >> [g(), log("b rest")]
    g() >> [h(), log("g rest")]
    h() >> [fail()]
    -g() >> [log("g failed")]
    engine.assert_belief(b())
    run(engine)
    assert LOG == ["g failed", "b rest"]


def test_r12_no_goal_left_clears_intentions(engine, diags):
    +b() >> [g(), log("b rest")]
    g() >> [fail()]
    +c() >> [log("engine alive")]
    engine.assert_belief(b())
    engine.assert_belief(c())
    run(engine)
    assert LOG == ["engine alive"]
    assert any("fail() called" in m for m in diags.messages())


def test_r12_failure_in_reactive_plan_fails_goal_below(engine):
    +b() >> [g(), log("b rest")]
    g() >> [+c(), k(), log("g rest")]
    k() >> [boom()]
    -k() >> [fail()]  # a -g plan failing fails the goal below it: g
    -g() >> [log("g failed")]
    engine.assert_belief(b())
    run(engine)
    assert LOG == ["g failed", "b rest"]


def test_r12_statement_error_is_failure(engine, diags):
    g() >> ["X = 1 / 0", log("never")]
    -g() >> [log("handled")]
    engine.achieve(g())
    run(engine)
    assert LOG == ["handled"]
    assert any("ZeroDivisionError" in m for m in diags.messages())


# ---------------------------------------------------------------- R13


def test_r13_statement_binds_variables_scratch_names_dropped(engine):
    seen = {}

    class grab(Action):
        def execute(self):
            seen["args"] = self.args

    +b("X") >> ["Y = X * 2; tmp = 5; Z = [i * X for i in range(3)]", grab("X", "Y", "Z")]
    engine.assert_belief(b(3))
    run(engine)
    assert seen["args"] == (3, 6, [0, 3, 6])
    (plan,) = engine.plans
    assert plan.body[0].code is not None  # compiled once, at definition


def test_r13_statement_sees_module_globals(engine):
    +b("X") >> ["Y = X + N_LIMIT", log("Y")]
    engine.assert_belief(b(1))
    run(engine)
    assert LOG == [4]


# ---------------------------------------------------------------- R14


def test_r14_unbound_variable_in_body_is_failure(engine, diags):
    g() >> [log("Unbound")]
    -g() >> [log("handled")]
    engine.achieve(g())
    run(engine)
    assert LOG == ["handled"]
    assert any('unbound variable "Unbound"' in m for m in diags.messages())


def test_r14_anonymous_in_body_is_failure(engine, diags):
    g() >> [log("_")]
    engine.achieve(g())
    run(engine)
    assert LOG == []
    assert any("`_`" in m for m in diags.messages())


def test_r14_bound_values_are_constants_whatever_they_look_like(engine):
    +b("X") >> [+c("X")]
    +c("Y") >> [log("Y")]
    engine.assert_belief(b("Looks_Like_A_Var"))
    run(engine)
    assert LOG == ["Looks_Like_A_Var"]


# ---------------------------------------------------------------- R15


def test_r15_external_input_applied_in_order_before_sensors(engine):
    seen = []

    class watcher(ScriptedSensor):
        def sense(self):
            seen.append(sorted(str(f) for f in self.engine.kb))

    engine.add_sensor(watcher([]))
    engine.assert_belief(b(1))
    engine.assert_belief(b(2))
    engine.retract_belief(b(1))
    engine.step()
    assert seen == [["b(2)"]]


def test_r15_external_goal_enters_event_queue(engine):
    +b() >> [log("b")]
    g() >> [log("g")]
    engine.assert_belief(b())
    engine.achieve(g())
    engine.step()
    assert LOG == ["b"]
    engine.step()
    assert LOG == ["b", "g"]


def test_r15_thread_safe_input_wakes_idle_loop(diags):
    eng = Engine(RealClock(), reporter=diags)
    with defining(eng):
        +b("X") >> [log("X"), halt()]

    def feed():
        time.sleep(0.05)
        eng.assert_belief(b(42))

    t = threading.Thread(target=feed)
    t.start()
    started = time.monotonic()
    result = eng.run(wall_timeout=10)
    t.join()
    assert result is RunResult.HALTED
    assert LOG == [42]
    assert time.monotonic() - started < 5


def test_r15_sensor_exception_reported_engine_goes_on(engine, diags):
    class broken(ScriptedSensor):
        def sense(self):
            raise OSError("lidar unplugged")

    +b() >> [log("alive")]
    engine.add_sensor(broken([]))
    engine.assert_belief(b())
    engine.run(max_cycles=3)
    assert LOG == ["alive"]
    # Reported once (R22: repeats are counted), and the engine went on polling.
    assert sum("lidar unplugged" in m for m in diags.messages()) == 1


def test_r15_async_sensor_polled_at_its_period_on_virtual_time(engine):
    class ticker(AsyncSensor):
        period = 0.5

        def sense(self):
            return r(round(self.engine.clock.now(), 3))

    +r("T") / (lambda: T >= 2) >> [log("T"), halt()]
    +r("T") >> [log("T")]
    engine.add_sensor(ticker())
    assert engine.run(until=10) is RunResult.HALTED
    assert LOG == [0.5, 1.0, 1.5, 2.0]


def test_r15_async_sensor_thread_on_real_clock(diags):
    eng = Engine(RealClock(), reporter=diags)

    class ticker(AsyncSensor):
        period = 0.01

        def __init__(self):
            self.n = 0

        def sense(self):
            self.n += 1
            return r(self.n)

    with defining(eng):
        +r(3) >> [log("third"), halt()]
    eng.add_sensor(ticker())
    assert eng.run(wall_timeout=10) is RunResult.HALTED
    assert LOG == ["third"]


# ---------------------------------------------------------------- R16


def test_r16_halt_stops_at_once(engine):
    +b() >> [log(1), halt(), log("never")]
    +c() >> [log("never either")]
    engine.assert_belief(b())
    engine.assert_belief(c())
    assert engine.run() is RunResult.HALTED
    assert LOG == [1]


def test_r16_idle_with_sensors_sleeps_poll_period(engine):
    engine.poll_period = 0.25
    engine.add_sensor(ScriptedSensor([]))
    engine.run(max_cycles=5)
    assert abs(engine.clock.now() - 1.25) < 1e-9


def test_r16_input_handled_already_does_not_cut_an_idle_wait_short(engine):
    # Input wakes the engine; once it has been applied, the next idle wait
    # must still sleep out its polling period (no extra cycle at the same time).
    engine.poll_period = 0.25
    polled = []

    class clocked(ScriptedSensor):
        def sense(self):
            polled.append(engine.clock.now())

    engine.add_sensor(clocked([]))
    +b("X") >> [log("X")]
    for stop_when_idle in (False, True):
        polled.clear()
        start = engine.clock.now()
        engine.assert_belief(b(len(LOG)))
        engine.run(max_cycles=3, stop_when_idle=stop_when_idle)
        assert [round(t - start, 9) for t in polled] == [0.0, 0.25, 0.5]
    assert LOG == [0, 1]


def test_r16_stop_from_another_thread(diags):
    eng = Engine(RealClock(), reporter=diags)
    threading.Timer(0.05, eng.stop).start()
    assert eng.run(wall_timeout=10) is RunResult.STOPPED


def test_r16_limits_and_quiescence(engine):
    +b("X") >> [log("X")]
    engine.assert_belief(b(1))
    assert engine.run(stop_when_idle=True) is RunResult.IDLE
    assert engine.run(max_cycles=3) is RunResult.CYCLE_LIMIT
    assert engine.run(until=engine.clock.now() + 5) is RunResult.TIME_LIMIT
    assert LOG == [1]


def test_r16_wait_seconds_uses_engine_clock(engine):
    +b() >> [wait_seconds(30), log("done"), halt()]
    engine.assert_belief(b())
    started = time.monotonic()
    assert engine.run() is RunResult.HALTED
    assert engine.clock.now() >= 30
    assert time.monotonic() - started < 5
    assert LOG == ["done"]
