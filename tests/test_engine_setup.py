"""An engine makes what only some engines need on first use (W2), and behaves as before.

* until its first plan an engine holds the shared empty library, which never
  gets a plan; a program's shared library lives only while an engine holds it;
* the room and the sensor threads' stop start as one shared, set Event that
  nothing clears: a producer waiting for room, and a run starting sensor
  threads, make the engine's own;
* a started engine is no reference cycle (it is freed at once, GC or not);
* ``interrupt()`` stops a run with sensor threads, the first and a later one;
* a failing sensor's count is its engine's own.
"""

from __future__ import annotations

import gc
import threading
import time
import weakref

from profeta_lang import (
    AsyncSensor,
    Belief,
    Goal,
    PlanCollector,
    Sensor,
    VirtualClock,
    defining,
)
from profeta_lang.engine import Engine, RunResult
from profeta_lang.engine import plans as runtime_plans
from profeta_lang.engine import shared


class hits(Belief):
    pass


class go(Goal):
    pass


def _quiet(diagnostic: object) -> None:
    pass


def _program():
    col = PlanCollector()
    with defining(col):
        go("N") >> [+hits("N")]
    return col.program()


def test_an_engine_without_plans_holds_the_shared_empty_library_until_its_first_plan() -> None:
    a, b = Engine(VirtualClock(), reporter=_quiet), Engine(VirtualClock(), reporter=_quiet)
    assert a._library is b._library is shared.NO_PLANS
    assert a.plans == () and a.run(max_cycles=2) is RunResult.CYCLE_LIMIT
    with defining(a):
        go("N") >> [+hits("N")]
    assert a._library is not shared.NO_PLANS and len(a.plans) == 1
    assert shared.NO_PLANS.plans == () and b.plans == ()
    b.achieve(go(1))  # no plan for it in b: a's plan went to a's own library
    b.run(stop_when_idle=True)
    assert not b.kb.contains("hits", (1,))
    a.achieve(go(1))
    a.run(stop_when_idle=True)
    assert a.kb.contains("hits", (1,))


def test_a_shared_library_lives_while_an_engine_holds_it() -> None:
    program = _program()
    engines = [Engine(VirtualClock(), reporter=_quiet) for _ in range(3)]
    for eng in engines:
        eng.load(program)
    library = weakref.ref(engines[0]._library)
    assert id(program.plans) in runtime_plans._LIBRARIES
    del eng, engines
    gc.collect()
    assert library() is None
    assert id(program.plans) not in runtime_plans._LIBRARIES  # the entry went with it
    again = Engine(VirtualClock(), reporter=_quiet)
    again.load(program)  # made anew
    again.achieve(go(3))
    again.run(stop_when_idle=True)
    assert again.kb.contains("hits", (3,))


def test_a_run_engine_is_freed_without_the_cyclic_gc() -> None:
    program = _program()
    keep = Engine(reporter=_quiet)
    keep.load(program)  # holds the shared library, so that only the engine below goes
    eng = Engine(reporter=_quiet)
    eng.load(program)
    eng.achieve(go(1))
    assert eng.run(stop_when_idle=True) is RunResult.IDLE
    gone = weakref.ref(eng)
    was = gc.isenabled()
    gc.disable()
    try:
        del eng
        assert gone() is None
    finally:
        if was:
            gc.enable()


def test_producers_waiting_for_room_get_the_engine_own_room_and_the_shared_one_stays_set() -> None:
    eng = Engine(VirtualClock(), reporter=_quiet, input_limit=2)
    assert eng._room is shared.SET_EVENT
    runner = threading.Thread(target=lambda: eng.run(wall_timeout=60))
    runner.start()
    while eng._runner is None:
        time.sleep(0.001)

    def produce(t: int) -> None:
        for i in range(200):
            eng.assert_belief(hits((t, i)))

    producers = [threading.Thread(target=produce, args=(t,)) for t in range(3)]
    for p in producers:
        p.start()
    for p in producers:
        p.join(30)
    deadline = time.monotonic() + 30
    while len(eng.kb) < 600 and time.monotonic() < deadline:
        time.sleep(0.01)
    eng.stop()
    runner.join(30)
    assert len(eng.kb) == 600  # nothing lost
    set_event = shared.SET_EVENT
    assert set_event.is_set() and set_event._event is None  # never cleared, never waited on


def test_interrupt_stops_a_run_with_sensor_threads_the_first_time_and_the_next() -> None:
    class Ticks(AsyncSensor):
        period = 0.01

        def sense(self):
            return None

    eng = Engine(reporter=_quiet)
    eng.add_sensor(Ticks())
    for _ in range(2):  # the second run's threads get an Event of their own
        timer = threading.Timer(0.1, eng.interrupt)
        timer.start()
        assert eng.run(wall_timeout=30) is RunResult.STOPPED
        timer.join()
        assert not eng._sensor_threads
        assert eng._stop is not shared.SET_EVENT and eng._stop.is_set()
    assert shared.SET_EVENT.is_set()


def test_a_failing_sensor_is_counted_by_its_own_engine_only() -> None:
    class Broken(Sensor):
        def sense(self):
            raise RuntimeError("no signal")

    a, b = Engine(VirtualClock(), reporter=_quiet), Engine(VirtualClock(), reporter=_quiet)
    a.add_sensor(Broken())
    a.run(max_cycles=3)
    b.run(max_cycles=3)
    assert a.failures == 1 and len(a._sensor_faults) == 1
    assert b.failures == 0 and not b._sensor_faults
    assert shared.NO_FAULTS == {}
    assert a.kb.contains("sensor_failing", ("Broken",))


def test_accepting_receiving_and_asking_make_the_engine_own_tables() -> None:
    from profeta_lang.agents import LocalBus
    from profeta_lang.engine import messages as engine_messages

    bus = LocalBus()
    a, b = Engine(VirtualClock(), reporter=_quiet, name="a"), Engine(VirtualClock(), reporter=_quiet, name="b")
    quiet = Engine(VirtualClock(), reporter=_quiet, name="quiet")
    for eng in (a, b, quiet):
        eng.connect(bus)
    b.accept("tell", "hits", 1)
    a.acceptance.allow("tell", "hits", 1, ["b"])  # through the property: a's own, not the shared one
    a.send_message("b", "tell", "hits", (1,))
    a.send_message("b", "ask", "hits", (1,))
    for _ in range(3):
        for eng in (a, b, quiet):
            eng.run(max_cycles=2)
    assert b.kb.contains("hits", (1,))
    assert quiet._acceptance is engine_messages.NOTHING_ACCEPTED and not quiet.acceptance.rules
    assert engine_messages.NOTHING_ACCEPTED.rules == {}
    assert engine_messages.NO_ENTRIES == {}
    assert quiet._asked is engine_messages.NO_ENTRIES
    assert a._asked is not engine_messages.NO_ENTRIES  # its ask waits for an answer
