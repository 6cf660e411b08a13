"""Intentions that wait (R24), awaited actions (R25) and exact virtual time (R28); timer names checked (R17).

Each test is named after its rule (docs/semantics.md). The programs are
robots' missions in miniature: go to a waypoint and wait for the belief that
says it arrived, within a limit; wait out a pause while the sensors go on;
run a long action and go on when it ends.
"""

from __future__ import annotations

import threading
import time

import pytest
from conftest import Diagnostics, ScriptedSensor

from profeta_lang import (
    Action,
    AsyncAction,
    Belief,
    Engine,
    Goal,
    Reactor,
    RealClock,
    RunResult,
    SingletonBelief,
    VirtualClock,
    defining,
    every,
    halt,
    wait,
)
from profeta_lang.core.trace import TraceKind
from profeta_lang.pfa import compile_text

LOG: list = []


@pytest.fixture(autouse=True)
def _clear_log():
    LOG.clear()
    MOTORS.clear()
    yield
    LOG.clear()


class log(Action):
    """Appends (time, its arguments) to LOG."""

    def execute(self):
        LOG.append((self.engine.clock.now(),) + tuple(self.args))


class arrived(Reactor):
    pass


class obstacle(Reactor):
    pass


class tick(Reactor):
    pass


class battery(SingletonBelief):
    pass


class go(Goal):
    pass


class mission(Goal):
    pass


MOTORS: list = []


class drive(AsyncAction):
    """Drives to a waypoint; on the real clock it takes a while. ``cancel()`` stops it."""

    seconds = 0.0
    fails = False

    def execute(self):
        MOTORS.append(("start", self[0]))
        deadline = time.monotonic() + self.seconds
        while time.monotonic() < deadline and not getattr(self, "stopped", False):
            time.sleep(0.005)
        if getattr(self, "stopped", False):
            return  # cancelled: a thread left over from one test must not write into the next one's MOTORS
        if self.fails:
            raise RuntimeError(f"blocked on the way to {self[0]}")
        MOTORS.append(("done", self[0]))

    def cancel(self):
        self.stopped = True
        MOTORS.append(("cancel", self[0]))


def _engine(clock=None) -> tuple[Engine, Diagnostics]:
    diags = Diagnostics()
    return Engine(clock or VirtualClock(), reporter=diags), diags


# ---------------------------------------------------------------- R24 intentions that wait


def test_r24_a_wait_suspends_one_intention_while_sensors_and_events_go_on():
    eng, _ = _engine()
    sensor = ScriptedSensor([None, obstacle(), None, None, arrived("c8")])
    eng.add_sensor(sensor)
    with defining(eng):
        go("W") >> [log("going", "W"), wait(+arrived("W"), 30), log("there", "W")]
        +obstacle() >> [log("obstacle")]
    eng.achieve(go("c8"))
    eng.run(max_cycles=10)
    assert [entry[1:] for entry in LOG] == [("going", "c8"), ("obstacle",), ("there", "c8")]
    assert sensor.polls >= 5  # polled every cycle while the intention waited
    assert eng.waiting() == [] and eng.intentions() == []


def test_r24_the_matching_event_resumes_it_with_its_bindings():
    eng, _ = _engine()
    with defining(eng):
        go() >> [wait(+arrived("W")), log("at", "W"), wait(+arrived("W")), log("again at", "W")]
    eng.achieve(go())
    eng.run(max_cycles=3)
    eng.assert_belief(arrived("c8"))
    eng.run(max_cycles=3)
    eng.assert_belief(arrived("c9"))  # W is bound to c8 now: this one does not match
    eng.assert_belief(arrived("c8"))
    eng.run(max_cycles=6)
    assert [entry[1:] for entry in LOG] == [("at", "c8"), ("again at", "c8")]
    waiting = eng.waiting()
    assert waiting == []


