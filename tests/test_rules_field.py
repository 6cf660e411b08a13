"""The rules a robot in the field needs (docs/semantics.md R17-R22), and the field faults of R12/R15.

Timers (R17), the watchdog (R18), AsyncAction failures (R19), lifecycle
hooks (R20), stopping (R21) and failing sensors (R22); each test is named
after its rule. Signals and exits are tested in subprocesses in
tests/test_field.py.
"""

from __future__ import annotations

import gc
import threading
import time

import pytest
from conftest import Diagnostics, ScriptedSensor

from profeta_lang import (
    Action,
    AsyncAction,
    AsyncSensor,
    Belief,
    Engine,
    Goal,
    Reactor,
    RealClock,
    RunResult,
    Sensor,
    VirtualClock,
    action_failed,
    after,
    cancel_timer,
    defining,
    every,
    halt,
    sensor_failing,
    wait_seconds,
)

LOG: list = []


class log(Action):
    """Appends (time, its arguments) to LOG."""

    def execute(self):
        LOG.append((round(self.engine.clock.now(), 6),) + tuple(self.args))


class resume(Reactor):
    pass


class tick(Reactor):
    pass


class spin(Goal):
    pass


class main(Goal):
    pass


class b(Belief):
    pass


def setup_function():
    LOG.clear()


# ---------------------------------------------------------------- R17 timers


def test_r17_after_asserts_a_reactor_later_without_blocking_sensors(engine):
    sensor = ScriptedSensor([])
    engine.add_sensor(sensor)
    main() >> [log("armed"), after(2.0, "resume")]
    +resume() >> [log("resumed"), halt()]
    engine.achieve(main())
    assert engine.run(max_cycles=10_000) is RunResult.HALTED
    assert LOG == [(0.0, "armed"), (2.0, "resumed")]
    # The robot was not blind meanwhile: the sensor was polled every 10 ms period.
    assert sensor.polls >= 190


def test_r17_timer_passes_its_arguments_and_moves_an_idle_virtual_engine(engine):
    class resume2(Reactor):
        pass

    main() >> [after(30, "resume2", "dock", 3)]
    +resume2("Where", "N") >> [log("Where", "N")]
    engine.achieve(main())
    # No sensor: the idle engine moves virtual time straight to the timer, then is idle.
    assert engine.run(stop_when_idle=True) is RunResult.IDLE
    assert LOG == [(30.0, "dock", 3)]


def test_r17_every_ticks_until_cancel_timer(engine):
    main() >> [every(0.5, "tick")]
    +tick() / (lambda: len(LOG) < 3) >> [log("tick")]
    +tick() >> [cancel_timer("tick"), log("cancelled")]
    engine.achieve(main())
    assert engine.run(stop_when_idle=True, until=100) is RunResult.IDLE
    assert LOG == [(0.5, "tick"), (1.0, "tick"), (1.5, "tick"), (2.0, "cancelled")]
    assert engine.timers() == []


def test_r17_timer_fires_before_the_cycles_other_input(engine):
    main() >> [after(1.0, "resume")]
    +resume() >> [log("timer")]
    +b("X") >> [log("input", "X")]
    engine.achieve(main())
    engine.run(max_cycles=2)
    engine.clock.advance_to(1.0)
    engine.assert_belief(b(1))
    engine.step()  # both are due now: the timer's reactor is queued first
    engine.step()
    assert [entry[1] for entry in LOG] == ["timer", "input"]


def test_r17_bad_timer_arguments_fail_the_plan(engine, diags):
    main() >> [after(-1, "resume")]
    engine.achieve(main())
    engine.run(max_cycles=3)
    assert any("after needs a finite, non-negative number of seconds" in m for m in diags.messages())


def test_r17_timers_in_a_pfa_program(tmp_path, capsys):
    from profeta_lang.pfa import compile_text

    text = (
        "goal main/0\nreactor wake/0, beat/1\n"
        'main() >> [ after(2, "wake"), every(0.5, "beat", 7) ]\n'
        '+beat("N") >> [ show_line("beat", "N") ]\n'
        '+wake() >> [ cancel_timer("beat"), show_line("awake"), halt() ]\n'
        "achieve main()\n"
    )
    result = compile_text(text, str(tmp_path / "t.pfa"))
    assert result.program is not None, result.diagnostics
    eng = Engine(VirtualClock(), reporter=Diagnostics())
    eng.load(result.program)
    assert eng.run(max_cycles=1000) is RunResult.HALTED
    # The beat at t=2.0 is due with the wake: both fire in that cycle, wake first (it
    # was set first), and its plan halts before the beat's event is taken.
    assert capsys.readouterr().out == "beat 7\n" * 3 + "awake\n"
    assert eng.clock.now() == 2.0


