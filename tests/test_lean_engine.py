"""What makes many engines cheap (W2) and big compiles quick (W7) changes no behaviour.

* :class:`~profeta_lang.engine.lazyevent.LazyEvent` behaves as a ``threading.Event``
  before and after its first wait, across threads;
* an engine's lists that start as the shared empty tuple become its own at
  the first item, and one engine's items never show in another's;
* :func:`~profeta_lang.core.gcpause.gc_paused` leaves the collector as it found it;
* an engine run until idle gives back R05's emptied tables, and R05 holds after.
"""

from __future__ import annotations

import gc
import threading
import time

import pytest

from profeta_lang import VirtualClock
from profeta_lang.core.gcpause import gc_paused
from profeta_lang.engine import Engine, RunResult
from profeta_lang.engine.lazyevent import LazyEvent


def test_lazy_event_is_a_flag_until_the_first_wait() -> None:
    ev = LazyEvent()
    assert not ev.is_set()
    ev.set()
    assert ev.is_set()
    assert ev.wait(0) is True  # set before the first wait: the Event made is set
    ev.clear()
    assert not ev.is_set()
    assert ev.wait(0.01) is False
    ev.set()
    assert ev.is_set() and ev.wait(0) is True


def test_lazy_event_wakes_a_waiter_on_another_thread() -> None:
    for _ in range(20):  # the first wait and the set race each other
        ev = LazyEvent()
        woke = []
        t = threading.Thread(target=lambda: woke.append(ev.wait(5)))
        t.start()
        ev.set()
        t.join(5)
        assert woke == [True]


def test_lazy_event_wakes_an_idle_engine_fed_from_another_thread() -> None:
    engine = Engine(reporter=lambda d: None)
    def feed() -> None:
        time.sleep(0.05)
        engine.assert_belief(("ping", (1,)))
        time.sleep(0.05)
        engine.stop()

    t = threading.Thread(target=feed)
    t.start()
    result = engine.run(wall_timeout=30)
    t.join(5)
    assert engine.kb.contains("ping", (1,))  # the idle wait woke for the input
    assert result is RunResult.STOPPED  # and for the stop, not the timeout


def test_engine_wake_up_is_shared_until_its_first_idle_wait() -> None:
    """R16: the wake-up starts as the shared set Event; the first idle wait makes the engine's own.

    An engine run until idle never waits (W2: none is made); one that waits
    gets its own, which a feed from another thread still sets (no wake-up lost).
    """
    from profeta_lang.engine import shared

    quiet = lambda d: None  # noqa: E731
    a, b = Engine(reporter=quiet), Engine(reporter=quiet)
    assert a._wake is b._wake is shared.SET_EVENT
    a.assert_belief(("ping", (1,)))
    assert a.run(stop_when_idle=True) is RunResult.IDLE
    assert a._wake is shared.SET_EVENT  # idle at once: it never waited
    assert b.run(max_cycles=2) is RunResult.CYCLE_LIMIT  # an idle cycle waits out its polling period
    own = b._wake
    assert own is not shared.SET_EVENT and not own.is_set()
    assert shared.SET_EVENT.is_set()  # the shared one is never cleared
    assert a._wake is shared.SET_EVENT
    t = threading.Thread(target=lambda: (time.sleep(0.05), b.assert_belief(("ping", (2,))), time.sleep(0.05), b.stop()))
    t.start()
    assert b.run(wall_timeout=30) is RunResult.STOPPED
    t.join(5)
    assert b.kb.contains("ping", (2,)) and b._wake is own  # made once, then cleared and set


def test_engine_defaults_held_by_the_class_become_each_engines_own_when_changed() -> None:
    """Counters and flags most engines never change are class-level defaults, not set per engine (W2)."""
    a, b = Engine(VirtualClock(), reporter=lambda d: None), Engine(VirtualClock(), reporter=lambda d: None)
    assert (a.failures, a.warnings, a.exit_status, a.output_prefix) == (0, 0, 0, "")
    a.achieve(("nowhere", ()))  # no plan for the goal: a warning (R02)
    a.run(stop_when_idle=True)
    a.halt(3)
    assert (a.warnings, a.exit_status) == (1, 3) and (b.warnings, b.exit_status) == (0, 0)
    assert "warnings" not in vars(b) and Engine.warnings == 0
    a.add_timer(1, "tick")
    a.add_timer(1, "tock")
    assert [t[1] for t in a.timers()] == ["tick", "tock"]  # equal due times: in the order made (R17)
    assert b._timer_seq == 0


def test_engine_lists_are_its_own_after_the_first_item() -> None:
    a, b = Engine(reporter=lambda d: None), Engine(reporter=lambda d: None)

    def fn(e: object) -> None:
        pass

    a.add_observer(fn)
    assert a._observers == (fn,) and not b._observers
    a.remove_observer(fn)
    assert not a._observers
    with pytest.raises(ValueError):
        b.remove_observer(fn)  # as list.remove says for a missing item
    a.add_timer(10, "tick")
    assert [t[1] for t in a.timers()] == ["tick"] and b.timers() == []
    assert a.cancel_timers("tick") == 1 and b.cancel_timers("tick") == 0


