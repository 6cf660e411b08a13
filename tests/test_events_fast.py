"""The per-event and per-message path (W3, W9) changes no behaviour.

* every event waiting in EQ has the same shape, ``(sign, name, args, kind,
  sender)``, the sender None unless a peer's message raised it (R23), so that
  taking one is one unpacking;
* an untell from a peer raises ``-b`` with ``source(Sender)`` holding (R23);
* the input path reads :attr:`LazyEvent.flag <profeta_lang.engine.lazyevent.LazyEvent.flag>`
  instead of calling ``is_set()``: the flag follows the Event before and after
  its first wait, and is never left True over a cleared Event (R15: no wake-up
  is lost).
"""

from __future__ import annotations

import threading

from profeta_lang.agents.system import System

from profeta_lang import (
    Action,
    Belief,
    Engine,
    Goal,
    Reactor,
    VirtualClock,
    defining,
    source,
)
from profeta_lang.engine.lazyevent import LazyEvent, set_from_handler

SEEN: list = []


class seen(Action):
    def execute(self):
        SEEN.append(tuple(self.args))


class fact(Belief):
    pass


class tick(Reactor):
    pass


class job(Goal):
    pass


def test_r15_every_queued_event_has_a_sender_slot() -> None:
    SEEN.clear()
    engine = Engine(VirtualClock(), reporter=lambda d: None)
    with defining(engine):
        +fact("X") >> [seen("X")]
    engine.assert_belief(fact(1))
    engine.assert_belief(fact(2))
    engine.achieve(job())
    engine.run(max_cycles=1)  # the input applied, +fact(1) taken: +fact(2) and job() wait
    engine.retract_belief(fact(1))
    engine.run(max_cycles=1)  # -fact(1) queued behind them, +fact(2) taken
    queued = list(engine._eq)
    assert [(q[1], q[2]) for q in queued] == [("job", ()), ("fact", (1,))]
    assert all(len(q) == 5 and q[4] is None for q in queued)
    assert [str(e) for e in engine.events()] == ["job()", "-fact(1)"]
    engine.run(stop_when_idle=True)
    assert SEEN == [(1,), (2,)]


def test_r23_a_peers_signal_waits_in_eq_with_its_sender() -> None:
    system = System()
    a = system.add(Engine(system.clock, name="a", reporter=lambda d: None))
    b = system.add(Engine(system.clock, name="b", reporter=lambda d: None))
    b.accept("signal", "tick", 1)
    a.send_message("b", "signal", "tick", (1,))
    a.send_message("b", "signal", "tick", (2,))
    b.step(advance_time=False)  # both applied, +tick(1) taken: +tick(2) waits, from a
    assert [(q[1], q[2], q[4]) for q in b._eq] == [("tick", (2,), "a")]


def test_r23_untell_from_a_peer_raises_minus_b_with_its_sender() -> None:
    SEEN.clear()
    system = System()
    a = system.add(Engine(system.clock, name="a", reporter=lambda d: None))
    b = system.add(Engine(system.clock, name="b", reporter=lambda d: None))
    b.accept("untell", "fact", 1)
    with defining(b):
        -fact("X") / source("S") >> [seen("X", "S")]
    b.assert_belief(fact(7))
    b.run(stop_when_idle=True)
    a.send_message("b", "untell", "fact", (7,))
    system.run()
    assert SEEN == [(7, "a")]
    assert not b.kb.contains("source", ("a",))  # it held only while the plan was chosen


def test_lazy_event_flag_follows_the_event_before_and_after_its_first_wait() -> None:
    ev = LazyEvent()
    assert ev.flag is False
    ev.set()
    assert ev.flag is True and ev.is_set()
    ev.clear()
    assert ev.flag is False
    assert ev.wait(0) is False  # a real Event from now on
    ev.set()
    assert ev.flag is True and ev.is_set()
    ev.clear()
    assert ev.flag is False and not ev.is_set()
    with ev._event._cond._lock:  # a handler that finds the lock taken sets nothing...
        assert set_from_handler(ev) is False
    assert ev.flag is False and not ev.is_set()  # ...and leaves no True flag over the cleared Event
    assert set_from_handler(ev) is True
    assert ev.flag is True and ev.is_set()


def test_r15_producers_that_read_the_flag_lose_no_wake_up() -> None:
    # Producers race the engine's clear-then-look-again idle wait; each input must wake it.
    engine = Engine(reporter=lambda d: None)
    with defining(engine):
        +fact("X") >> [seen("X")]
    SEEN.clear()
    n = 200

    def feed() -> None:
        for i in range(n):
            engine.assert_belief(fact(i))
            if i % 20 == 0:
                threading.Event().wait(0.002)
        while len(SEEN) < n:
            threading.Event().wait(0.002)
        engine.stop()

    t = threading.Thread(target=feed)
    t.start()
    engine.run(wall_timeout=60)
    t.join(10)
    assert sorted(x for (x,) in SEEN) == list(range(n))