# ---------------------------------------------------------------- R18 watchdog


def test_r18_watchdog_step_budget_cuts_a_looping_cycle_and_the_engine_goes_on(diags):
    eng = Engine(VirtualClock(), reporter=diags, cycle_step_limit=5_000)
    with defining(eng):
        spin("N") >> ["M = N + 1", spin("M")]
        +b("X") >> [log("after the loop", "X")]
    eng.achieve(spin(0))
    eng.assert_belief(b(1))
    eng.run(max_cycles=5)
    report = next(d for d in diags if "watchdog" in d.message)
    assert "cycle 1 ran" in report.message and 'spin("N")' in report.message
    assert "1 intention dropped" in report.message
    assert eng.intentions() == []
    assert LOG == [(0.0, "after the loop", 1)]  # later events are handled: the engine went on


def test_r18_watchdog_time_budget(diags):
    eng = Engine(VirtualClock(), reporter=diags, cycle_time_limit=0.2)
    with defining(eng):
        spin("N") >> ["M = N + 1", spin("M")]
    eng.achieve(spin(0))
    started = time.monotonic()
    eng.run(max_cycles=3)
    assert time.monotonic() - started < 30  # it stopped at all
    assert any("watchdog" in m and "limit: 0.2 s" in m for m in diags.messages())


def test_r18_reports_of_one_cycle_are_bounded(diags):
    class oops(Goal):
        pass

    eng = Engine(VirtualClock(), reporter=diags, cycle_step_limit=20_000)
    with defining(eng):
        oops() >> ["X = 1 / 0"]
        -oops() >> [oops()]  # re-fails the same way, for ever
    eng.achieve(oops())
    eng.run(max_cycles=2)
    shown = [m for m in diags.messages() if "ZeroDivisionError" in m]
    assert len(shown) == 100
    assert any("more reports of cycle 1 were not shown" in m for m in diags.messages())
    assert eng.failures > 1000  # counted all the same


# ---------------------------------------------------------------- R19 AsyncAction failures


class slow_fail(AsyncAction):
    def execute(self):
        raise RuntimeError(f"motor {self[0]} stalled")


def _async_failure_program(eng):
    with defining(eng):
        main() >> [slow_fail("left"), log("went on")]
        -main() >> [log("-main")]
        +action_failed("A", "Args", "E") >> [log("failed", "A", "Args", "E"), halt()]


@pytest.mark.parametrize("clock", ["virtual", "real"])
def test_r19_async_action_failure_is_one_event_on_every_clock(clock):
    diags = Diagnostics()
    eng = Engine(VirtualClock() if clock == "virtual" else RealClock(), reporter=diags)
    _async_failure_program(eng)
    eng.achieve(main())
    assert eng.run(wall_timeout=10) is RunResult.HALTED
    decisions = [entry[1:] for entry in LOG]
    assert decisions == [("went on",), ("failed", "slow_fail", ("left",), "RuntimeError: motor left stalled")]
    # A plan handles it: reported as handled (quiet on the command line without -v).
    assert [d.handled for d in diags if "stalled" in d.message] == [True]


def test_r19_async_action_failure_replays_the_same(tmp_path):
    import io

    from profeta_lang.replay import Recorder, load_recording, prepare_replay, replay

    eng = Engine(RealClock(), reporter=Diagnostics())
    _async_failure_program(eng)
    out = io.StringIO()
    rec = Recorder(out, eng)
    eng.add_observer(rec)
    eng.achieve(main())
    eng.run(wall_timeout=10)
    rec.close()
    recorded = list(LOG)
    path = tmp_path / "r.jsonl"
    path.write_text(out.getvalue())
    LOG.clear()
    again = Engine(VirtualClock(), reporter=Diagnostics())
    program = _collected_program()
    prepare_replay(again, program, load_recording(str(path)))
    assert replay(again, load_recording(str(path)))
    assert [e[1:] for e in LOG] == [e[1:] for e in recorded]


def _collected_program():
    from profeta_lang import PlanCollector

    collector = PlanCollector()
    _async_failure_program(collector)
    return collector.program()


# ---------------------------------------------------------------- R20 lifecycle hooks

HOOKS: list = []


class Lidar(Sensor):
    def start(self):
        HOOKS.append("lidar start")

    def stop(self):
        HOOKS.append("lidar stop")

    def sense(self):
        return None