def test_an_engine_run_until_idle_gives_back_its_queued_plus_b_tables_and_r05_still_holds() -> None:
    from profeta_lang import Belief, defining

    class b(Belief):  # noqa: N801 - a belief is named as plans name it
        pass

    class c(Belief):  # noqa: N801
        pass

    engine = Engine(VirtualClock(), reporter=lambda d: None)
    with defining(engine):
        +b("X") >> [+c("X")]
    for i in range(3):
        engine.assert_belief(b(i))
    engine.run(max_cycles=1)  # the inputs asserted, +b(0) taken: +b(1) and +b(2) queued
    held = engine._pending_add
    assert len(held["b"]) == 2  # R05's table of the queued +b
    assert engine.run(stop_when_idle=True) is RunResult.IDLE
    assert [f.args for f in engine.kb if f.name == "c"] == [(0,), (1,), (2,)]
    assert engine._pending_add == {} and engine._pending_add is not held  # the emptied table is not kept
    engine.assert_belief(b(7))
    engine.assert_belief(b(8))
    engine.retract_belief(b(7))  # R05 as before: the queued +b(7) is cancelled, +b(8) stays
    assert engine.run(stop_when_idle=True) is RunResult.IDLE
    assert [f.args for f in engine.kb if f.name == "c"] == [(0,), (1,), (2,), (8,)]


@pytest.mark.parametrize("enabled", [True, False])
def test_gc_paused_leaves_the_collector_as_it_was(enabled: bool) -> None:
    was = gc.isenabled()
    try:
        (gc.enable if enabled else gc.disable)()
        with gc_paused():
            assert not gc.isenabled()
            with gc_paused():
                assert not gc.isenabled()
            assert not gc.isenabled()
        assert gc.isenabled() is enabled
        with pytest.raises(RuntimeError):
            with gc_paused():
                raise RuntimeError("out of the block")
        assert gc.isenabled() is enabled
    finally:
        (gc.enable if was else gc.disable)()


def test_gc_paused_frees_cycles_made_in_a_big_pause_later() -> None:
    import weakref

    import profeta_lang.core.gcpause as gcpause

    class Node:
        pass

    with gc_paused():
        keep = [[i] for i in range(gcpause.SETTLE + 1000)]  # a big pause: moved to the old generation
        a, b = Node(), Node()
        a.other, b.other = b, a
        gone = weakref.ref(a)
        del a, b
    assert gc.get_freeze_count() == 0  # nothing left frozen
    assert gone() is not None  # a cycle waits for a collection
    gc.collect()
    assert gone() is None
    del keep


def test_gc_frozen_leaves_what_was_made_before_out_of_the_blocks_collections() -> None:
    import weakref

    from profeta_lang.core.gcpause import gc_frozen

    class Node:
        pass

    was = gc.isenabled()
    gc.enable()
    try:
        a, b = Node(), Node()
        a.other, b.other = b, a
        before = weakref.ref(a)
        with gc_frozen():
            assert gc.get_freeze_count() > 0
            del a, b
            c, d = Node(), Node()
            c.other, d.other = d, c
            during = weakref.ref(c)
            del c, d
            with gc_frozen():  # nested: the outer block's freeze is left as it is
                pass
            assert gc.get_freeze_count() > 0
            gc.collect()
            assert during() is None  # made in the block: collected as usual
            assert before() is not None  # made before: left out until the block ends
        assert gc.get_freeze_count() == 0
        gc.collect()
        assert before() is None
    finally:
        (gc.enable if was else gc.disable)()


def test_gc_frozen_collects_the_young_generation_less_often_for_the_block_only() -> None:
    # (a run's young collections find nothing: W2's 48 collected 0 objects, core/gcpause.py)
    import pytest

    from profeta_lang.core.gcpause import YOUNG, gc_frozen

    was, old = gc.isenabled(), gc.get_threshold()
    gc.enable()
    try:
        gc.set_threshold(700, 10, 10)
        with gc_frozen():
            assert gc.get_threshold() == (YOUNG, 10, 10)
        assert gc.get_threshold() == (700, 10, 10)
        with pytest.raises(RuntimeError):
            with gc_frozen():
                raise RuntimeError("a run that failed")
        assert gc.get_threshold() == (700, 10, 10) and gc.get_freeze_count() == 0
        gc.set_threshold(200_000, 10, 10)  # a program's own, higher: left as it is
        with gc_frozen():
            assert gc.get_threshold() == (200_000, 10, 10)
        assert gc.get_threshold() == (200_000, 10, 10)
    finally:
        gc.set_threshold(*old)
        (gc.enable if was else gc.disable)()


def test_a_system_of_many_asl_agents_is_made_without_the_collector_s_passes(tmp_path, monkeypatch) -> None:
    # (asl/system.py: each full pass would look at every agent made so far again; 10,000 agents: 5 passes)
    from profeta_lang.asl import load_system
    from profeta_lang.engine.asl.mas import AslSystem

    (tmp_path / "c.asl").write_text("n(0).\n!go.\n+!go : n(X) <- -+n(X + 1).\n", encoding="utf-8")
    (tmp_path / "p.mas2j").write_text("MAS p {\n agents: c c.asl #300;\n}\n", encoding="utf-8")
    collector_on: list[bool] = []
    add = AslSystem.add_agent

    def adding(self, *args, **kwargs):
        collector_on.append(gc.isenabled())
        return add(self, *args, **kwargs)

    monkeypatch.setattr(AslSystem, "add_agent", adding)
    was = gc.isenabled()
    gc.enable()
    try:
        system, diagnostics = load_system([(None, str(tmp_path / "p.mas2j"))], virtual=True)
        after = gc.isenabled()
    finally:
        (gc.enable if was else gc.disable)()
    assert not diagnostics and len(system.agents) == 300
    assert collector_on == [False] * 300 and after  # paused while the agents were made, on again after