def test_r24_a_wait_past_its_limit_fails_the_goal_and_its_failure_plan_runs():
    eng, diags = _engine()
    with defining(eng):
        mission() >> [go("c8"), log("next")]
        go("W") >> [wait(+arrived("W"), 30), log("there")]
        -go("W") >> [log("gave up on", "W")]
    eng.achieve(mission())
    eng.run(until=100)
    assert LOG == [(30.0, "gave up on", "c8"), (30.0, "next")]  # the caller goes on after the goal (R12)
    failure = next(d for d in diags if "timed out" in d.message)
    assert failure.message == 'timed out after 30 s waiting for +arrived("c8"); goal go("c8") fails'
    assert failure.handled


def test_r24_wait_seconds_lets_time_pass_for_this_intention_only():
    eng, _ = _engine()
    eng.add_sensor(ScriptedSensor([]))
    with defining(eng):
        go("W") >> [log("start", "W"), wait(2.5), log("end", "W")]
    eng.achieve(go("a"))
    eng.achieve(go("b"))
    eng.run(until=10)
    # Both wait at once: b starts while a waits, and each ends 2.5 s after its start.
    starts = {e[2]: e[0] for e in LOG if e[1] == "start"}
    ends = {e[2]: e[0] for e in LOG if e[1] == "end"}
    assert ends["a"] - starts["a"] == 2.5 and ends["b"] - starts["b"] == 2.5
    assert starts["b"] < ends["a"]


def test_r24_ready_intentions_run_after_the_cycles_own_in_the_order_their_waits_ended():
    eng, _ = _engine()
    with defining(eng):
        go("W") >> [log("waits", "W"), wait(+arrived("X")), log("woken", "W", "X")]
        +arrived("X") >> [log("plan for", "X")]
    eng.achieve(go("first"))
    eng.achieve(go("second"))
    eng.run(max_cycles=4)
    eng.assert_belief(arrived("c8"))
    eng.run(max_cycles=2)
    assert [e[1:] for e in LOG] == [("waits", "first"), ("waits", "second"), ("plan for", "c8"),
                                    ("woken", "first", "c8"), ("woken", "second", "c8")]


def test_r24_minus_goal_drops_a_waiting_intention_and_its_failure_plan_runs():
    eng, _ = _engine()
    with defining(eng):
        mission() >> [go("c8"), log("after go")]
        go("W") >> [wait(+arrived("W")), log("there")]
        -go("W") >> [log("dropped", "W")]
        +obstacle() >> [-go("c8")]
    eng.achieve(mission())
    eng.run(max_cycles=3)
    assert len(eng.waiting()) == 1
    eng.assert_belief(obstacle())
    eng.run(max_cycles=3)
    assert [e[1:] for e in LOG] == [("dropped", "c8"), ("after go",)]
    assert eng.waiting() == []


def test_r24_a_bad_time_is_a_failure_when_it_runs_and_a_check_error_when_written():
    eng, diags = _engine()
    with defining(eng):
        go("T") >> [wait("T"), log("waited")]
    eng.achieve(go(-3))
    eng.run(max_cycles=3)
    assert LOG == []
    assert any("wait needs a positive number of seconds, got -3" in m for m in diags.messages())
    with pytest.raises(ValueError, match="positive number of seconds"):
        wait(0)
    result = compile_text('goal g/0\nreactor r/0\ng() >> [ wait(+r(), 0), wait("x") ]\n', "bad.pfa")
    errors = [(d.span.line, d.span.column, d.message) for d in result.diagnostics]
    assert (3, 21, "the limit of `wait` needs a positive number of seconds, not 0") in errors
    assert any("`wait` needs a positive number of seconds, not 'x'" in e[2] for e in errors)


def test_r24_profeta_check_knows_a_wait_pattern_binds_and_an_awaited_action_uses(tmp_path):
    (tmp_path / "binds_robot.py").write_text(
        "from profeta_lang import AsyncAction\n\nclass go_to(AsyncAction):\n    def execute(self):\n        pass\n",
        encoding="utf-8")
    text = ('from binds_robot import go_to\ngoal g/0\nreactor arrived/1, r/0\n'
            'g() >> [ wait(+arrived("W"), 5), show_line("at", "W"), wait(go_to("Q")), wait(+r(), "T") ]\n')
    path = tmp_path / "binds.pfa"
    path.write_text(text, encoding="utf-8")
    found = [(d.span.line, d.span.column, d.message) for d in compile_text(text, str(path)).diagnostics]
    assert (4, 67, 'variable "Q" is used here, but nothing before it binds it') in found
    assert (4, 85, 'variable "T" is used here, but nothing before it binds it') in found
    assert not any('"W"' in message for _, _, message in found)