class drive(Action):
    def start(self):
        HOOKS.append(f"drive start on {type(self.engine).__name__}")

    def stop(self):
        HOOKS.append("drive stop")

    def execute(self):
        HOOKS.append(f"drive {self[0]}")


def test_r20_hooks_start_once_before_the_first_cycle_and_stop_in_reverse_on_halt(engine):
    HOOKS.clear()
    engine.add_sensor(Lidar())
    main() >> [drive(1), drive(2), halt()]
    +b("X") >> [drive("X")]  # another plan with the same action: its class starts once
    engine.achieve(main())
    assert engine.run(max_cycles=10) is RunResult.HALTED
    assert HOOKS == ["lidar start", "drive start on Engine", "drive 1", "drive 2", "drive stop", "lidar stop"]
    engine.shutdown()  # idempotent
    assert HOOKS.count("lidar stop") == 1


def test_r20_a_hook_that_hangs_or_raises_is_reported_and_the_engine_goes_on(diags):
    release = threading.Event()

    class Stuck(Sensor):
        def start(self):
            release.wait(30)

        def stop(self):
            raise OSError("port already closed")

    eng = Engine(VirtualClock(), reporter=diags, hook_timeout=0.2)
    eng.add_sensor(Stuck())
    started = time.monotonic()
    eng.run(max_cycles=3)
    eng.shutdown()
    release.set()
    assert time.monotonic() - started < 10
    messages = diags.messages()
    assert any("sensor Stuck.start() did not return within 0.2 s" in m for m in messages)
    assert any("sensor Stuck.stop() raised OSError: port already closed" in m for m in messages)


# ---------------------------------------------------------------- R21 stopping


def test_r21_stop_inside_a_looping_cycle_returns_and_keeps_the_intentions(diags):
    eng = Engine(VirtualClock(), reporter=diags)
    with defining(eng):
        spin("N") >> ["M = N + 1", spin("M")]
    eng.achieve(spin(0))
    threading.Timer(0.2, eng.stop).start()
    assert eng.run(wall_timeout=30) is RunResult.STOPPED
    assert len(eng.intentions()) == 1  # left as it was: a later run goes on with it
    assert eng.run(max_cycles=0) is RunResult.CYCLE_LIMIT  # the stop was cleared


def test_r21_wall_timeout_inside_a_looping_cycle(diags):
    eng = Engine(VirtualClock(), reporter=diags)
    with defining(eng):
        spin("N") >> ["M = N + 1", spin("M")]
    eng.achieve(spin(0))
    assert eng.run(wall_timeout=0.2) is RunResult.TIME_LIMIT


def test_r21_stop_does_not_wait_for_a_sleeping_async_action_or_blocked_sensors(diags):
    class nap(AsyncAction):
        def execute(self):
            time.sleep(10)

    class Blocked(AsyncSensor):
        period = 0.01

        def sense(self):
            time.sleep(10)

    eng = Engine(RealClock(), reporter=diags)
    for _ in range(3):
        eng.add_sensor(Blocked())
    with defining(eng):
        main() >> [nap(), log("went on")]
    eng.achieve(main())
    threading.Timer(0.3, eng.stop).start()
    started = time.monotonic()
    assert eng.run(wall_timeout=30) is RunResult.STOPPED
    eng.shutdown()
    assert time.monotonic() - started < 5  # generous: it takes about 0.6 s
    assert [e[1] for e in LOG] == ["went on"]


def test_r21_interrupt_raises_out_of_blocking_user_code_only():
    import signal

    class nap(Action):
        def execute(self):
            time.sleep(10)

    eng = Engine(RealClock(), reporter=Diagnostics())
    with defining(eng):
        main() >> [nap()]
    eng.achieve(main())
    old = signal.signal(signal.SIGALRM, lambda signum, frame: eng.interrupt(frame))
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.2)
        started = time.monotonic()
        assert eng.run(wall_timeout=30) is RunResult.INTERRUPTED
        assert time.monotonic() - started < 5
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def test_r21_interrupt_in_the_engines_bookkeeping_only_stops():
    import sys

    eng = Engine(VirtualClock(), reporter=Diagnostics())
    frame = sys._getframe()  # a test's frame is user code: interrupt raises there
    with pytest.raises(KeyboardInterrupt):
        eng.interrupt(frame)
    from profeta_lang.engine import machine as engine_module

    code = compile("frame = sys._getframe()", engine_module.__file__, "exec")
    scope = {"sys": sys}
    exec(code, scope)
    eng.interrupt(scope["frame"])  # a frame of engine/machine.py: no raise, only the stop
    assert eng.run(max_cycles=5) is RunResult.STOPPED


# ---------------------------------------------------------------- R22 failing sensors


class Flaky(Sensor):
    """Raises while ``broken`` holds."""

    def __init__(self):
        self.broken = True

    def sense(self):
        if self.broken:
            raise OSError("lidar unplugged")
        return None


def test_r22_failing_sensor_is_reported_once_then_counted_and_the_program_sees_it(diags):
    eng = Engine(VirtualClock(), reporter=diags)
    sensor = Flaky()
    eng.add_sensor(sensor)
    with defining(eng):
        +sensor_failing("S") >> [log("failing", "S")]
        -sensor_failing("S") >> [log("works", "S")]
    eng.run(until=12.0)
    messages = diags.messages()
    assert sum(m.startswith("sensor Flaky raised OSError: lidar unplugged") for m in messages) == 1
    # About 1,200 failures in 12 s: two summaries (every 5 s), not 1,200 lines.
    summaries = [m for m in messages if "sensor Flaky is still failing" in m]
    assert len(summaries) == 2
    assert eng.kb.contains("sensor_failing", ("Flaky",))
    sensor.broken = False
    eng.run(max_cycles=3)
    assert [e[1:] for e in LOG] == [("failing", "Flaky"), ("works", "Flaky")]
    assert any("sensor Flaky works again after" in m for m in diags.messages())
    assert not eng.kb.contains("sensor_failing", ("Flaky",))


def test_r22_failure_points_at_the_raising_line_of_sense(diags):
    eng = Engine(VirtualClock(), reporter=diags)
    eng.add_sensor(Flaky())
    eng.run(max_cycles=1)
    report = diags[0]
    assert report.span.file == __file__
    assert "raise OSError" in open(__file__).read().splitlines()[report.span.line - 1]
    assert report.traceback and "OSError: lidar unplugged" in report.traceback


def test_r22_a_reading_whose_repr_raises_is_reported(diags):
    class Weird:
        def __repr__(self):
            raise ValueError("no repr")

    class Odd(Sensor):
        def sense(self):
            return Weird()

    eng = Engine(VirtualClock(), reporter=diags)
    eng.add_sensor(Odd())
    with defining(eng):
        +b("X") >> [log("X")]
    eng.assert_belief(b(1))
    eng.run(max_cycles=3)
    assert LOG == [(0.0, 1)]
    assert any("whose repr() raised ValueError" in m for m in diags.messages())


def test_r22_a_period_0_async_sensor_on_virtual_time_does_not_stall(diags):
    class Fast(AsyncSensor):
        period = 0

        def sense(self):
            return None

    eng = Engine(VirtualClock(), reporter=diags)
    eng.add_sensor(Fast())
    with defining(eng):
        main() >> [wait_seconds(1), log("done"), halt()]
    eng.achieve(main())
    started = time.monotonic()
    assert eng.run(max_cycles=100_000) is RunResult.HALTED
    assert time.monotonic() - started < 30  # it took over 60 s when the period was 1e-9


# ---------------------------------------------------------------- R12: faults in user code


class Unprintable(Exception):
    def __str__(self):
        raise RuntimeError("no str")


class raises_unprintable(Action):
    def execute(self):
        raise Unprintable()


class exits(Action):
    def execute(self):
        raise SystemExit(3)


class Custom(BaseException):
    pass


class raises_base(Action):
    def execute(self):
        raise Custom("odd")


@pytest.mark.parametrize(
    "action, words",
    [
        (raises_unprintable, "Unprintable whose str() raised RuntimeError"),
        (exits, "raised SystemExit: 3 (an action or statement cannot end the program"),
        (raises_base, "raised Custom: odd (a BaseException, handled as a failure)"),
    ],
)
def test_r12_any_exception_from_user_code_is_a_reported_failure(engine, diags, action, words):
    main() >> [action()]
    -main() >> [log("handled")]
    engine.achieve(main())
    engine.run(max_cycles=3)
    assert LOG == [(0.0, "handled")]
    assert any(words in m for m in diags.messages()), diags.messages()


def test_r12_system_exit_in_a_statement_is_a_failure(engine, diags):
    main() >> ["raise SystemExit(0)"]
    -main() >> [log("handled")]
    engine.achieve(main())
    engine.run(max_cycles=3)
    assert LOG == [(0.0, "handled")]


# ---------------------------------------------------------------- R15: the input queue is bounded