def test_r24_an_intention_that_waits_keeps_an_engine_from_idling_only_while_its_limit_runs():
    eng, _ = _engine()
    with defining(eng):
        go("W") >> [wait(+arrived("W"), 5), log("there")]
        -go("W") >> [log("late")]
        mission() >> [wait(+arrived("nowhere")), log("never")]
    eng.achieve(go("c8"))
    assert eng.run(stop_when_idle=True) is RunResult.IDLE
    assert eng.clock.now() == 5.0 and [e[1:] for e in LOG] == [("late",)]
    eng.achieve(mission())  # no limit: only input could end it, so the engine is idle while it waits
    assert eng.run(stop_when_idle=True) is RunResult.IDLE
    assert [w.waiting_for for w in eng.waiting()] == ['+arrived("nowhere")']


def test_r24_the_trace_shows_the_wait_and_the_resume():
    eng, _ = _engine()
    events = []
    eng.add_observer(events.append)
    with defining(eng):
        go("W") >> [wait(+arrived("W"), 30), log("there")]
    eng.achieve(go("c8"))
    eng.run(max_cycles=2)
    eng.assert_belief(arrived("c8"))
    eng.run(max_cycles=2)
    kinds = [(e.kind, e.data.get("waiting_for"), e.data.get("reason")) for e in events
             if e.kind in (TraceKind.WAIT, TraceKind.RESUME)]
    assert kinds == [(TraceKind.WAIT, '+arrived("c8")', None), (TraceKind.RESUME, '+arrived("c8")', "event")]
    from profeta_lang.views.trace import event_record, text_lines

    lines = [line for e in events if e.kind in (TraceKind.WAIT, TraceKind.RESUME) for line in text_lines(event_record(e))]
    assert lines == ['  wait  +arrived("c8") (until t=30)', '  wake  +arrived("c8") (the event came)']


def test_r24_the_same_program_in_both_front_ends_gives_the_same_trace():
    from profeta_lang.views.trace import event_record

    text = (
        "goal go/1\nreactor arrived/1\n"
        'go("W") >> [ wait(+arrived("W"), 30), wait(1.5), show_line("at", "W") ]\n'
        '-go("W") >> [ show_line("late", "W") ]\n'
    )
    result = compile_text(text, "same.pfa")
    assert result.program is not None, result.diagnostics

    def trace(load) -> list:
        eng, _ = _engine()
        records = []
        eng.add_observer(lambda ev: records.append(event_record(ev)))
        load(eng)
        eng.achieve(go("c8"))
        eng.run(max_cycles=3)
        eng.assert_belief(arrived("c8"))
        eng.run(until=10)
        eng.achieve(go("c9"))
        eng.run(until=50)
        return [{k: v for k, v in r.items() if k not in ("at",)} for r in records]

    def dsl(eng):
        from profeta_lang import show_line

        with defining(eng):
            go("W") >> [wait(+arrived("W"), 30), wait(1.5), show_line("at", "W")]
            -go("W") >> [show_line("late", "W")]

    assert trace(lambda eng: eng.load(result.program)) == trace(dsl)


# ---------------------------------------------------------------- R25 awaited actions


@pytest.mark.parametrize("clock", ["virtual", "real"])
def test_r25_an_awaited_action_resumes_the_intention_when_it_ends(clock):
    eng, _ = _engine(VirtualClock() if clock == "virtual" else RealClock())
    drive.seconds = 0.0 if clock == "virtual" else 0.2
    drive.fails = False
    with defining(eng):
        go("W") >> [log("driving", "W"), wait(drive("W"), 30), log("arrived", "W"), halt()]
    eng.achieve(go("c8"))
    assert eng.run(wall_timeout=10) is RunResult.HALTED
    assert [e[1:] for e in LOG] == [("driving", "c8"), ("arrived", "c8")]
    assert MOTORS == [("start", "c8"), ("done", "c8")]
    if clock == "real":
        assert LOG[1][0] - LOG[0][0] >= 0.2  # the intention waited for the action's end


def test_r25_an_awaited_action_that_raises_fails_the_goal_with_its_error():
    eng, diags = _engine()
    drive.seconds, drive.fails = 0.0, True
    with defining(eng):
        mission() >> [go("c8"), log("after")]
        go("W") >> [wait(drive("W")), log("never")]
        -go("W") >> [log("failed", "W")]
    eng.achieve(mission())
    eng.run(max_cycles=5)
    drive.fails = False
    assert [e[1:] for e in LOG] == [("failed", "c8"), ("after",)]
    failure = next(d for d in diags if "blocked" in d.message)
    assert failure.message == 'drive("c8") raised RuntimeError: blocked on the way to c8; goal go("c8") fails'
    assert not any("action_failed" in m for m in diags.messages())  # not R19's reactor: the plan awaited it


def test_r25_dropping_the_goal_cancels_the_awaited_action():
    eng, _ = _engine(RealClock())
    drive.seconds, drive.fails = 5.0, False
    with defining(eng):
        go("W") >> [wait(drive("W")), log("arrived")]
        -go("W") >> [log("dropped", "W"), halt()]
        +obstacle() >> [-go("c8")]
    eng.achieve(go("c8"))
    threading.Timer(0.2, lambda: eng.assert_belief(obstacle())).start()
    started = time.monotonic()
    assert eng.run(wall_timeout=10) is RunResult.HALTED
    assert time.monotonic() - started < 3
    assert [e[1:] for e in LOG] == [("dropped", "c8")]
    deadline = time.monotonic() + 2
    while ("cancel", "c8") not in MOTORS and time.monotonic() < deadline:
        time.sleep(0.01)
    assert MOTORS[:2] == [("start", "c8"), ("cancel", "c8")]
    drive.seconds = 0.0


def test_r25_a_timeout_cancels_the_action_and_fails_the_goal():
    eng, diags = _engine(RealClock())
    drive.seconds, drive.fails = 5.0, False
    with defining(eng):
        go("W") >> [wait(drive("W"), 0.2), log("arrived")]
        -go("W") >> [log("late", "W"), halt()]
    eng.achieve(go("c8"))
    assert eng.run(wall_timeout=10) is RunResult.HALTED
    drive.seconds = 0.0
    assert [e[1:] for e in LOG] == [("late", "c8")]
    assert ("cancel", "c8") in MOTORS
    assert any(m.startswith('timed out after 0.2 s waiting for drive("c8") (the action was cancelled)')
               for m in diags.messages())


def test_r25_an_action_not_awaited_still_goes_on_at_once():
    eng, _ = _engine()
    drive.seconds, drive.fails = 0.0, False
    with defining(eng):
        go("W") >> [drive("W"), log("went on")]
    eng.achieve(go("c8"))
    eng.run(max_cycles=2)
    assert [e[1:] for e in LOG] == [("went on",)] and MOTORS == [("start", "c8"), ("done", "c8")]
    with pytest.raises(TypeError, match="not an AsyncAction"):
        wait(log("x"))


# ---------------------------------------------------------------- R28 exact virtual time


def test_r28_fifty_polls_of_a_tenth_read_five_seconds():
    eng = Engine(VirtualClock(), poll_period=0.1)
    for _ in range(50):
        eng.step()
    assert eng.clock.now() == 5.0
    clock = VirtualClock()
    for _ in range(3):
        clock.sleep(0.1)
    assert clock.now() == 0.3 and repr(clock.now()) == "0.3"