def test_r15_input_queue_is_bounded_producers_wait_and_nothing_is_lost(diags):
    eng = Engine(VirtualClock(), reporter=diags, input_limit=500)
    seen: list = []

    class count(Action):
        def execute(self):
            seen.append(self[0])

    with defining(eng):
        +b("X") >> [count("X")]
    longest = [0]

    class Watch(Sensor):
        def sense(self):
            longest[0] = max(longest[0], len(eng._inbox))

    eng.add_sensor(Watch())
    per_thread = 5_000

    def produce(t):
        for i in range(per_thread):
            eng.assert_belief(b((t, i)))

    threads = [threading.Thread(target=produce, args=(t,)) for t in range(8)]
    runner = threading.Thread(target=lambda: eng.run(wall_timeout=60))
    runner.start()
    while eng._runner is None:
        time.sleep(0.001)
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    deadline = time.monotonic() + 60
    while len(seen) < 8 * per_thread and time.monotonic() < deadline:
        time.sleep(0.01)
    eng.stop()
    runner.join()
    assert sorted(seen) == sorted((t, i) for t in range(8) for i in range(per_thread))
    assert longest[0] <= 500 + 8  # the limit, plus at most one per producer racing the check


def test_r15_an_async_sensor_waits_for_room_while_the_engine_is_busy(diags):
    # A sensor thread is a producer on another thread: while a blocking action holds
    # the engine, its readings fill the queue up to the limit and then it waits, so
    # memory stays bounded however long the action takes; nothing it read is lost.
    eng = Engine(RealClock(), reporter=diags, input_limit=20)
    readings: list = []
    longest = [0]

    class fast(AsyncSensor):
        period = 0.0005

        def __init__(self):
            self.n = 0

        def sense(self):
            longest[0] = max(longest[0], len(eng._inbox))
            self.n += 1
            return b(self.n)

    class busy(Action):
        def execute(self):
            time.sleep(0.3)  # 600 periods of the sensor

    class took(Action):
        def execute(self):
            readings.append(self[0])

    class go(Reactor):
        pass

    with defining(eng):
        +go() >> [busy()]
        +b("N") >> [took("N")]
    eng.add_sensor(fast())
    eng.assert_belief(go())
    assert eng.run(wall_timeout=0.6) is RunResult.TIME_LIMIT
    assert longest[0] <= 20 + 1  # the limit, plus the reading that raced the check
    assert readings == list(range(1, len(readings) + 1))  # in order, none skipped
    assert len(readings) > 20  # it went on reading after the action


# ---------------------------------------------------------------- compiling leaves nothing behind


def test_compiling_a_program_again_and_again_leaves_no_objects_behind():
    from profeta_lang.pfa import compile_file

    for _ in range(20):
        compile_file("programs/counting.pfa")
    gc.collect()
    before = len(gc.get_objects())
    for _ in range(300):
        compile_file("programs/counting.pfa")
    gc.collect()
    assert len(gc.get_objects()) - before < 200


def test_r17_timers_are_not_recorded_and_a_replay_fires_them_again(tmp_path, capsys):
    from profeta_lang.cli import main as cli_main

    program = tmp_path / "timers.pfa"
    program.write_text(
        "goal main/0\nreactor beat/1\noption virtual_time = True\n"
        'main() >> [ every(0.5, "beat", 1), after(1.6, "done") ]\n'
        "reactor done/0\n"
        '+beat("N") >> [ show_line("beat", "N") ]\n'
        "+done() >> [ halt() ]\n"
        "achieve main()\n"
    )
    record = tmp_path / "r.jsonl"
    assert cli_main(["run", "--record", str(record), str(program)]) == 0
    first = capsys.readouterr().out
    assert first == "beat 1\n" * 3
    assert '"beat"' not in record.read_text()
    assert cli_main(["run", "--replay", str(record), str(program)]) == 0
    assert capsys.readouterr().out == first


def test_r22_a_reading_that_cannot_be_applied_is_a_sensor_failure(diags):
    class Change:  # looks like +b to the engine, but holds no belief
        kind = __import__("profeta_lang").ir.TriggerKind.ADD
        belief = object()

    class Odd(Sensor):
        def sense(self):
            return Change()

    eng = Engine(VirtualClock(), reporter=diags)
    eng.add_sensor(Odd())
    assert eng.run(max_cycles=3) is RunResult.CYCLE_LIMIT
    assert any("sensor Odd returned" in m and "cannot be applied" in m for m in diags.messages())


def test_r03_a_guard_raising_system_exit_makes_its_plan_inapplicable(engine, diags):
    import sys as _sys

    main() / (lambda: _sys.exit(2)) >> [log("never")]
    main() >> [log("second plan")]
    engine.achieve(main())
    engine.run(max_cycles=3)
    assert LOG == [(0.0, "second plan")]
    assert any("guard raised SystemExit" in m for m in diags.messages())