def test_r28_timers_and_waits_land_on_the_grid():
    eng, _ = _engine()
    with defining(eng):
        mission() >> [every(0.1, "tick")]
        +tick() >> [log("tick")]
        go() >> [wait(0.7), log("waited"), wait(+arrived("x"), 0.3)]
        -go() >> [log("late"), halt()]
    eng.achieve(mission())
    eng.achieve(go())
    eng.run(until=5)
    ticks = [entry[0] for entry in LOG if entry[1] == "tick"]
    assert ticks == [round(0.1 * n, 10) for n in range(1, 11)]
    assert [entry[0] for entry in LOG if entry[1] != "tick"] == [0.7, 1.0]


def test_r28_a_recording_keeps_the_times_exact(tmp_path):
    import io

    from profeta_lang.replay import Recorder, load_recording

    eng = Engine(VirtualClock(), poll_period=0.1, reporter=Diagnostics())
    out = io.StringIO()
    rec = Recorder(out, eng)
    eng.add_observer(rec)
    eng.add_sensor(ScriptedSensor([None] * 30))
    for _ in range(30):
        eng.step()
    rec.close()
    path = tmp_path / "r.jsonl"
    path.write_text(out.getvalue())
    times = list(load_recording(str(path)).times.values())
    assert times[-1] == 2.9 and all(repr(t) == repr(round(t, 9)) for t in times)


def test_r28_the_pytest_plugin_reads_exact_times(tmp_path):
    from profeta_lang.testing import run_program, stage

    program = tmp_path / "poll.pfa"
    program.write_text(
        "goal main/0\nreactor go_on/0\noption virtual_time = True\noption poll_period = 0.1\n"
        'main() >> [ after(5, "go_on") ]\n+go_on() >> [ set_stage("later"), halt() ]\n'
        'stage("later")\n+start() >> [ nop() ]\nachieve main()\n'
    )
    run = run_program(str(program))
    assert run.first(stage("later")) == 5.0


# ---------------------------------------------------------------- R17: what timers assert is declared


def test_r17_profeta_check_finds_a_misspelled_timer_name():
    result = compile_text(
        'goal g/0, main/0\nreactor clear/0, beat/1\n'
        'main() >> [ after(1.5, "claer"), every(2, "beat"), cancel_timer("main"), after(1, "clear") ]\n',
        "timers.pfa",
    )
    messages = {d.message: d.hint for d in result.diagnostics}
    assert messages['`after` names "claer", which is no declared reactor: the timer would assert a belief no plan '
                    'can react to'] == "did you mean `clear`?"
    assert '`every` asserts beat with 0 arguments, but it takes 1' in messages
    assert '`cancel_timer` names "main", which is a goal: a timer asserts a belief (a reactor)' in messages
    assert len(result.diagnostics) == 3


def test_r24_a_recorded_run_with_waits_replays_the_same_decisions(tmp_path):
    import io

    from profeta_lang import PlanCollector
    from profeta_lang.replay import Recorder, load_recording, prepare_replay, replay

    def program(target):
        with defining(target):
            mission() >> [go("c8"), go("c9"), log("done"), halt()]
            go("W") >> [wait(+arrived("W"), 0.5), log("at", "W")]
            -go("W") >> [log("late", "W")]

    eng, _ = _engine(RealClock())
    program(eng)
    out = io.StringIO()
    rec = Recorder(out, eng)
    eng.add_observer(rec)
    eng.achieve(mission())
    threading.Timer(0.1, lambda: eng.assert_belief(arrived("c8"))).start()
    assert eng.run(wall_timeout=10) is RunResult.HALTED
    rec.close()
    recorded = [e[1:] for e in LOG]
    assert recorded == [("at", "c8"), ("late", "c9"), ("done",)]
    path = tmp_path / "waits.jsonl"
    path.write_text(out.getvalue())
    LOG.clear()
    collector = PlanCollector()
    program(collector)
    again, _ = _engine()
    prepare_replay(again, collector.program(), load_recording(str(path)))
    assert replay(again, load_recording(str(path)))
    assert [e[1:] for e in LOG] == recorded
